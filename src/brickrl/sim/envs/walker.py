"""Vamplew's four-legged walker as a Gymnasium environment: ``brickrl/Walker-v0``.

Description:
    Two motors each drive one side's pair of legs through a crank; a contact sensor
    above each motor is pressed when that side's legs are highest; a light sensor at
    the front looks down at a grey gradient (``gradient`` mat), darker behind. The
    robot shuffles toward the light end only when its two sides move out of phase.

Action Space:
    ``Discrete(3)``: both motors, left only, right only (``action_names``,
    ``get_action_meanings()``).

Observation Space:
    ``Box(-0.5, 0.5, (3,), float32)``: for each motor the steps it has run since its
    contact sensor was last pressed, and their difference, scaled; ``encoders=True``
    adds six features from the motor encoders (``Box`` of 9).

Starting State:
    At rest with both sides' legs highest, 300 mm from the mat's dark end, facing the
    light end; or ``reset(options={"pose": (x_mm, y_mm, theta_rad)})``, at rest.

Reward:
    +1 when the light reading rose by more than ``dead_band`` since the last step, -1
    when it fell by more, else 0 (the paper's reward, noisy by design: see
    ``info["distance_mm"]`` and ``info["speed_mm_s"]`` for the truth).

Episode End:
    Terminated when the robot or its light sensor leaves the mat; truncated by the
    registration's ``TimeLimit`` after 400 steps. No reward threshold: the paper's
    robot never learned to walk, and the noisy reward does not measure walking.

Arguments:
    render_mode: None or "rgb_array"; pause: the heuristic gait's pause in steps;
    other keywords go to ``sim.walker.WalkerSim`` (mat, legs, light, stop_action,
    encoders, reward, dead_band, period_ms, max_count), except ``seed``: seed with
    ``reset(seed=...)``.

References:
    P. Vamplew, "Lego Mindstorms Robots as a Platform for Teaching Reinforcement
    Learning", Sections 3.1, 5.1 and 6.
"""

import numpy as np
from gymnasium import spaces

from brickrl.core.tasks.walker import ACTION_NAMES, PauseGait

from ..walker import WalkerSim
from .base import SimEnv

PAUSE = 5


class WalkerEnv(SimEnv):
    """The walker; see the module docstring. ``self.sim`` is its ``WalkerSim``."""

    action_names = ACTION_NAMES

    def __init__(self, render_mode=None, pause=PAUSE, **options):
        self.gait = PauseGait(pause)
        super().__init__(render_mode, **options)
        self.observation_space = spaces.Box(-0.5, 0.5, shape=(self.sim.n_features,), dtype=np.float32)
        self.action_space = spaces.Discrete(self.sim.n_actions)

    def _make_sim(self, **options):
        return WalkerSim(seed=0, **options)  # the world's noise is reseeded by every reset

    def heuristic(self, obs):
        """Vamplew's pause gait (``core.tasks.walker.PauseGait``): each side pauses
        ``pause`` steps when its contact sensor is pressed, so the sides fall out of
        phase. It reads the contact sensors, not ``obs``: call it once per step, with
        the latest observation, from the current state of this env."""
        return self.gait.act(self.sim.brick)

    def _on_reset(self, info):
        self.gait.reset()
