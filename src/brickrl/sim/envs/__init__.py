"""Gymnasium environments over the simulated tasks, one module each, for interoperability.

``brickrl/LineFollow-v0`` (``line_follow``), ``brickrl/BeaconSeek-v0`` (``beacon_seek``)
and ``brickrl/Walker-v0`` (``walker``) are registered by ``import brickrl`` (the table
is ``brickrl.ENVS``), with Gymnasium imported before or after it. What they share
(seeding, reset options, pickling, rendering) is in ``base``. brickrl's own trainer
drives the simulators directly, without Gymnasium, for speed.
"""

from .base import SimEnv
from .beacon_seek import BeaconSeekEnv
from .line_follow import LineFollowEnv
from .walker import WalkerEnv

__all__ = ["SimEnv", "BeaconSeekEnv", "LineFollowEnv", "WalkerEnv"]
