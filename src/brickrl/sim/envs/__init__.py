"""Gymnasium environments over the simulated tasks, one module each, for interoperability.

Each task's record (``core.tasks``) names its environment's id and entry point:
``brickrl/LineFollow-v0`` (``line_follow``), ``brickrl/BeaconSeek-v0`` (``beacon_seek``),
``brickrl/Walker-v0`` (``walker``) and any new task's are registered by ``import
brickrl`` (the table is ``brickrl.ENVS``), with Gymnasium imported before or after it.
What they share (seeding, reset options, pickling, rendering) is in ``base``. brickrl's
own trainer drives the simulators directly, without Gymnasium, for speed. Each
environment class is imported from its module on first use.
"""

from .base import SimEnv


def _entry_points():
    from brickrl.core.tasks import records

    entries = (r["env"][1] for r in records().values() if r.get("env"))
    return dict((e.partition(":")[2], e) for e in entries if e.startswith(__name__ + "."))


def __getattr__(name):
    if name == "__all__":
        return ["SimEnv"] + sorted(_entry_points())
    entry = _entry_points().get(name)
    if entry is None:
        raise AttributeError("module {!r} has no attribute {!r}".format(__name__, name))
    from brickrl.core.tasks import load

    return load(entry)


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")))
