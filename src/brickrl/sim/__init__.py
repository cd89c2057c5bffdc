"""The simulator: mats, robots, EV3 sensor models, and the two papers' tasks.

CPython and numpy. ``World`` moves a robot on a ``Mat``; ``SimBrick`` is the world as
a ``core.brick.Brick``; ``LineFollowSim``, ``BeaconSim`` and ``WalkerSim`` (on a
``WalkerWorld``, the legged robot) run the core's tasks and report the truth; ``envs``
wraps them for Gymnasium (registered on import).
"""

from .beacon import BeaconSim
from .brick import SimBrick
from .envs import BeaconSeekEnv, LineFollowEnv, WalkerEnv, register
from .line_follow import LineFollowSim
from .mats import Mat, load_mat, make_mat
from .robots import ROBOTS, RobotSpec, robot_spec
from .sensors import InfraredModel, LightModel
from .walker import WalkerSim
from .walker_world import WalkerBrick, WalkerSpec, WalkerWorld
from .world import World

register()

__all__ = ["BeaconSim", "SimBrick", "BeaconSeekEnv", "LineFollowEnv", "LineFollowSim", "Mat",
           "load_mat", "make_mat", "ROBOTS", "RobotSpec", "robot_spec", "InfraredModel",
           "LightModel", "World", "register", "WalkerEnv", "WalkerSim", "WalkerBrick", "WalkerSpec",
           "WalkerWorld"]
