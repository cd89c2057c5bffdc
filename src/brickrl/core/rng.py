"""A seeded random generator that gives the same numbers under CPython and MicroPython.

CPython's ``random.Random`` (Mersenne Twister) and MicroPython's ``random`` (yasmarang)
give different streams for the same seed, so a run on the brick could not be replayed
on a PC. This is xoshiro128** (Blackman and Vigna, 2018) on 32-bit words: a few
shifts and masks per draw, a period of 2**128 - 1, and the state is four ints that a
store can save. It offers the three methods core code calls (``random``,
``randrange``, ``choice``); any object with them, ``random.Random(seed)`` included,
can be injected instead.
"""

from . import checks

_MASK = 0xFFFFFFFF


def _mix32(x):
    # lowbias32 (C. Wellons): spreads a small seed over all 32 bits.
    x ^= x >> 16
    x = (x * 0x7FEB352D) & _MASK
    x ^= x >> 15
    x = (x * 0x846CA68B) & _MASK
    return x ^ (x >> 16)


class Random:
    """xoshiro128** seeded from an int.

    Args:
        seed: any int; equal seeds give equal streams on every interpreter.
    """

    def __init__(self, seed=0):
        seed = checks.count("seed", seed, minimum=0)
        s = [_mix32((seed + 0x9E3779B9 * (i + 1)) & _MASK) for i in range(4)]
        if s == [0, 0, 0, 0]:
            s[0] = 1
        self._s = tuple(s)

    def next32(self):
        """The next 32-bit unsigned int."""
        s0, s1, s2, s3 = self._s
        r = (s1 * 5) & _MASK
        r = ((((r << 7) | (r >> 25)) & _MASK) * 9) & _MASK
        t = (s1 << 9) & _MASK
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        self._s = (s0, s1, s2, ((s3 << 11) | (s3 >> 21)) & _MASK)
        return r

    def random(self):
        """A float in [0, 1), in steps of 2**-32."""
        return self.next32() / 4294967296.0

    def randrange(self, start, stop=None):
        """An int in range(start, stop), or range(start) with one argument; unbiased."""
        if stop is None:
            start, stop = 0, start
        n = stop - start
        if not 0 < n <= _MASK:
            raise ValueError("randrange needs a non-empty range, got {}..{}".format(start, stop))
        limit = (4294967296 // n) * n
        r = self.next32()
        while r >= limit:
            r = self.next32()
        return start + r % n

    def choice(self, seq):
        """One item of a non-empty sequence."""
        return seq[self.randrange(len(seq))]

    def getstate(self):
        """The state as a list of four ints (JSON-ready)."""
        return list(self._s)

    def setstate(self, state):
        """Restore a state from ``getstate``."""
        if len(state) != 4 or state == [0, 0, 0, 0]:
            raise ValueError("state must be four ints, not all zero, got {!r}".format(state))
        self._s = tuple(int(x) & _MASK for x in state)
