"""The two file operations the store needs, behind an object that tests can replace.

A file system here is anything with:

- ``read(name)``: the file's bytes, or None when there is no such file;
- ``write(name, data, append)``: open for appending (or create/truncate when
  ``append`` is False), write ``data`` in one call, sync it to the device, close.
  When it returns, the data is durable.

``Files`` uses the interpreter's files; ``MemoryFS`` keeps them in a dict (the storage
experiment and most tests use it). A write is three steps, ``_open`` (truncating if
asked), ``_put`` and ``_sync``, so a test double can crash between or inside them.
"""

from . import compat
from .compat import os

__all__ = ["Files", "MemoryFS"]


class Files:
    """Real files, under an optional directory prefix.

    Args:
        root: prefix for every name ("" for names used as given).
    """

    def __init__(self, root=""):
        self.root = root.rstrip("/") + "/" if root else ""

    def read(self, name):
        try:
            f = open(self.root + name, "rb")
        except OSError as e:
            if compat.missing(e):
                return None
            raise
        try:
            return f.read()
        finally:
            f.close()

    def write(self, name, data, append):
        path = self.root + name
        created = not self._exists(path)
        f = open(path, "ab" if append else "wb")
        try:
            view = memoryview(data)
            done = 0
            while done < len(data):
                n = f.write(view[done:])
                done += len(data) - done if n is None else n
            compat.sync(f)
        finally:
            f.close()
        if created:
            compat.sync_dir(path)

    @staticmethod
    def _exists(path):
        try:
            os.stat(path)
            return True
        except OSError:
            return False


class MemoryFS:
    """Files as bytes in a dict, ``files``; every write is synced at once."""

    def __init__(self, files=None):
        self.files = dict(files) if files else {}

    def read(self, name):
        data = self.files.get(name)
        return None if data is None else bytes(data)

    def write(self, name, data, append):
        self._open(name, append)
        self._put(name, bytes(data))
        self._sync(name)

    def _open(self, name, append):
        if not append or name not in self.files:
            self.files[name] = b""

    def _put(self, name, data):
        self.files[name] = self.files[name] + data

    def _sync(self, name):
        pass
