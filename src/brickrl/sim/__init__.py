"""The simulator: mats, robots, EV3 sensor models, and the two papers' tasks.

CPython and numpy. ``World`` moves a robot on a ``Mat``; ``SimBrick`` is the world as
a ``core.brick.Brick``; ``LineFollowSim``, ``BeaconSim`` and ``WalkerSim`` (on a
``WalkerWorld``, the legged robot) run the core's tasks and report the truth; ``envs``
wraps them for Gymnasium. The env classes are imported on first use, so that the
trainer, which drives the simulators directly, never imports Gymnasium.
"""

import importlib

from .beacon import BeaconSim
from .brick import SimBrick
from .line_follow import LineFollowSim
from .mats import Mat, load_mat, make_mat
from .robots import ROBOTS, RobotSpec, robot_spec
from .sensors import InfraredModel, LightModel
from .walker import WalkerSim
from .walker_world import WalkerBrick, WalkerSpec, WalkerWorld
from .world import World

_ENVS = ("BeaconSeekEnv", "LineFollowEnv", "WalkerEnv")

__all__ = ["BeaconSim", "SimBrick", "BeaconSeekEnv", "LineFollowEnv", "LineFollowSim", "Mat",
           "load_mat", "make_mat", "ROBOTS", "RobotSpec", "robot_spec", "InfraredModel",
           "LightModel", "World", "WalkerEnv", "WalkerSim", "WalkerBrick", "WalkerSpec",
           "WalkerWorld"]


def __getattr__(name):
    if name in _ENVS:
        return getattr(importlib.import_module(".envs", __name__), name)
    raise AttributeError("module {!r} has no attribute {!r}".format(__name__, name))
