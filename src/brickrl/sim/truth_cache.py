"""Arrays a process would otherwise rebuild, kept on disk: the line's truth maps, the
built-in mats' images and their sensor blur.

Building the vamplew circuit's maps (``track._truth_maps``) takes about 0.3 s and
drawing and blurring its mat about 0.08 s, more than a short run's learning, and every
process (each sweep worker) did it. Each is saved once per content and version as an
uncompressed ``.npz`` (NumPy arrays only, read with ``allow_pickle=False``) under the
user's cache directory: ``$BRICKRL_CACHE_DIR``, else ``$XDG_CACHE_HOME/brickrl``, else
``~/.cache/brickrl`` (the XDG base directory convention). A file's name and contents
carry a digest of everything it depends on (for the maps: the points, their arc
lengths, the mat size, the cell and band sizes, ``VERSION``); a file whose digest,
names, shapes or types differ, or whose archive is damaged (the zip CRC), is ignored
and rebuilt. A cache that cannot be written is skipped: the arrays are then built in
memory, as before.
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
    """The directory the arrays are cached in."""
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


def cached(kind, digest, shapes, build):
    """Arrays named as in ``shapes`` (name -> (shape, dtype)), from the cache file of
    ``kind`` and ``digest`` when it holds them as expected, else ``build()`` (a dict of
    them), saved for the next process."""
    path = os.path.join(cache_dir(), "{}-{}.npz".format(kind, digest[:24]))
    try:
        with np.load(path, allow_pickle=False) as data:
            if sorted(data.files) == sorted(list(shapes) + ["digest"]) and str(data["digest"]) == digest:
                arrays = {name: data[name] for name in shapes}
                if all(arrays[k].shape == shape and arrays[k].dtype == dtype
                       for k, (shape, dtype) in shapes.items()):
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
    maps = cached("truth", _digest(points, s, length, size, params),
                  {"arc": (shape, np.float64), "dist": (shape, np.float64)},
                  lambda: dict(zip(("arc", "dist"), build(points, s, length, size))))
    return maps["arc"], maps["dist"]
