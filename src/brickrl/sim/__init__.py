"""The simulator: mats, robots, EV3 sensor models, and the tasks' simulators.

CPython (NumPy where it draws or builds caches). ``World`` moves a robot on a ``Mat``;
``SimBrick`` is the world as a ``core.brick.Brick``; each task's simulator
(``LineFollowSim``, ``BeaconSim``, ``WalkerSim`` on a ``WalkerWorld``, the legged robot,
and any other task's) runs the core's task and reports the truth; ``envs`` wraps them
for Gymnasium. The tasks' simulators and environments are the ones their records name
(``core.tasks``). Each name is imported from its module on first use, so that a process
loads only the simulators it runs, and the trainer, which drives the simulators
directly, never imports Gymnasium.
"""

import importlib

_MODULES = {
    "SimBrick": ".brick", "Mat": ".mats", "load_mat": ".mats", "make_mat": ".mats", "ROBOTS": ".robots",
    "RobotSpec": ".robots", "robot_spec": ".robots", "InfraredModel": ".sensors", "LightModel": ".sensors",
    "WalkerBrick": ".walker_world", "WalkerSpec": ".walker_world", "WalkerWorld": ".walker_world",
    "World": ".world",
}


def _task_entry_points():
    """Name -> "module:Name" of every task's simulator and Gymnasium environment."""
    from brickrl.core.tasks import records

    out = {}
    for r in records().values():
        for entry in (r.get("sim"), (r.get("env") or (None, None))[1]):
            if entry:
                out[entry.partition(":")[2]] = entry
    return out


def __getattr__(name):
    if name == "__all__":
        return sorted(set(_MODULES) | set(_task_entry_points()))
    module = _MODULES.get(name)
    if module is not None:
        return getattr(importlib.import_module(module, __name__), name)
    entry = _task_entry_points().get(name)
    if entry is None:
        raise AttributeError("module {!r} has no attribute {!r}".format(__name__, name))
    from brickrl.core.tasks import load

    return load(entry)


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")))
