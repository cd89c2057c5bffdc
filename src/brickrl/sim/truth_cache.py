"""The line's truth maps kept on disk, so a process does not rebuild them.

Building the vamplew circuit's maps (``track._truth_maps``) takes about 0.3 s, more
than a short run's learning, and every process (each sweep worker) did it. They are
saved once per track and version as an uncompressed ``.npz`` (NumPy arrays only, read
with ``allow_pickle=False``) under the user's cache directory: ``$BRICKRL_CACHE_DIR``,
else ``$XDG_CACHE_HOME/brickrl``, else ``~/.cache/brickrl`` (the XDG base directory
convention). A file's name and contents carry a digest of everything the maps depend
on (the points, their arc lengths, the mat size, the cell and band sizes, this
format's version); a file whose digest, shapes or types differ, or whose archive is
damaged (the zip CRC), is ignored and rebuilt. A cache that cannot be written is
skipped: the maps are then built in memory, as before.
"""

import hashlib
import math
import os
import tempfile
import zipfile

import numpy as np

VERSION = 1
"""Bump when the maps' meaning changes (``track._truth_maps``): old files then miss."""


def cache_dir():
    """The directory the maps are cached in."""
    explicit = os.environ.get("BRICKRL_CACHE_DIR")
    if explicit:
        return explicit
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "brickrl")


def _digest(points, s, length, size, params):
    h = hashlib.sha256()
    h.update("truth-maps v{} {!r} {!r} {!r}".format(VERSION, float(length), tuple(map(float, size)),
                                                     tuple(map(float, params))).encode())
    h.update(np.ascontiguousarray(points, dtype=float).tobytes())
    h.update(np.ascontiguousarray(s, dtype=float).tobytes())
    return h.hexdigest()


def _read(path, digest, shape):
    """The cached (arc, dist), or None when the file is missing, damaged or another's."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if sorted(data.files) != ["arc", "digest", "dist"] or str(data["digest"]) != digest:
                return None
            arc, dist = data["arc"], data["dist"]
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    if arc.shape != shape or dist.shape != shape or arc.dtype != np.float64 or dist.dtype != np.float64:
        return None
    return arc, dist


def _write(path, digest, arc, dist):
    """Save atomically (a reader never sees half a file); give up quietly if it cannot."""
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, arc=arc, dist=dist, digest=np.array(digest))
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass


def cached(kind, digest, shapes, build):
    """Arrays named as in ``shapes`` (name -> (shape, dtype)), from the cache file of
    ``kind`` and ``digest`` when it holds them as expected, else ``build()`` (a dict of
    them), saved for the next process."""
    path = os.path.join(cache_dir(), "{}-{}.npz".format(kind, digest[:24]))
    try:
        with np.load(path, allow_pickle=False) as data:
            if sorted(data.files) == sorted(list(shapes) + ["digest"]) and str(data["digest"]) == digest:
                arrays = {name: data[name] for name in shapes}
                if all(arrays[k].shape == shape and arrays[k].dtype == dtype for k, (shape, dtype) in shapes.items()):
                    return arrays
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        pass
    arrays = build()
    _save(path, dict(arrays, digest=np.array(digest)))
    return arrays


def digest_of(*parts):
    """A digest of ``parts`` (text is encoded, arrays hashed by their bytes)."""
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(repr(part).encode())
    return h.hexdigest()


def _save(path, arrays):
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **arrays)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass


def load_or_build(build, points, s, length, size, params):
    """The maps ``build(points, s, length, size)`` returns, from the cache when it holds
    them; ``params`` are the builder's other constants (part of the digest)."""
    cell = params[0]
    shape = (int(math.ceil(size[1] / cell)), int(math.ceil(size[0] / cell)))
    digest = _digest(points, s, length, size, params)
    path = os.path.join(cache_dir(), "truth-{}.npz".format(digest[:24]))
    cached = _read(path, digest, shape)
    if cached is not None:
        return cached
    arc, dist = build(points, s, length, size)
    _write(path, digest, arc, dist)
    return arc, dist
