"""The store's binary format: snapshots, the journal header and journal records.

All integers are little-endian; ``varint`` is unsigned LEB128 (as in Protocol Buffers).
Every file starts with the 8-byte ``MAGIC`` (PNG's design: a high-bit byte, then CR LF,
^Z and LF, so text tools and transfer mangling are caught), then the format version
and a kind byte.

Snapshot (one file, rewritten whole)::

    MAGIC | u8 version | u8 'S' | u32 generation | u32 seq | u32 n | n bytes meta (JSON)
    | state | u32 crc32 of everything before it

Journal (appended)::

    MAGIC | u8 version | u8 'J' | u32 generation | u32 crc of its snapshot | u32 crc32
    record*: varint seq | varint n | n bytes delta | u32 crc32(seq..delta, start=snapshot crc)

``state`` is dense: varint episodes, varint updates, the generator state, every column
packed (float32 or bytes, as each table's ``codes()`` says), then the visit counts. A ``delta`` has
the same counters and generator state, then per column the changed entries as (varint
gap since the previous changed index, packed value), then the changed visit counts.
CRC-32 detects every error burst of up to 32 bits (so any single damaged byte); seeding
a record's checksum with its snapshot's binds it to that snapshot.
"""

from .compat import crc32, dumps, json, struct

__all__ = ["MAGIC", "VERSION", "Corrupt", "State", "Delta", "looks_like_store",
           "encode_snapshot", "decode_snapshot", "decode_state", "journal_header", "decode_journal_header",
           "encode_record", "next_record", "JOURNAL_HEADER_SIZE"]

MAGIC = b"\x89BRL\r\n\x1a\n"
VERSION = 1
_SNAPSHOT = 0x53
_JOURNAL = 0x4A
_SNAPSHOT_HEAD = 22
JOURNAL_HEADER_SIZE = 22
_RNG_NONE, _RNG_WORDS, _RNG_JSON = 0, 1, 2


class Corrupt(Exception):
    """Damaged or torn content: recovery discards it, it never reaches the caller."""


class State:
    """Everything a store keeps: the table's columns and the agent's counters."""

    def __init__(self, columns, episodes, updates, visits, rng):
        self.columns = columns
        self.episodes = episodes
        self.updates = updates
        self.visits = visits
        self.rng = rng


class Delta:
    """What changed since the previous save: per column (indices, values), counters,
    the generator state, and changed visit counts as (key, count) with 0 for removed."""

    def __init__(self, changes, episodes, updates, visits, rng):
        self.changes = changes
        self.episodes = episodes
        self.updates = updates
        self.visits = visits
        self.rng = rng

    def entries(self):
        """How many table entries and visit counts it carries."""
        return sum(len(ix) for ix, _ in self.changes) + len(self.visits)


def looks_like_store(data):
    """Whether ``data`` can be (part of) a store file: a prefix of MAGIC, or 8 bytes
    with at most one wrong, so that one damaged byte reads as damage, not as a stranger."""
    n = min(len(data), len(MAGIC))
    wrong = sum(1 for i in range(n) if data[i] != MAGIC[i])
    return wrong == 0 or (n == len(MAGIC) and wrong == 1)


# -- primitives --------------------------------------------------------------------------

def _varint(out, n):
    if n < 0:
        raise ValueError("cannot store a negative count {}".format(n))
    while n >= 0x80:
        out.append((n & 0x7F) | 0x80)
        n >>= 7
    out.append(n)


class _Reader:
    def __init__(self, data, pos, end):
        self.data = data
        self.pos = pos
        self.end = end

    def take(self, n):
        if n < 0 or self.pos + n > self.end:
            raise Corrupt("truncated")
        start = self.pos
        self.pos += n
        return start

    def u8(self):
        return self.data[self.take(1)]

    def u32(self):
        return struct.unpack_from("<I", self.data, self.take(4))[0]

    def varint(self):
        shift = 0
        n = 0
        while True:
            if shift > 63:
                raise Corrupt("varint too long")
            b = self.u8()
            n |= (b & 0x7F) << shift
            if not b & 0x80:
                return n
            shift += 7

    def floats(self, n):
        return list(struct.unpack_from("<{}f".format(n), self.data, self.take(4 * n)))

    def raw(self, n):
        start = self.take(n)
        return self.data[start:start + n]


def _pack_floats(values):
    return struct.pack("<{}f".format(len(values)), *values)


def _put_rng(out, rng):
    if rng is None:
        out.append(_RNG_NONE)
    elif (isinstance(rng, list) and len(rng) == 4
          and all(isinstance(w, int) and 0 <= w <= 0xFFFFFFFF for w in rng)):
        out.append(_RNG_WORDS)
        out.extend(struct.pack("<4I", *rng))
    else:
        text = dumps(rng).encode()
        out.append(_RNG_JSON)
        _varint(out, len(text))
        out.extend(text)


def _tuples(value):
    # CPython's random.Random.setstate wants the tuples that JSON turned into lists.
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def _get_rng(r):
    kind = r.u8()
    if kind == _RNG_NONE:
        return None
    if kind == _RNG_WORDS:
        return list(struct.unpack_from("<4I", r.data, r.take(16)))
    if kind == _RNG_JSON:
        text = r.raw(r.varint())
        try:
            return _tuples(json.loads(bytes(text).decode()))
        except ValueError:
            raise Corrupt("generator state")
    raise Corrupt("generator kind")


def _put_visits(out, items):
    _varint(out, len(items))
    prev = -1
    for key, n in items:
        _varint(out, key - prev - 1)
        _varint(out, n)
        prev = key


def _get_visits(r):
    items = []
    key = -1
    for _ in range(r.varint()):
        key += r.varint() + 1
        items.append((key, r.varint()))
    return items


def _sorted_visits(visits):
    items = sorted(visits.items())
    for key, n in items:
        if isinstance(key, bool) or not isinstance(key, int) or key < 0:
            raise ValueError("visit keys must be ints >= 0, got {!r}".format(key))
    return items


# -- snapshots -----------------------------------------------------------------------

def encode_snapshot(generation, seq, meta, state, codes):
    """The bytes of a snapshot file."""
    text = dumps(meta).encode()
    out = bytearray(MAGIC)
    out.append(VERSION)
    out.append(_SNAPSHOT)
    out.extend(struct.pack("<III", generation, seq, len(text)))
    out.extend(text)
    _varint(out, state.episodes)
    _varint(out, state.updates)
    _put_rng(out, state.rng)
    for code, column in zip(codes, state.columns):
        out.extend(_pack_floats(column) if code == "f" else bytes(column))
    _put_visits(out, _sorted_visits(state.visits))
    out.extend(struct.pack("<I", crc32(out)))
    return bytes(out)


def decode_snapshot(data):
    """(generation, seq, meta, reader at the state, checksum) of an intact snapshot.

    Raises:
        Corrupt: torn or damaged (the checksum does not match).
        ValueError: an intact snapshot of another format version.
    """
    if len(data) < _SNAPSHOT_HEAD + 4:
        raise Corrupt("truncated")
    crc = struct.unpack_from("<I", data, len(data) - 4)[0]
    if crc32(memoryview(data)[:len(data) - 4]) != crc:
        raise Corrupt("checksum")
    if data[:8] != MAGIC or data[9] != _SNAPSHOT:
        raise Corrupt("header")
    if data[8] != VERSION:
        raise ValueError("store format version {} is not supported (this brickrl reads {})".format(
            data[8], VERSION))
    generation, seq, n = struct.unpack_from("<III", data, 10)
    r = _Reader(data, _SNAPSHOT_HEAD, len(data) - 4)
    try:
        meta = json.loads(bytes(r.raw(n)).decode())
    except ValueError:
        raise Corrupt("meta")
    if not isinstance(meta, dict):
        raise Corrupt("meta")
    return generation, seq, meta, r, crc


def decode_state(r, codes, lengths):
    """The dense state after a snapshot's meta; the reader must end exactly after it."""
    episodes = r.varint()
    updates = r.varint()
    rng = _get_rng(r)
    cols = []
    for code, n in zip(codes, lengths):
        cols.append(r.floats(n) if code == "f" else bytearray(r.raw(n)))
    visits = dict(_get_visits(r))
    if r.pos != r.end:
        raise Corrupt("trailing bytes")
    return State(cols, episodes, updates, visits, rng)


# -- the journal -----------------------------------------------------------------------

def journal_header(generation, snapshot_crc):
    """The first bytes of a journal that extends the snapshot with checksum ``snapshot_crc``."""
    out = bytearray(MAGIC)
    out.append(VERSION)
    out.append(_JOURNAL)
    out.extend(struct.pack("<II", generation, snapshot_crc))
    out.extend(struct.pack("<I", crc32(out)))
    return bytes(out)


def decode_journal_header(data):
    """(generation, snapshot crc) of an intact journal header.

    Raises:
        Corrupt: torn or damaged.
        ValueError: an intact journal of another format version.
    """
    if len(data) < JOURNAL_HEADER_SIZE:
        raise Corrupt("truncated")
    if crc32(memoryview(data)[:18]) != struct.unpack_from("<I", data, 18)[0]:
        raise Corrupt("checksum")
    if data[:8] != MAGIC or data[9] != _JOURNAL:
        raise Corrupt("header")
    if data[8] != VERSION:
        raise ValueError("store format version {} is not supported (this brickrl reads {})".format(
            data[8], VERSION))
    return struct.unpack_from("<II", data, 10)


def encode_record(seq, delta, codes, snapshot_crc):
    """The bytes of one journal record."""
    body = bytearray()
    _varint(body, delta.episodes)
    _varint(body, delta.updates)
    _put_rng(body, delta.rng)
    for code, (indices, values) in zip(codes, delta.changes):
        _varint(body, len(indices))
        prev = -1
        for i, v in zip(indices, values):
            _varint(body, i - prev - 1)
            prev = i
            if code == "f":
                body.extend(struct.pack("<f", v))
            else:
                body.append(v)
    _put_visits(body, delta.visits)
    out = bytearray()
    _varint(out, seq)
    _varint(out, len(body))
    out.extend(body)
    out.extend(struct.pack("<I", crc32(out, snapshot_crc)))
    return bytes(out)


def next_record(data, pos, codes, lengths, snapshot_crc):
    """(seq, delta, end) of the record at ``pos``; Corrupt if torn, damaged or malformed."""
    r = _Reader(data, pos, len(data))
    seq = r.varint()
    n = r.varint()
    start = r.take(n)
    crc_at = r.take(4)
    if crc32(memoryview(data)[pos:crc_at], snapshot_crc) != struct.unpack_from("<I", data, crc_at)[0]:
        raise Corrupt("checksum")
    b = _Reader(data, start, start + n)
    episodes = b.varint()
    updates = b.varint()
    rng = _get_rng(b)
    changes = []
    for code, size in zip(codes, lengths):
        indices = []
        values = []
        i = -1
        for _ in range(b.varint()):
            i += b.varint() + 1
            if i >= size:
                raise Corrupt("index")
            indices.append(i)
            values.append(struct.unpack_from("<f", data, b.take(4))[0] if code == "f" else b.u8())
        changes.append((indices, values))
    visits = _get_visits(b)
    if b.pos != b.end:
        raise Corrupt("trailing bytes")
    return seq, Delta(changes, episodes, updates, visits, rng), r.pos
