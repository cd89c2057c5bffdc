"""Line following with two light sensors (Vamplew, Section 3.2).

Description:
    A wheeled robot with two light sensors side by side at its front follows a black
    line on white. The line is wide enough for both sensors to sit over it when the
    robot is aligned with it.

Action Space:
    3 actions. FORWARD: both motors equal. LEFT: left motor slowly backward, right
    motor faster forward. RIGHT: the mirror image.

Observation Space:
    [left, right]: the two reflected-light readings calibrated to -0.5 (dark line)
    .. 0.5 (white), from a light and a dark sample (``core.features.Calibration``).

Reward:
    A callable ``reward(obs, action, next_obs) -> float``. Built in:
    ``on_track``: 1 whenever the robot is still on the line after the step, the
    paper's first signal, which it learned to exploit by reversing down a straight;
    ``forward_on_track``: 1 only when the action was FORWARD and the robot is still
    on the line, the paper's fix. "On the line" is the paper's test: the sum of the
    two calibrated readings below a threshold.

Episode End:
    When ``episode_over()`` says so: in the simulator, the robot left the mat or
    completed a lap; on a real robot, a button press. Step limits belong to the runner.

Arguments:
    brick: a ``core.brick.Brick``; calibration: a ``Calibration``; reward: a name or a
    callable; period_ms: the decision period; powers: (forward, turn_fast,
    turn_slow) motor powers in %.

References:
    P. Vamplew, "Lego Mindstorms Robots as a Platform for Teaching Reinforcement
    Learning", Sections 3.2 and 5.2, Table 1.
"""

from .. import checks

FORWARD, LEFT, RIGHT = 0, 1, 2
ACTION_NAMES = ("forward", "left", "right")

ON_TRACK_THRESHOLD = 0.5
"""Calibrated readings sum below this: at least one sensor is mostly over the line."""


def on_track(obs, action, next_obs):
    """1 if the robot is still on the line after the step, else 0 (Vamplew's first signal)."""
    return 1.0 if next_obs[0] + next_obs[1] < ON_TRACK_THRESHOLD else 0.0


def forward_on_track(obs, action, next_obs):
    """1 if the action was FORWARD and the robot is still on the line (Vamplew's fix)."""
    return 1.0 if action == FORWARD and next_obs[0] + next_obs[1] < ON_TRACK_THRESHOLD else 0.0


REWARDS = {"on-track": on_track, "forward-on-track": forward_on_track}
DEFAULT_REWARD = "forward-on-track"
"""Vamplew's fixed reward (Section 5.2): paid only for driving forward on the line."""


class LineFollowTask:
    """The line-following task over any Brick.

    ``step`` returns (obs, reward, terminated) as the core loop expects.
    """

    n_actions = 3
    n_features = 2

    def __init__(self, brick, calibration, episode_over, reward=DEFAULT_REWARD,
                 period_ms=30, powers=(15, 15, 6)):
        period_ms = checks.count("period_ms", period_ms)
        if len(powers) != 3:
            raise ValueError("powers must be (forward, turn_fast, turn_slow), got {!r}".format(powers))
        for p in powers:
            checks.number("powers", p)
            if not 0 <= p <= 100:
                raise ValueError("powers must be in 0..100, got {!r}".format(powers))
        self.brick = brick
        self.calibration = calibration
        self.episode_over = episode_over
        self.reward = checks.reward(reward, REWARDS)
        self.period_ms = period_ms
        forward, fast, slow = powers
        self.commands = ((forward, forward), (-slow, fast), (fast, -slow))
        self.obs = None

    def observe(self):
        """The calibrated [left, right] readings."""
        scale = self.calibration.scale
        return [scale(self.brick.light("left")), scale(self.brick.light("right"))]

    def reset(self, rng):
        """Read the first observation (the robot has been placed by the world or a user)."""
        self.obs = self.observe()
        return self.obs

    def step(self, action):
        checks.index("action", action, 3)
        left, right = self.commands[action]
        self.brick.drive(left, right)
        self.brick.wait(self.period_ms)
        obs = self.observe()
        r = self.reward(self.obs, action, obs)
        checks.number("reward", r)
        self.obs = obs
        return obs, r, self.episode_over()

    def heuristic(self, obs):
        """Vamplew's ratio follower (``ratio_heuristic``)."""
        return ratio_heuristic(obs)


def ratio_heuristic(obs, ratio=1.5, floor=0.05):
    """Vamplew's hand-written follower: the ratio of the two readings picks the action.

    Calibrated readings (-0.5..0.5) are shifted to ``floor``..1 + ``floor`` (the dark
    line then reads about 5% of white paper), and when one side is ``ratio`` times
    darker than the other the robot turns toward it, else goes forward. The paper
    gives no thresholds; with these defaults and the simulator's default Roverbot the
    heuristic takes about 2200 decisions per lap of the ``vamplew`` mat, against the
    paper's "around 2300".
    """
    left, right = obs[0] + 0.5 + floor, obs[1] + 0.5 + floor
    if right > ratio * left:
        return LEFT
    if left > ratio * right:
        return RIGHT
    return FORWARD


def robot(brick, options, calibration, reward):
    """The task over a real robot (``hardware.robot_task``): (build, figures, ending).
    A robot knows none of the simulator's truth."""

    def build(episode_over):
        return LineFollowTask(brick, calibration, episode_over, reward or DEFAULT_REWARD,
                              options["period_ms"])

    return build, lambda: dict((name, None) for name in RECORD["truth"]), None


RECORD = {
    "name": "line-follow",
    "doc": "Vamplew's two-sensor line follower on the vamplew mat (3 actions)",
    "actions": ACTION_NAMES,
    "rewards": (DEFAULT_REWARD,) + tuple(r for r in sorted(REWARDS) if r != DEFAULT_REWARD),
    # LEGO's drive convention: B (left) and C (right); the light sensors on 1 and 4.
    "ports": {"left": "outB", "right": "outC", "lights": {"left": "in1", "right": "in4"}},
    "readings": (("light", "left"), ("light", "right"), ("buttons",)),
    "calibration": True,
    "truth": ("progress", "best_progress", "bends", "lap"),
    "sim": "brickrl.sim.line_follow:LineFollowSim",
    # A lap is 2200-2300 decisions (Vamplew); the threshold is sim.envs.line_follow's.
    "env": ("brickrl/LineFollow-v0", "brickrl.sim.envs.line_follow:LineFollowEnv", 5000, 0.99),
    "robot": "brickrl.core.tasks.line_follow:robot",
    "spec": "brickrl.experiments.tasks.line_follow:SPEC",
    "fused": "brickrl.experiments.engines.fused:line_follow_loop",
    "batch": "brickrl.experiments.engines.batch_line_follow:supports",
}
