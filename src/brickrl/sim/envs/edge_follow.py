"""The single-sensor edge follower as a Gymnasium environment: ``brickrl/EdgeFollow-v0``.

Description:
    The EV3 Education set's driving base, one colour sensor under its front, follows
    one edge of the black circuit (3.48 m, 10 bends) on the white ``vamplew`` mat.

Action Space:
    ``Discrete(5)``: 0 forward, 1 left, 2 right, 3 sharp-left, 4 sharp-right (Move
    Steering 0, -20, 20, -50, 50; ``action_names``, ``get_action_meanings()``).

Observation Space:
    ``Box(-0.5, 0.5, (2,), float32)``: the reflected light calibrated to -0.5 over the
    line and 0.5 over paper (0 on the edge), now and at the decision before.

Starting State:
    The sensor on the task's edge at a point drawn uniformly along the circuit, facing
    along the line, within 5 mm and 3 degrees (``start="straight"``: half way along the
    first straight, as ``brickrl train`` starts); or ``reset(options={"pose": (x_mm,
    y_mm, theta_rad)})`` with the sensor within 100 mm of the line.

Reward:
    ``"progress"`` (default): the true progress along the circuit in this step, in
    laps, made on the task's edge, so a lap on it returns 1; following the line
    backwards returns less than nothing, and so does any move along the other edge,
    forward or backwards (this task's hack; ``sim.edge_follow.edge_progress``). ``"forward-on-edge"`` and
    ``"on-edge"`` are the sensor's own rewards (``core.tasks.edge_follow``), which pay
    for either edge; a callable ``reward(obs, action, next_obs)`` is also taken.
    ``info["wrong_edge_decisions"]`` counts the decisions on the other edge.

Episode End:
    Terminated on a lap or when the robot's centre leaves the mat; truncated by the
    registration's ``TimeLimit`` after 5000 steps (the heuristic laps in about 1700).
    ``spec.reward_threshold`` is 0.99: a lap under ``"progress"``.

Arguments:
    render_mode: None or "rgb_array"; reward: see Reward; other keywords go to
    ``sim.edge_follow.EdgeFollowSim`` (edge, period_ms, power, gain, light, start,
    start_jitter, surface_margin), except ``seed``: seed with ``reset(seed=...)``.

References:
    P. Vamplew, "Lego Mindstorms Robots as a Platform for Teaching Reinforcement
    Learning", Sections 3.2 and 5.2.
"""


import numpy as np
from gymnasium import spaces

from brickrl.core.tasks.edge_follow import ACTION_NAMES, DEFAULT_REWARD, REWARDS

from ..edge_follow import EdgeFollowSim, edge_progress
from ..track import BAND_MM
from .base import PROGRESS, ProgressEnv



class EdgeFollowEnv(ProgressEnv):
    """The edge follower; see the module docstring. ``self.sim`` is its ``EdgeFollowSim``."""

    action_names = ACTION_NAMES
    task_rewards = REWARDS

    def __init__(self, render_mode=None, reward=PROGRESS, **options):
        super().__init__(render_mode, reward=reward, **options)
        self.observation_space = spaces.Box(-0.5, 0.5, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Discrete(self.sim.n_actions)

    def _make_sim(self, reward, start="anywhere", **options):
        # The calibration samples the sensor with the world's noise: a fixed seed makes it
        # the same in every instance (reset reseeds the noise per episode). A learner that
        # starts where the lap starts meets the later bends only once it gets past the
        # earlier ones: PPO started there learned to follow the edge up to the first right
        # bend and no further, so the env starts anywhere along the circuit.
        return EdgeFollowSim(reward=DEFAULT_REWARD if reward == PROGRESS else reward, seed=0, start=start,
                             **options)

    def heuristic(self, obs):
        """The proportional edge follower (``core.tasks.edge_follow.proportional``), about 1700 steps a lap."""
        return self.sim.task.heuristic(obs)

    def _paid(self, gained, info):
        return super()._paid(edge_progress(gained, info["wrong_edge"]), info)

    def _place(self):
        w, track = self.sim.world, self.sim.track
        if track.locate(*self.sim.truth_point())[0] is None:
            raise ValueError("pose {} puts the colour sensor more than {:g} mm from the line".format(
                (w.x, w.y, w.theta), BAND_MM))
        self.sim.reset_truth()
        return self.sim.task.reset(self._rng)
