"""``core.rng.Random``'s generator on whole 32-bit words, for the fused loops.

``Random`` keeps xoshiro128** as 16-bit halves (MicroPython's small ints); its
``getstate()`` gives the four state words, and these functions step them exactly as
``Random`` does, with no ``setstate``/``getstate`` round trip: the fused loops draw
through them (``epsilon_greedy`` each step, ``below`` for SOQ's rarer exploring draws).
"""

M32 = 0xFFFFFFFF


def word(g0, g1, g2, g3):
    """``core.rng.Random``'s next output on whole 32-bit words (the stream of its 16-bit
    halves): (output, g0, g1, g2, g3), the state after it."""
    r = (g1 * 5) & M32
    r = ((r << 7) | (r >> 25)) * 9 & M32  # bits above 32 before * 9 drop out
    t = (g1 << 9) & M32
    g2 ^= g0
    g3 ^= g1
    g1 ^= g2
    g0 ^= g3
    g2 ^= t
    return r, g0, g1, g2, ((g3 << 11) | (g3 >> 21)) & M32


def below(n, g0, g1, g2, g3):
    """``Random.randrange(n)`` on whole words: (index, state after). Its rejection on the
    halves (``hi == 0xFFFF and 0xFFFF - lo < 2**32 % n``) is ``r >= 2**32 - 2**32 % n``
    on the word, and ``((hi % n) * (2**16 % n) + lo) % n`` is ``r % n``."""
    limit = 4294967296 - 4294967296 % n
    r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
    while r >= limit:
        r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
    return r % n, g0, g1, g2, g3


def greedy_pick(values, g0, g1, g2, g3):
    """``policies.greedy(values, rng)`` on whole words: (index, state after)."""
    best, ties = values[0], [0]
    for a in range(1, len(values)):
        v = values[a]
        if v > best:
            best, ties = v, [a]
        elif v == best:
            ties.append(a)
    if len(ties) == 1:
        return ties[0], g0, g1, g2, g3
    i, g0, g1, g2, g3 = below(len(ties), g0, g1, g2, g3)
    return ties[i], g0, g1, g2, g3


def epsilon_greedy(values, eps_words, g0, g1, g2, g3):
    """``EpsilonGreedy.select(values, eps, rng)`` on whole words, ``eps_words`` being
    eps * 2**32 (random() < eps is word / 2**32 < eps, which is word < eps * 2**32: both
    scalings are exact): (index, state after). No draw when eps is 0."""
    if eps_words:
        r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
        if r < eps_words:
            return below(len(values), g0, g1, g2, g3)
    top = max(values)
    if top == top and values.count(top) == 1:  # one best, no NaN: greedy draws nothing
        return values.index(top), g0, g1, g2, g3
    return greedy_pick(values, g0, g1, g2, g3)
