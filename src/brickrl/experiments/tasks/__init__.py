"""The built-in tasks' specs (``taskspec.TaskSpec``), one module each; importing a module
registers its spec. A new task adds its module here."""

from . import beacon, line_follow, walker  # noqa: F401
