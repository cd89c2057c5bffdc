"""Arrays a process would otherwise rebuild, kept on disk: the line's geometry and truth
maps, the built-in mats' images and their sensor blur.

Building the vamplew circuit's maps (``track._truth_maps``) takes about 0.3 s and
drawing and blurring its mat about 0.08 s, more than a short run's learning, and every
process (each sweep worker) did it. Each is saved once per content and version under
the user's cache directory: ``$BRICKRL_CACHE_DIR``, else ``$XDG_CACHE_HOME/brickrl``,
else ``~/.cache/brickrl`` (the XDG base directory convention).

A file is read without NumPy, so that a training process need not import it (0.1-0.3 s,
more than the rest of its start): a line ``brickrl-cache 2 CRC`` (the CRC-32 of all that
follows it, header and payload), a JSON header (kind, digest, each array's name, type
code, shape and size, JSON values, the payload's size), then the arrays' raw
little-endian bytes, which are handed out as memoryviews of that shape (indexing one
gives a Python number). A file's name and
header carry a digest of everything it depends on (for the maps: the points, their arc
lengths, the mat size, the cell and band sizes, ``VERSION``); a file whose magic,
digest, names, types, shapes or sizes differ from what is asked, whose payload is
shorter or longer than its header says, or whose CRC-32 (the check zip archives use)
fails, is ignored and rebuilt, never trusted: a character lost or changed in the header's
JSON values fails the CRC as one in the payload does, and the values are checked
against the arrays besides (``check``). The CRC catches damage, not forgery: a
file made to match is read as written (whoever can write the cache directory can as
well write code on the path), but nothing comes out of any file but arrays of the asked
types and shapes and JSON values, which their users check (``check``). A cache that
cannot be written is skipped: the arrays are then built in memory, as before, and
handed out the same way. The truth maps are kept as the runs of cells near the line
(a third of them): 2.8 MB to read and check instead of 8.2 MB for the vamplew mat.
"""

import array
import functools
import hashlib
import itertools
import json
import math
import os
import re
import stat
import struct
import sys
import zlib

VERSION = 1
"""Bump when the maps' meaning changes (``track._truth_maps``): old files then miss."""

MAGIC = b"brickrl-cache 2 "
"""A file's first bytes, then its CRC-32 in 8 hex digits and a newline (files of format
1, whose CRC covered only the payload, miss)."""
_HEAD = re.compile(re.escape(MAGIC) + b"[0-9a-f]{8}\n")
_MAX_HEADER = 1 << 20
_ITEMSIZE = {"d": 8, "B": 1, "q": 8}  # float64, uint8 and int64: what the simulator keeps
_FAR = (struct.pack("d", float("nan")), struct.pack("d", float("inf")))  # a cell's (arc, dist) off the band


def cache_dir():
    """The directory the arrays are cached in."""
    explicit = os.environ.get("BRICKRL_CACHE_DIR")
    if explicit:
        return explicit
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "brickrl")


def doubles(values):
    """``values`` (numbers, or pairs of them) as a flat ``array('d')``: the bytes NumPy's
    float64 array of them holds, so digests of either agree."""
    try:
        return array.array("d", values)
    except TypeError:
        return array.array("d", itertools.chain.from_iterable(values))


def _digest(points, s, length, size, params):
    h = hashlib.sha256()
    h.update("truth-maps v{} {!r} {!r} {!r}".format(VERSION, float(length), tuple(map(float, size)),
                                                     tuple(map(float, params))).encode())
    h.update(doubles(points).tobytes())
    h.update(doubles(s).tobytes())
    return h.hexdigest()


def digest_of(*parts):
    """A digest of ``parts`` (buffers such as bytes, ``array`` or NumPy arrays are hashed
    by their bytes, anything else by its ``repr``)."""
    h = hashlib.sha256()
    for part in parts:
        try:
            view = memoryview(part)
        except TypeError:
            h.update(repr(part).encode())
        else:
            h.update(view.tobytes())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def numpy_fingerprint():
    """The installed NumPy's version file, unimported: a key part for what NumPy computes
    (its SIMD ``hypot`` and ``arctan2`` differ from ``math``'s in the last bit), so that an
    upgraded NumPy misses rather than reads another build's numbers."""
    from importlib.machinery import PathFinder

    spec = PathFinder.find_spec("numpy")
    try:
        with open(os.path.join(spec.submodule_search_locations[0], "version.py"), "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except (AttributeError, TypeError, IndexError, OSError):
        return "unknown"


def cached(kind, digest, shapes, build, check=None):
    """Arrays named as in ``shapes`` (name -> (type code "d" or "B", shape; a dimension
    None is free)), read from the cache file of ``kind`` and ``digest`` when it holds them
    as expected, else from ``build()``, saved for the next process.

    ``build`` returns a dict of those arrays (any C-ordered buffer of the type: NumPy
    arrays, ``array``, bytes) and, under ``"meta"``, optional JSON values. Either way the
    result is a dict of read-only memoryviews of the asked shapes (and ``"meta"``), so a
    process gets the same objects from the disk as from a build. ``check(result)``, if
    given, may refuse a read file (values of the wrong kind): it is then rebuilt."""
    path = os.path.join(cache_dir(), "{}-{}.bin".format(kind, digest[:24]))
    found = _read(path, kind, digest, shapes)
    if found is not None and (check is None or check(found)):
        return found
    built = build()
    header, payload = _encode(kind, digest, shapes, built)
    _save(path, header, payload)
    return _views(header, payload)


def _encode(kind, digest, shapes, built):
    entries, chunks = [], []
    for name, (code, shape) in shapes.items():
        view = memoryview(built[name])
        if view.format not in (code, "<" + code, "=" + code) or view.itemsize != _ITEMSIZE[code]:
            raise TypeError("cache {}: {} is {!r}, not {!r}".format(kind, name, view.format, code))
        have = tuple(view.shape) if view.ndim else (len(view),)
        if len(have) != len(shape) or any(s is not None and s != h for s, h in zip(shape, have)):
            raise ValueError("cache {}: {} has shape {}, not {}".format(kind, name, have, shape))
        data = view.tobytes()
        if sys.byteorder != "little" and code != "B":
            data = _swapped(data, code)
        entries.append([name, code, list(have), len(data)])
        chunks.append(data)
    payload = b"".join(chunks)
    header = {"kind": kind, "digest": digest, "arrays": entries, "meta": built.get("meta"), "size": len(payload)}
    return header, payload


def _swapped(data, code):
    values = array.array(code, data)
    values.byteswap()
    return values.tobytes()


def _read(path, kind, digest, shapes):
    """The file's views when it is whole and what is asked, else None."""
    try:
        # Not blocking: a named pipe in its place would wait for a writer forever.
        with open(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as f:
            st = os.fstat(f.fileno())
            first = f.read(len(MAGIC) + 9)
            if not stat.S_ISREG(st.st_mode) or not _HEAD.fullmatch(first):
                return None
            line = f.readline(_MAX_HEADER)
            if not line.endswith(b"\n"):
                return None
            header = json.loads(line)
            if not _fits(header, kind, digest, shapes):
                return None
            if st.st_size != len(first) + len(line) + header["size"]:
                return None  # truncated, or more than the header declares
            payload = f.read(header["size"])
    except (OSError, ValueError, RecursionError):
        return None
    if len(payload) != header["size"] or zlib.crc32(payload, zlib.crc32(line)) != int(first[len(MAGIC):-1], 16):
        return None
    if sys.byteorder != "little":
        payload = b"".join(_swapped(chunk, code) if code != "B" else chunk
                           for chunk, code in _chunks(header, payload))
    return _views(header, payload)


def _fits(header, kind, digest, shapes):
    """Whether a parsed header describes the asked arrays, consistently."""
    if not isinstance(header, dict) or header.get("kind") != kind or header.get("digest") != digest:
        return False
    entries, size = header.get("arrays"), header.get("size")
    if not (isinstance(entries, list) and _is_int(size) and len(entries) == len(shapes)):
        return False
    total = 0
    for entry, (name, (code, shape)) in zip(entries, shapes.items()):
        if not (isinstance(entry, list) and len(entry) == 4 and entry[0] == name and entry[1] == code):
            return False
        have, nbytes = entry[2], entry[3]
        if not (isinstance(have, list) and len(have) == len(shape) and all(_is_int(h) for h in have)):
            return False
        if any(s is not None and s != h for s, h in zip(shape, have)):
            return False
        count = 1
        for h in have:
            count *= h
        if nbytes != count * _ITEMSIZE[code]:
            return False
        total += nbytes
    return total == size


def _is_int(value):
    return type(value) is int and value >= 0


def _chunks(header, payload):
    at = 0
    for _, code, _, nbytes in header["arrays"]:
        yield payload[at:at + nbytes], code
        at += nbytes


def _views(header, payload):
    """Read-only memoryviews of each array over ``payload``, in its shape, and the meta."""
    whole = memoryview(payload).toreadonly()
    result = {"meta": header["meta"]}
    at = 0
    for name, code, shape, nbytes in header["arrays"]:
        chunk = whole[at:at + nbytes]
        # A shape with a zero cannot be cast to; such an array is flat and empty.
        result[name] = chunk.cast(code, shape) if nbytes else chunk.cast(code)
        at += nbytes
    return result


def _save(path, header, payload):
    line = json.dumps(header, separators=(",", ":")).encode() + b"\n"
    write_whole(path, [MAGIC + b"%08x\n" % zlib.crc32(payload, zlib.crc32(line)), line, payload])


def read_whole(path, limit):
    """The bytes of the regular file at ``path``, when it holds at most ``limit`` of them;
    else None (missing, unreadable, too large, or a pipe or device in its place, which is
    opened without blocking and not read)."""
    try:
        with open(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or st.st_size > limit:
                return None
            return f.read(limit + 1)
    except OSError:
        return None


def write_whole(path, chunks):
    """``path`` holding the bytes ``chunks``, written whole or not at all (a temporary file
    renamed over it); nothing when the directory cannot be written."""
    import tempfile

    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                for chunk in chunks:
                    f.write(chunk)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass


def load_or_build(build, points, s, length, size, params):
    """The maps ``build(points, s, length, size)`` returns, from the cache when it holds
    them, as read-only (rows, cols) memoryviews of floats; ``params`` are the builder's
    other constants (part of the digest).

    Two thirds of the cells lie off the band around the line, (NaN, inf); a file keeps
    only the runs of cells on it, a third of the bytes to read and check."""
    cell = params[0]
    shape = (int(math.ceil(size[1] / cell)), int(math.ceil(size[0] / cell)))
    n = shape[0] * shape[1]

    def runs():
        import numpy as np

        arc, dist = (np.ascontiguousarray(m, dtype=float).reshape(-1) for m in build(points, s, length, size))
        near = ~(np.isnan(arc) & (dist == np.inf))
        edges = np.flatnonzero(np.diff(np.concatenate([[False], near, [False]]).astype(np.int8)))
        return {"edges": array.array("q", edges.tolist()), "arc": arc[near], "dist": dist[near]}

    def whole(found):
        edges, m = found["edges"], len(found["arc"])
        return (len(edges) % 2 == 0 and len(found["dist"]) == m and (not edges or 0 <= edges[0] and edges[-1] <= n)
                and all(a < b for a, b in zip(edges, edges[1:])) and sum(edges[1::2]) - sum(edges[0::2]) == m)

    found = cached("truth", _digest(points, s, length, size, params),
                   {"edges": ("q", (None,)), "arc": ("d", (None,)), "dist": ("d", (None,))}, runs, check=whole)
    return tuple(_expand(found["edges"], found[name], far, n, shape) for name, far in zip(("arc", "dist"), _FAR))


def _expand(edges, near, far, n, shape):
    """A (rows, cols) read-only memoryview of ``n`` floats: ``far`` but in the runs of
    cells [edges[2i], edges[2i+1]), which hold ``near`` in order."""
    cells = bytearray(far) * n
    near = near.cast("B")
    at = 0
    for i in range(0, len(edges), 2):
        a, b = edges[i] * 8, edges[i + 1] * 8
        cells[a:b] = near[at:at + b - a]
        at += b - a
    return memoryview(cells).toreadonly().cast("d", shape)
