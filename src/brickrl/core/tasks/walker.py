"""The four-legged walker (Vamplew, Sections 3.1, 5.1 and 6).

Description:
    Two motors each drive the two legs of one side through a crank. A contact sensor
    above each motor is pressed when that side's legs are at their highest; a light
    sensor at the front looks down at a sheet printed with a grey gradient, darker
    behind, lighter ahead. The robot shuffles forward only when its two sides move
    out of phase.

Action Space:
    3 actions (Section 3.1). BOTH: both motors on full. LEFT_ONLY: left on, right off.
    RIGHT_ONLY: left off, right on.

Observation Space:
    The paper's (Section 3.1): for each motor, the number of time-steps it has been
    active since its contact sensor was last pressed, and the difference of the two,
    all scaled to -0.5..0.5 (``max_count`` steps and more read 0.5). With
    ``encoders=True`` six more features from the motors' rotation sensors, which the
    paper wished it had (Section 6): 0.5 * sin and 0.5 * cos of each crank's angle
    and of their difference (the difference, because a linear approximator cannot
    form it from the single angles).

Starting State:
    The symmetric resting position: both sides' legs at their highest, both contact
    sensors pressed (Section 5.1: the robot's natural resting position).

Reward:
    A callable ``reward(previous, current)`` of two successive light readings (0..100).
    The default ``BrightnessChange(dead_band)`` gives 1 when the reading rose by more
    than ``dead_band`` (walked toward the light end), -1 when it fell by more, else 0
    (Section 3.1). The dead band is the only defence against the sensor's noise.

Episode End:
    When ``episode_over()`` says so: in the simulator, the robot walked off the sheet;
    on a real robot, a button press (Section 4). Step limits belong to the runner.

Arguments:
    brick: a ``core.brick.Brick`` with touch sensors and motor angles "left" and
    "right" and a light sensor ``light_sensor``; episode_over; reward: a callable or
    None for ``BrightnessChange(dead_band)``; dead_band; period_ms: the decision
    period (the paper's delay loop, Section 3); max_count; encoders; gear_ratio:
    motor degrees per crank degree.

References:
    P. Vamplew, "Lego Mindstorms Robots as a Platform for Teaching Reinforcement
    Learning", Sections 3.1, 5.1 and 6.
"""

import math

from .. import checks

BOTH, LEFT_ONLY, RIGHT_ONLY = 0, 1, 2
ACTION_NAMES = ("both", "left-only", "right-only")
MOTORS_ON = ((True, True), (True, False), (False, True))
FULL = 100


def action_of(left_on, right_on):
    """The action that runs the given motors; both off is not one of the paper's actions."""
    for action, on in enumerate(MOTORS_ON):
        if on == (bool(left_on), bool(right_on)):
            return action
    raise ValueError("the walker has no action with both motors off")



def crank_angle(encoder_deg, zero_deg, gear_ratio):
    """A crank's angle from rest in radians, from its motor's encoder reading (degrees)."""
    return (encoder_deg - zero_deg) * (math.pi / 180.0 / gear_ratio)


def observation(counts, max_count, angles=None):
    """The walker's observation: each side's step count, capped at ``max_count``, into
    -0.5..0.5, and their difference; with ``angles`` (the cranks' from rest, radians) the
    sines and cosines of each and of their difference."""
    m, (c0, c1) = float(max_count), counts
    left, right = (m if m < c0 else c0) / m - 0.5, (m if m < c1 else c1) / m - 0.5
    obs = [left, right, (left - right) / 2.0]
    if angles is not None:
        a, b = angles
        for angle in (a, b, a - b):
            obs.append(0.5 * math.sin(angle))
            obs.append(0.5 * math.cos(angle))
    return obs

class BrightnessChange:
    """Reward from the change of the light reading between steps (Section 3.1).

    Args:
        dead_band: a change of at most this (EV3 %, >= 0) counts as not moving.
    """

    def __init__(self, dead_band=0.0):
        checks.number("dead_band", dead_band)
        if dead_band < 0:
            raise ValueError("dead_band must be >= 0, got {!r}".format(dead_band))
        self.dead_band = dead_band

    def __call__(self, previous, current):
        change = current - previous
        if change > self.dead_band:
            return 1.0
        if change < -self.dead_band:
            return -1.0
        return 0.0


class WalkerTask:
    """The walking task over any Brick; ``step`` returns (obs, reward, terminated)."""

    n_actions = 3

    def __init__(self, brick, episode_over, reward=None, dead_band=0.0, period_ms=150,
                 max_count=16, encoders=False, gear_ratio=5.0, light_sensor="front"):
        self.period_ms = checks.count("period_ms", period_ms)
        self.max_count = checks.count("max_count", max_count)
        checks.number("gear_ratio", gear_ratio)
        if gear_ratio <= 0:
            raise ValueError("gear_ratio must be > 0, got {!r}".format(gear_ratio))
        if reward is None:
            reward = BrightnessChange(dead_band)
        elif not callable(reward):
            raise ValueError("reward must be a callable (previous, current), got {!r}".format(reward))
        self.brick = brick
        self.episode_over = episode_over
        self.reward = reward
        self.encoders = bool(encoders)
        self.gear_ratio = float(gear_ratio)
        self.light_sensor = light_sensor
        self.n_features = 9 if self.encoders else 3
        self.counts = [0, 0]
        self.zero = [0, 0]
        self.brightness = None

    def reset(self, rng):
        """Start from rest (the world or a user placed the robot): counts at zero, the
        encoders' current angles taken as the cranks' resting angle."""
        self.brick.stop()
        self.zero = [self.brick.angle("left"), self.brick.angle("right")]
        self.counts = [0, 0]
        self._touch_resets()
        self.brightness = self.brick.light(self.light_sensor)
        return self.observe()

    def _touch_resets(self):
        for i, side in enumerate(("left", "right")):
            if self.brick.touch(side):
                self.counts[i] = 0

    def crank_angles(self):
        """Each crank's angle from rest in radians, from the motor encoders."""
        return [crank_angle(self.brick.angle(side), self.zero[i], self.gear_ratio)
                for i, side in enumerate(("left", "right"))]

    def observe(self):
        """The observation of the current counts (and encoder angles)."""
        return observation(self.counts, self.max_count, self.crank_angles() if self.encoders else None)

    def step(self, action):
        checks.index("action", action, 3)
        on = MOTORS_ON[action]
        self.brick.drive(FULL if on[0] else 0, FULL if on[1] else 0)
        self.brick.wait(self.period_ms)
        for i in (0, 1):
            if on[i]:
                self.counts[i] += 1
        self._touch_resets()
        brightness = self.brick.light(self.light_sensor)
        r = self.reward(self.brightness, brightness)
        checks.number("reward", r)
        self.brightness = brightness
        return self.observe(), r, self.episode_over()


class PauseGait:
    """The heuristic gait (Section 3.1): each motor pauses for ``pause`` steps when its
    contact sensor is pressed, so that the two sides fall out of phase.

    A pause starts when the sensor is first seen pressed, not again until it has been
    seen released. The two sides never pause together: from the symmetric start both
    sensors are pressed, and resting both would keep the legs in phase; the left
    pauses first and the right skips that press. ``pause=0`` runs both motors always.

    Args:
        pause: the pause length in decision steps, an int >= 0.
    """

    def __init__(self, pause):
        self.pause = checks.count("pause", pause, minimum=0)
        self.reset()

    def reset(self):
        """Forget the last episode (call at each episode start)."""
        self.remaining = [0, 0]
        self.armed = [True, True]

    def act(self, brick):
        """The action for this step, from the brick's contact sensors."""
        remaining = self.remaining
        for i, side in enumerate(("left", "right")):
            if not brick.touch(side):
                self.armed[i] = True
            elif self.armed[i]:
                self.armed[i] = False
                if not remaining[1 - i]:
                    remaining[i] = self.pause
        action = action_of(not remaining[0], not remaining[1])
        for i in (0, 1):
            if remaining[i]:
                remaining[i] -= 1
        return action


RECORD = {
    "name": "walker",
    "doc": "Vamplew's four-legged shuffler on the gradient mat (3 actions; linear agents)",
    "actions": ACTION_NAMES,
    "rewards": ("brightness-change",),
    # Simulator only: its light signal is too noisy to learn from on a robot (Vamplew, 5.1).
    "ports": None,
    "readings": (("light", "front"), ("touch", "left"), ("touch", "right"), ("angle", "left"),
                 ("angle", "right")),
    "calibration": False,
    "truth": ("distance_mm", "speed_mm_s"),
    "sim": "brickrl.sim.walker:WalkerSim",
    "env": ("brickrl/Walker-v0", "brickrl.sim.envs.walker:WalkerEnv", 400, None),
    "robot": None,
    "spec": "brickrl.experiments.tasks.walker:SPEC",
    "fused": "brickrl.experiments.engines.fused_walker:walker_loop",
    "batch": "brickrl.experiments.engines.batch_line_follow:supports",
}
