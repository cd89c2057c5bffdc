"""Vamplew's walking task in the simulator: the core task plus the truth.

``WalkerSim`` runs ``core.tasks.walker.WalkerTask`` over a ``WalkerBrick`` on the
``gradient`` mat and also reports what the robot cannot sense (``info()``): the true
distance walked, in mm, so that results never rest on the noisy light signal. Every
episode starts from the symmetric resting position near the mat's dark end, facing
the light end (Section 5.1); it ends when the robot walks off the mat.
"""

import random

from brickrl.core.tasks.walker import WalkerTask

from .mats import make_mat
from .sensors import LightModel
from .walker_world import SIDES, WALKER_BODY, WalkerBrick, WalkerSpec, WalkerWorld

START_X_MM = 300.0
LIGHT = LightModel(height_gain=0.004)
"""Vamplew's noise (10% of range) and a reading that falls 0.4% per mm of height."""


class WalkerSim:
    """The walker on a gradient.

    Args:
        mat: a mat name or ``Mat``, dark at x = 0 and lighter toward +x.
        seed: seeds the world's light noise and motor jitter.
        legs: the ``WalkerSpec`` (slip rate, phase lock, traction, ...).
        light: the front sensor's ``LightModel``.
        stop_action: "coast" or "brake" (braking slows the slippage).
        encoders: add the motor encoder angles to the observation.
        task_options: passed to ``WalkerTask`` (reward, dead_band, period_ms, max_count).
    """

    def __init__(self, mat="gradient", seed=0, legs=WalkerSpec(), light=LIGHT, stop_action="coast",
                 encoders=False, substep_ms=25, **task_options):
        self.mat = make_mat(mat) if isinstance(mat, str) else mat
        self.world = WalkerWorld(self.mat, random.Random(seed), legs, light, stop_action, substep_ms)
        self.brick = WalkerBrick(self.world)
        self.task = WalkerTask(self.brick, self.episode_over, encoders=encoders,
                               gear_ratio=legs.gear_ratio, **task_options)
        self.n_actions = self.task.n_actions
        self.n_features = self.task.n_features
        self.steps = 0
        self.world.set_pose(*self.start_pose())

    def start_pose(self):
        """(x, y, theta) of every episode's start: near the dark end, across the middle,
        facing the light end."""
        return START_X_MM, self.mat.height / 2.0, 0.0

    def reseed(self, seed):
        """Reseed the world's noise and slip: an episode's own randomness (the trainer's
        per-episode seed), apart from the start pose drawn in ``reset``."""
        self.world.rng = random.Random(seed)

    def reset(self, rng):
        """Place the robot at rest at the start and read the first observation."""
        self.world.set_pose(*self.start_pose())
        self.steps = 0
        return self.task.reset(rng)

    def step(self, action):
        self.steps += 1
        return self.task.step(action)

    def episode_over(self):
        """The robot, or its light sensor, has left the mat."""
        return self.world.off_mat() or not self.mat.contains(*self.world.point(*WALKER_BODY.light_sensors["front"]))

    def info(self):
        """The truth the robot cannot sense."""
        w = self.world
        seconds = w.time_ms / 1000.0
        return {
            "distance_mm": w.distance_mm,
            "speed_mm_s": w.distance_mm / seconds if seconds else 0.0,
            "steps": self.steps,
            "time_ms": w.time_ms,
            "phase_difference_deg": w.phase_difference(),
            "left_crank_deg": w.cranks[0],
            "right_crank_deg": w.cranks[1],
            "touch": [w.touch(s) for s in SIDES],
            "off_mat": self.episode_over(),
            "x": w.x,
            "y": w.y,
            "theta": w.theta,
        }

