"""Finding an infrared beacon with a tracked robot (Xu, Wu and Zhao, Section III).

Description:
    A tracked EV3 robot with an infrared sensor at its front, in beacon mode, must
    reach the IR beacon as fast as possible.

Action Space:
    8 actions: FORWARD, BACKWARD, SPIN_LEFT and SPIN_RIGHT (two sizes each, by power),
    ARC_LEFT and ARC_RIGHT (forward while turning).

Observation Space:
    One discrete state of ``n_states`` (default 1002): heading -25..25 in 25 bins x
    distance 0..100 in 40 bins while the beacon is seen, and two more states for
    "not seen", split by the side the beacon was last seen on, so that a search can
    be learned. About a thousand states, as in the paper.

Reward:
    ``arrival_reward`` on arrival, else ``-step_cost`` per step, and ``-crash_cost``
    when the robot hits a wall. Arrival is ``arrived_by_reading``: the step's own IR
    reading, close and straight ahead, in the simulator as on the robot.

Episode End:
    On arrival or on hitting a wall, as ``episode_over()`` reports; step limits belong
    to the runner.

Arguments:
    brick, episode_over, arrived, crashed: the Brick and the world's callables;
    heading_bins, distance_bins; period_ms; arrival_reward, step_cost, crash_cost.

References:
    K. Xu, F. Wu, J. Zhao, "Simplified Online Q-Learning for LEGO EV3 Robot",
    Section III: the IR sensor's useful range is about 80 cm, read as 0..100.
"""

from .. import checks
from ..features import Discretizer, StateIndex

FORWARD, BACKWARD, SPIN_LEFT, SPIN_RIGHT, SPIN_LEFT_SMALL, SPIN_RIGHT_SMALL, ARC_LEFT, ARC_RIGHT = range(8)
ACTION_NAMES = ("forward", "backward", "spin-left", "spin-right", "spin-left-small",
                "spin-right-small", "arc-left", "arc-right")
COMMANDS = ((60, 60), (-60, -60), (-50, 50), (50, -50), (-20, 20), (20, -20), (20, 60), (60, 20))

# Nearer than about 35 cm the IR readings are unreliable (ev3dev-lang-python #520):
# 45 of 100 (80 cm full scale, SOQ paper) is about 36 cm, just outside.
ARRIVE_DISTANCE = 45
ARRIVE_HEADING = 2
"""Heading units of about 3 degrees: within about 6 degrees of straight ahead."""


def arrived_by_reading(reading, distance=ARRIVE_DISTANCE, heading=ARRIVE_HEADING):
    """Whether an IR reading (distance 0..100, heading -25..25, or Nones when the beacon
    is not seen) shows the beacon close and nearly straight ahead: arrival as the
    robot itself senses it."""
    seen, off = reading
    return seen is not None and off is not None and seen <= distance and abs(off) <= heading


class BeaconTask:
    """The beacon-seeking task over any Brick; ``step`` returns (state, reward, terminated)."""

    n_actions = 8

    def __init__(self, brick, episode_over, arrived, crashed, heading_bins=25, distance_bins=40,
                 period_ms=100, arrival_reward=10.0, step_cost=0.1, crash_cost=1.0):
        period_ms = checks.count("period_ms", period_ms)
        for name, value in (("arrival_reward", arrival_reward), ("step_cost", step_cost),
                            ("crash_cost", crash_cost)):
            checks.number(name, value)
        self.index = StateIndex([Discretizer(-25, 25, heading_bins), Discretizer(0, 100, distance_bins)])
        self.n_states = self.index.n_states + 2
        self.brick = brick
        self.episode_over = episode_over
        self.arrived = arrived
        self.crashed = crashed
        self.period_ms = period_ms
        self.arrival_reward = arrival_reward
        self.step_cost = step_cost
        self.crash_cost = crash_cost
        self.last_side = 0
        self.reading = (None, None)

    def observe(self):
        """The discrete state of a new IR reading, kept as ``reading`` for the world's
        arrival test (one sensor read per step: each costs ~1 ms on ev3dev)."""
        self.reading = distance, heading = self.brick.beacon()
        if distance is None or heading is None:
            return self.index.n_states + self.last_side
        self.last_side = 0 if heading < 0 else 1
        return self.index.index([heading, distance])

    def reset(self, rng):
        self.last_side = rng.randrange(2)
        return self.observe()

    def heading_of(self, state):
        """The centre of a seen state's heading bin, or None for the two unseen states."""
        if state >= self.index.n_states:
            return None
        part = self.index.parts[0]
        bin_ = state // self.index.parts[1].size
        return part.low + (bin_ + 0.5) * (part.high - part.low) / part.bins

    def heuristic(self, state, centred=3):
        """A hand-written seeker: turn toward the heading (small turns when nearly
        centred), go forward when centred, spin toward the side last seen when unseen.
        Negative headings are to the robot's left."""
        heading = self.heading_of(state)
        if heading is None:
            return SPIN_LEFT if state == self.index.n_states else SPIN_RIGHT
        if heading < -centred:
            return SPIN_LEFT_SMALL if heading > -3 * centred else SPIN_LEFT
        if heading > centred:
            return SPIN_RIGHT_SMALL if heading < 3 * centred else SPIN_RIGHT
        return FORWARD

    def step(self, action):
        checks.index("action", action, 8)
        left, right = COMMANDS[action]
        self.brick.drive(left, right)
        self.brick.wait(self.period_ms)
        state = self.observe()
        if self.arrived():
            reward = self.arrival_reward
        elif self.crashed():
            reward = -self.crash_cost
        else:
            reward = -self.step_cost
        return state, reward, self.episode_over()


class Arrival:
    """A robot's arrival, from the step's own IR reading (the core task asks after each
    step); ``seen`` remembers it for the episode's end."""

    def __init__(self):
        self.task = None
        self.seen = False

    def __call__(self):
        self.seen = arrived_by_reading(self.task.reading)
        return self.seen

    def reset(self):
        self.seen = False


def robot(brick, options, calibration, reward):
    """The task over a real robot (``hardware.robot_task``): (build, figures, ending); an
    episode also ends on arrival. A robot knows no crashes (``calibration`` and
    ``reward`` are not used: the reward is fixed)."""
    arrival = Arrival()

    def build(episode_over):
        arrival.task = BeaconTask(brick, episode_over, arrival, lambda: False, options["heading_bins"],
                                  options["distance_bins"], options["period_ms"])
        return arrival.task

    return build, lambda: {"arrived": arrival.seen, "crashed": None}, arrival


RECORD = {
    "name": "beacon",
    "doc": "the SOQ paper's tracked robot finding an IR beacon (1002 states, 8 actions)",
    "actions": ACTION_NAMES,
    "rewards": ("arrival",),
    "ports": {"left": "outB", "right": "outC", "ir": "in4"},
    "readings": (("beacon",), ("buttons",)),
    "calibration": False,
    "truth": ("arrived", "crashed"),
    "sim": "brickrl.sim.beacon:BeaconSim",
    "env": ("brickrl/BeaconSeek-v0", "brickrl.sim.envs.beacon_seek:BeaconSeekEnv", 500, 5.0),
    "robot": "brickrl.core.tasks.beacon:robot",
    "spec": "brickrl.experiments.tasks.beacon:SPEC",
    "fused": "brickrl.experiments.engines.fused:beacon_loop",
    "batch": "brickrl.experiments.engines.batch_line_follow:supports",
}
