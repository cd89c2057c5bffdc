"""Kernels and loops for ``test_inline.py``, in a module of their own: pytest rewrites the
asserts of test modules, and the inliner compiles only a source that is its running code."""

import math

SCALE = 7.0


def scaler(gain, offset):
    def scale(v, dim):
        v = v * gain + offset
        if dim is not None:
            v *= dim
        return v

    return scale


def swap(a, b):
    return b, a


def clamp(v, low=0.0):
    out = v if v > low else low
    return out


def norm(a, b):
    s = clamp(a * a + b * b)  # a kernel calling a kernel
    return math.sqrt(s)


def lift(a, b):
    a += 1.0
    c = a + b
    return a, c


def const(a):
    b = a * 2.0
    return SCALE  # a global, not a local to compute into


def pick(a, b):
    b = a  # a statement like a parameter's copy in
    return b


def twice(a):
    b = c = a
    b = b + c
    return b


def tri(n):
    r = 0
    if n > 0:
        s = tri(n - 1)  # recursion: not inlined into itself
        r = s + n
    return r


def k(v):
    a_b = v + 1.0
    return a_b


def k_a(v):
    b = v * 2.0
    return b


def docstring_only(v):
    """Nothing but this."""


def loop(n, gain):
    scale = scaler(gain, 0.25)
    a, b, total = 1.0, -2.0, 0.0
    for i in range(n):
        a, b = swap(a, b)  # the result reads the names it assigns
        v = scale(a, None)
        w = scale(b, 0.5)
        r = norm(v, w)
        total += r + clamp(w - v)  # a call inside an expression stays a call
        total, u = lift(total, total)  # the copy in of ``a`` is not the only read of total
        total += u * 1e-3
    x = -1.0
    x = const(x)
    y = 3
    y = pick(y, 5)
    z = twice(total)
    p = k(total)
    q = k_a(total)
    docstring_only(p)
    return a, b, total, x, y, z, tri(n), p, q


KERNELS = dict(scale=scaler, swap=swap, clamp=clamp, norm=norm, lift=lift, const=const, pick=pick, twice=twice,
               tri=tri, k=k, k_a=k_a, docstring_only=docstring_only)


def other(gain, offset):
    def scale(v, dim):
        return v

    return scale


def uses_other(gain):
    scale = other(gain, 0.0)
    v = scale(1.0, None)
    return v


def given_instance(scale):
    v = scale(1.0, None)  # an instance the loop did not bind
    return v


def early(v):
    if v > 0:
        return v
    return -v


def starred(*v):
    return v


def defines(v):
    def inner():
        return v

    return inner() + 1


def tries(v):
    try:
        w = 1.0 / v
    except ZeroDivisionError:
        w = 0.0
    return w


def deletes(v):
    w = v
    del v
    return w


def uses_each(v):
    r = early(v)
    r = starred(r)
    r = defines(r)
    r = tries(r)
    r = deletes(r)
    return r


def rebinds(v):
    total = [w := clamp(x) for x in (v, -v)]
    return total, w


def uses_prefix(v):
    _in_x = swap(v, v)
    return _in_x


def uses_norm(v):
    r = norm(v, 0.0)
    return r
