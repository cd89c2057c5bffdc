"""The SOQ paper's beacon search as a Gymnasium environment: ``brickrl/BeaconSeek-v0``.

Description:
    A tracked robot with an infrared sensor at its front, in a walled 2 x 1.6 m arena,
    must reach the IR beacon (300 mm in from the right wall, half way up) and face it.

Action Space:
    ``Discrete(8)``: forward, backward, spin left and right (two sizes each), arc left
    and right (``action_names``, ``get_action_meanings()``).

Observation Space:
    ``Discrete(1002)`` by default: heading (25 bins over -25..25) x distance (40 bins
    over 0..100) of the beacon reading while it is seen, and two "not seen" states by
    the side it was last seen on (``heading_bins``, ``distance_bins`` change it).

Starting State:
    A random pose clear of the walls and away from the beacon, facing any way; or
    ``reset(options={"pose": (x_mm, y_mm, theta_rad)})``.

Reward:
    +10 on arrival, -0.1 per step, and ``-crash_cost`` (default 10) for hitting a wall.
    The core task's default ``crash_cost`` of 1 (10 step costs) makes crashing at once
    a better return than a long search, and Stable-Baselines3's PPO can settle on it
    (0 of 10 greedy arrivals in some runs); at 10 a crash costs as much as an arrival
    pays, and PPO arrived in every run measured (``benchmarks/sb3_check.py``).

Episode End:
    Terminated on arrival (close to the beacon and facing it, ``BeaconSim.arrived``)
    or on hitting a wall; truncated by the registration's ``TimeLimit`` after 500 steps.
    ``spec.reward_threshold`` is 5: about the hand-written heuristic's mean return.

Arguments:
    render_mode: None or "rgb_array"; crash_cost; other keywords go to
    ``sim.beacon.BeaconSim`` (mat, robot, beacon, infrared, period_ms, the arrival
    test's settings, heading_bins, distance_bins, arrival_reward, step_cost), except
    ``seed``: seed with ``reset(seed=...)``.

References:
    K. Xu, F. Wu, J. Zhao, "Simplified Online Q-Learning for LEGO EV3 Robot",
    Section III.
"""

from gymnasium import spaces

from brickrl.core.tasks.beacon import ACTION_NAMES

from ..beacon import BeaconSim
from .base import SimEnv
from .frames import BEACON

CRASH_COST = 10.0
BEACON_MM = 40.0
"""The beacon's radius in a frame (LEGO's IR beacon is about 8 cm across)."""


class BeaconSeekEnv(SimEnv):
    """The beacon search; see the module docstring. ``self.sim`` is its ``BeaconSim``."""

    action_names = ACTION_NAMES

    def __init__(self, render_mode=None, crash_cost=CRASH_COST, **options):
        super().__init__(render_mode, crash_cost=crash_cost, **options)
        self.observation_space = spaces.Discrete(self.sim.n_states)
        self.action_space = spaces.Discrete(self.sim.n_actions)

    def _make_sim(self, **options):
        return BeaconSim(seed=0, **options)  # the world's noise is reseeded by every reset

    def heuristic(self, obs):
        """The hand-written seeker (``BeaconTask.heuristic``): turn toward the beacon's
        heading, forward when centred, spin toward the side last seen when it is not seen."""
        return self.sim.task.heuristic(int(obs))

    def _draw(self, frame, image):
        bx, by = self.sim.world.beacon_at
        frame.disc(image, bx, by, BEACON_MM, BEACON)
        frame.robot(image, self.sim.world)
