"""Interpreter differences, resolved once, at import time: every brick-path module
imports ``json``, ``os`` and ``struct`` from here, never by itself.

- ``json``, ``os``, ``struct``: LEGO's EV3 MicroPython (Pybricks v2.0, a MicroPython
  v1.11 core) has only the ``u`` names (``ujson``, ``uos``, ``ustruct``); today's
  MicroPython has both, CPython only the plain ones. The ``u`` name is tried first,
  except on CPython, where a PyPI package of that name (ultrajson) could shadow the
  standard module (../shared/tools/README.md).
- ``dumps``: compact JSON. ``ujson.dumps`` of the v1.11 core takes one argument (no
  ``separators``), and writes ", " and ": " between items, which is still JSON.
- ``crc32``: CPython and recent MicroPython ``binascii`` have it; older MicroPython
  builds may be compiled without it (``MICROPY_PY_BINASCII_CRC32``), so a table-driven
  fallback gives the same IEEE 802.3 checksum (zlib's).
- ``sync``: CPython needs ``os.fsync`` after ``flush``; MicroPython's ``os`` has no
  ``fsync`` and its ``flush`` already syncs (docs/ev3-facts.md, "MicroPython for tests").
- ``sync_dir``: on POSIX CPython a new file's directory entry is only durable after the
  directory itself is fsynced (fsync(2), "Notes"); MicroPython cannot, so it is a no-op.
"""

import sys


def _module(name):
    if sys.implementation.name != "cpython":
        try:
            return __import__("u" + name)
        except ImportError:
            pass
    return __import__(name)


json = _module("json")
os = _module("os")
struct = _module("struct")

_crc32 = getattr(_module("binascii"), "crc32", None)

__all__ = ["json", "os", "struct", "dumps", "crc32", "sync", "sync_dir", "missing"]

try:
    json.dumps([], separators=(",", ":"))
    _COMPACT = True
except TypeError:  # the v1.11 core: "function doesn't take keyword arguments"
    _COMPACT = False


def dumps(value):
    """``value`` as JSON text, compact where the interpreter can."""
    if _COMPACT:
        return json.dumps(value, separators=(",", ":"))
    return json.dumps(value)


_POLY = 0xEDB88320
_TABLE = None


def _table():
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ _POLY if c & 1 else c >> 1
        table.append(c)
    return table


def crc32_pure(data, crc=0):
    """CRC-32 (IEEE 802.3, as zlib) in pure Python, for builds without binascii.crc32."""
    global _TABLE
    if _TABLE is None:
        _TABLE = _table()
    table = _TABLE
    crc ^= 0xFFFFFFFF
    for byte in data:
        crc = table[(crc ^ byte) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


if _crc32 is not None:
    try:
        _crc32(b"", 0)
    except TypeError:  # pragma: no cover - a build whose crc32 takes no start value
        _crc32 = None


def crc32(data, crc=0):
    """The CRC-32 of ``data`` continuing from ``crc``, as an unsigned 32-bit int."""
    if _crc32 is None:
        return crc32_pure(data, crc)
    return _crc32(data, crc) & 0xFFFFFFFF


_FSYNC = getattr(os, "fsync", None)


def sync(f):
    """Push a written file's data to the device (flush, then fsync where it exists)."""
    f.flush()
    if _FSYNC is not None:
        _FSYNC(f.fileno())


def sync_dir(path):
    """Make the entry of a newly created file ``path`` durable (POSIX CPython only)."""
    if _FSYNC is None or not hasattr(os, "O_DIRECTORY"):
        return
    cut = path.rfind("/")
    directory = path[:cut] if cut > 0 else ("/" if cut == 0 else ".")
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        _FSYNC(fd)
    finally:
        os.close(fd)


def missing(error):
    """Whether an OSError says the file does not exist (ENOENT is 2 on both)."""
    code = getattr(error, "errno", None)
    if code is None and error.args:
        code = error.args[0]
    return code == 2
