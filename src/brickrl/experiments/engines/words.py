"""``core.rng.Random``'s generator on whole 32-bit words, for the fused loops.

``Random`` keeps xoshiro128** as 16-bit halves (MicroPython's small ints); its
``getstate()`` gives the four state words, and ``stream`` (started by ``draws``) steps them exactly as
``Random`` does: a generator whose ``next`` is the next output (a resumed generator
costs less than a call that passes and returns the state). The policies' draws on it
(``below``, ``greedy_pick``, ``epsilon_greedy``) take its ``__next__``; ``state_of``
gives the state to ``setstate`` back.
"""

M32 = 0xFFFFFFFF
_STATE = object()


def stream(state):
    """``Random``'s outputs from ``state`` (``getstate()``'s four words), one per ``next``;
    ``state_of`` asks it for the state after the outputs drawn so far."""
    g0, g1, g2, g3 = state
    m32 = M32
    asked = yield  # started by ``state_of`` or the first ``next``'s prime (``draws``)
    while True:
        while asked is _STATE:
            asked = yield [g0, g1, g2, g3]
        r = (g1 * 5) & m32
        r = ((r << 7) | (r >> 25)) * 9 & m32  # bits above 32 before * 9 drop out
        t = (g1 << 9) & m32
        g2 ^= g0
        g3 ^= g1
        g1 ^= g2
        g0 ^= g3
        g2 ^= t
        g3 = ((g3 << 11) | (g3 >> 21)) & m32
        asked = yield r


def draws(state):
    """A started ``stream`` from ``state``."""
    words = stream(state)
    next(words)
    return words


def state_of(words):
    """The state of a ``draws`` stream after the outputs it gave, for ``setstate``."""
    return words.send(_STATE)


def below(n, draw):
    """``Random.randrange(n)`` on whole words from ``draw`` (a ``stream``'s ``__next__``).
    Its rejection on the halves (``hi == 0xFFFF and 0xFFFF - lo < 2**32 % n``) is ``r >=
    2**32 - 2**32 % n`` on the word, and ``((hi % n) * (2**16 % n) + lo) % n`` is ``r % n``."""
    limit = 4294967296 - 4294967296 % n
    r = draw()
    while r >= limit:
        r = draw()
    return r % n


def greedy_pick(values, draw):
    """``policies.greedy(values, rng)`` on whole words from ``draw``."""
    return epsilon_greedy(values, 0, draw)


def epsilon_greedy(values, eps_words, draw):
    """``EpsilonGreedy.select(values, eps, rng)`` on whole words from ``draw``, with
    ``eps_words`` eps * 2**32 (random() < eps is word / 2**32 < eps, which is word < eps
    * 2**32: both scalings are exact). No draw when eps is 0, nor for one best value."""
    if eps_words and draw() < eps_words:
        choice = below(len(values), draw)
    else:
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
            choice = ties[0] if len(ties) == 1 else ties[below(len(ties), draw)]
    return choice
