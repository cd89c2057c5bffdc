"""A seeded random generator that gives the same numbers under CPython and MicroPython.

CPython's ``random.Random`` (Mersenne Twister) and MicroPython's ``random`` (yasmarang)
give different streams for the same seed, so a run on the brick could not be replayed
on a PC. This is xoshiro128** (Blackman and Vigna, 2018) on 32-bit words: a few
shifts and masks per draw, a period of 2**128 - 1, and the state is four ints that a
store can save. It offers the three methods core code calls (``random``,
``randrange``, ``choice``); any object with them, ``random.Random(seed)`` included,
can be injected instead.

Each 32-bit word is held as two 16-bit halves. On the EV3's 32-bit MicroPython an int
above 2**30 - 1 is a heap-allocated big int (../shared/tools/README.md), so whole
words would allocate on every draw; on halves every intermediate stays below 2**28,
a small int on every interpreter, and the stream is bit for bit the one of 32-bit
words. Only seeding, ``next32``, ``getstate`` and ranges wider than 2**14 build whole
words (and the halves of a restored state are unpacked from bytes, see ``_set``).
"""

from . import checks
from .compat import struct

_MASK = 0xFFFFFFFF
_M16 = 0xFFFF
_SMALL_RANGE = 1 << 14  # (n - 1)**2 + 2**16 stays a small int: see randrange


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
        words = [_mix32((seed + 0x9E3779B9 * (i + 1)) & _MASK) for i in range(4)]
        if words == [0, 0, 0, 0]:
            words[0] = 1
        self._set(words)

    def _set(self, words):
        # Through bytes, not ``w & 0xFFFF``: on the v1.11 core a big int's result stays
        # a big int however small its value, and would make every later draw slow.
        s = []
        for w in words:
            lo, hi = struct.unpack("<HH", struct.pack("<I", w))
            s.append(hi)
            s.append(lo)
        self._s = s

    def _next(self):
        """The next output as its (high, low) 16-bit halves; advances the state.

        Few locals on purpose: MicroPython takes a call's frame from the heap when its
        locals and value stack pass 11 words (``VM_MAX_STATE_ON_STACK``, py/objfun.c),
        and freeing it sends the allocator's search back to the heap's start; on the
        v1.11 core a ``randrange`` with eight locals ran 15x slower.
        """
        s = self._s  # s0 = s[0], s[1]; s1 = s[2], s[3]; s2 = s[4], s[5]; s3 = s[6], s[7]
        # result = rotl(s1 * 5, 7) * 9
        lo = s[3] * 5
        hi = (s[2] * 5 + (lo >> 16)) & _M16
        lo &= _M16
        hi, lo = ((hi << 7) | (lo >> 9)) & _M16, ((lo << 7) | (hi >> 9)) & _M16
        lo *= 9
        hi = (hi * 9 + (lo >> 16)) & _M16
        lo &= _M16
        # t = s1 << 9; s2 ^= s0; s3 ^= s1; s1 ^= s2; s0 ^= s3; s2 ^= t; s3 = rotl(s3, 11)
        th = ((s[2] << 9) | (s[3] >> 7)) & _M16
        tl = (s[3] << 9) & _M16
        s[4] ^= s[0]
        s[5] ^= s[1]
        s[6] ^= s[2]
        s[7] ^= s[3]
        s[2] ^= s[4]
        s[3] ^= s[5]
        s[0] ^= s[6]
        s[1] ^= s[7]
        s[4] ^= th
        s[5] ^= tl
        th = s[6]
        s[6] = ((th << 11) | (s[7] >> 5)) & _M16
        s[7] = ((s[7] << 11) | (th >> 5)) & _M16
        return hi, lo

    def next32(self):
        """The next 32-bit unsigned int."""
        hi, lo = self._next()
        return (hi << 16) | lo

    def random(self):
        """A float in [0, 1), in steps of 2**-32 (exact in a double: 32 bits of mantissa)."""
        hi, lo = self._next()
        return (hi * 65536.0 + lo) / 4294967296.0

    def randrange(self, start, stop=None):
        """An int in range(start, stop), or range(start) with one argument; unbiased.

        A 32-bit draw ``r`` is rejected when ``r >= 2**32 - (2**32 mod n)``, the
        incomplete last block of ``n``, then ``start + r mod n``; for ``n`` up to 2**14
        both are worked out on the halves.
        """
        if stop is None:
            start, stop = 0, start
        n = stop - start
        if not 0 < n <= _MASK:
            raise ValueError("randrange needs a non-empty range, got {}..{}".format(start, stop))
        if n > _SMALL_RANGE:
            limit = (4294967296 // n) * n
            r = self.next32()
            while r >= limit:
                r = self.next32()
            return start + r % n
        return start + self._below(n)

    def _below(self, n):
        # An int in range(n), n <= 2**14, on the halves (few locals, as in _next).
        cut = ((65536 % n) * (65536 % n)) % n  # 2**32 mod n
        hi, lo = self._next()
        while hi == _M16 and _M16 - lo < cut:
            hi, lo = self._next()
        return ((hi % n) * (65536 % n) + lo) % n

    def choice(self, seq):
        """One item of a non-empty sequence."""
        return seq[self.randrange(len(seq))]

    def getstate(self):
        """The state as a list of four 32-bit ints (JSON-ready)."""
        s = self._s
        return [(s[i] << 16) | s[i + 1] for i in (0, 2, 4, 6)]

    def setstate(self, state):
        """Restore a state from ``getstate``."""
        if len(state) != 4 or state == [0, 0, 0, 0]:
            raise ValueError("state must be four ints, not all zero, got {!r}".format(state))
        self._set([int(x) & _MASK for x in state])
