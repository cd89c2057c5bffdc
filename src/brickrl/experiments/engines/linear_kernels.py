"""``LinearApproximator``'s sums unrolled for one feature count and three actions: the
fused linear Sarsa's values and steps without a loop per feature (a loop, or a call per
action, costs the fused loops several percent each).

``kernels(n)`` builds them from one template, once per feature count, doing
``LinearApproximator``'s operations in its order: a value is the bias plus each weight
times its feature, added left to right (``value``); a step adds the amount times each
feature to its weight, then the amount to the bias (``step``). So the same floats
(``tests/experiments/test_fused.py``).
"""

import functools
import linecache


@functools.lru_cache(maxsize=None)
def kernels(n):
    """For ``n`` features: (values, value, step), ``values(w_a, w_b, w_c, f)`` the list
    of the three actions' values of features ``f``, ``value(w, f)`` one action's (its
    weights ``w``, bias last), ``step(w, f, amount)`` its gradient step in place."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError("n must be an int >= 1, got {!r}".format(n))
    names = ", ".join("f{}".format(i) for i in range(n)) + ("," if n == 1 else "")

    def total(w):
        return " + ".join(["{}[{}]".format(w, n)] + ["{}[{}] * f{}".format(w, i, i) for i in range(n)])

    source = "\n".join(
        ["def values(w_a, w_b, w_c, f):", "    {} = f".format(names),
         "    return [{}, {}, {}]".format(total("w_a"), total("w_b"), total("w_c")),
         "def value(w, f):", "    {} = f".format(names), "    return " + total("w"),
         "def step(w, f, amount):", "    {} = f".format(names)]
        + ["    w[{0}] += amount * f{0}".format(i) for i in range(n)] + ["    w[{}] += amount".format(n)])
    space, name = {}, "<linear kernels for {} features>".format(n)
    linecache.cache[name] = (len(source), None, source.splitlines(True), name)  # for ``inspect``: ``inline``
    exec(compile(source, name, "exec"), space)
    return space["values"], space["value"], space["step"]
