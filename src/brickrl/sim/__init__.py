"""The simulator: mats, robots, EV3 sensor models, and the two papers' tasks.

CPython (NumPy where it draws or builds caches). ``World`` moves a robot on a ``Mat``;
``SimBrick`` is the world as a ``core.brick.Brick``; ``LineFollowSim``, ``BeaconSim``
and ``WalkerSim`` (on a ``WalkerWorld``, the legged robot) run the core's tasks and
report the truth; ``envs`` wraps them for Gymnasium. Each name is imported from its
module on first use, so that a process loads only the simulators it runs, and the
trainer, which drives the simulators directly, never imports Gymnasium.
"""

import importlib

_MODULES = {
    "BeaconSim": ".beacon", "SimBrick": ".brick", "LineFollowSim": ".line_follow", "Mat": ".mats",
    "load_mat": ".mats", "make_mat": ".mats", "ROBOTS": ".robots", "RobotSpec": ".robots",
    "robot_spec": ".robots", "InfraredModel": ".sensors", "LightModel": ".sensors", "WalkerSim": ".walker",
    "WalkerBrick": ".walker_world", "WalkerSpec": ".walker_world", "WalkerWorld": ".walker_world",
    "World": ".world", "BeaconSeekEnv": ".envs", "LineFollowEnv": ".envs", "WalkerEnv": ".envs",
}

__all__ = ["BeaconSim", "SimBrick", "BeaconSeekEnv", "LineFollowEnv", "LineFollowSim", "Mat",
           "load_mat", "make_mat", "ROBOTS", "RobotSpec", "robot_spec", "InfraredModel",
           "LightModel", "World", "WalkerEnv", "WalkerSim", "WalkerBrick", "WalkerSpec",
           "WalkerWorld"]


def __getattr__(name):
    module = _MODULES.get(name)
    if module is None:
        raise AttributeError("module {!r} has no attribute {!r}".format(__name__, name))
    return getattr(importlib.import_module(module, __name__), name)


def __dir__():
    return sorted(set(globals()) | set(__all__))
