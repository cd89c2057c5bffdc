"""``core.rng.Random``'s generator on whole 32-bit words, for the fused loops.

``Random`` keeps xoshiro128** as 16-bit halves (MicroPython's small ints); its
``getstate()`` gives the four state words (g0, g1, g2, g3), and ``word`` steps them
exactly as ``Random`` does. The policies' draws on it (``below``, ``epsilon_greedy``)
take the four words and return them after their draws: kernels a fused loop inlines
(``inline``), holding the state in four locals, and hands back with ``setstate``.
"""

M32 = 0xFFFFFFFF


def word(g0, g1, g2, g3):
    """``Random``'s next output on the state (g0, g1, g2, g3): (output, g0, g1, g2, g3)."""
    r = (g1 * 5) & M32
    r = ((r << 7) | (r >> 25)) * 9 & M32  # bits above 32 before * 9 drop out
    t = (g1 << 9) & M32
    g2 ^= g0
    g3 ^= g1
    g1 ^= g2
    g0 ^= g3
    g2 ^= t
    g3 = ((g3 << 11) | (g3 >> 21)) & M32
    return r, g0, g1, g2, g3


def below(n, g0, g1, g2, g3):
    """``Random.randrange(n)`` on whole words: (pick, g0, g1, g2, g3). Its rejection on the
    halves (``hi == 0xFFFF and 0xFFFF - lo < 2**32 % n``) is ``r >= 2**32 - 2**32 % n`` on
    the word, and ``((hi % n) * (2**16 % n) + lo) % n`` is ``r % n``."""
    limit = 4294967296 - 4294967296 % n
    r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
    while r >= limit:
        r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
    return r % n, g0, g1, g2, g3


def epsilon_greedy(values, eps_words, g0, g1, g2, g3):
    """``EpsilonGreedy.select(values, eps, rng)`` (``policies.greedy`` with eps 0) on whole
    words: (action, g0, g1, g2, g3), with ``eps_words`` eps * 2**32 (random() < eps is word
    / 2**32 < eps, which is word < eps * 2**32: both scalings are exact). No draw when eps
    is 0, nor for one best value."""
    choice = None
    if eps_words:
        r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
        if r < eps_words:
            choice, g0, g1, g2, g3 = below(len(values), g0, g1, g2, g3)
    if choice is None:
        top = max(values)
        if top == top and values.count(top) == 1:  # one best, no NaN: greedy draws nothing
            choice = values.index(top)
        else:
            best, ties = values[0], [0]
            for a in range(1, len(values)):
                v = values[a]
                if v > best:
                    best, ties = v, [a]
                elif v == best:
                    ties.append(a)
            choice = ties[0]
            if len(ties) > 1:
                pick, g0, g1, g2, g3 = below(len(ties), g0, g1, g2, g3)
                choice = ties[pick]
    return choice, g0, g1, g2, g3
