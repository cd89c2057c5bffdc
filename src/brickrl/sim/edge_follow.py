"""The single-sensor edge follower in the simulator: the core task plus the truth.

``EdgeFollowSim`` runs ``core.tasks.edge_follow.EdgeFollowTask`` for the Education
set's driving base (``educator.EDUCATOR``) on the ``vamplew`` mat. Its truth is the
line follower's (``LineFollowSim``: progress along the circuit measured at the
sensor, bends, laps, the same sheet and the same end of an episode), plus which edge
the sensor is on: ``edge`` is "left" or "right" of the line in the circuit's own
direction (None over the middle of the line or away from it), and
``wrong_edge_decisions`` counts the decisions after which the sensor sat on the
other edge than the task's. A robot that loses its edge, crosses the line and
follows the other edge (usually backwards, after a turn) is paid by the sensor
rewards as if nothing had happened: that count is how the truth sees it.

The reward ``progress`` is the truth's: the progress along the circuit in a step,
in cm (forward positive), made on the task's edge (``edge_progress``: on the other
edge any move along the line costs, either way); the simulator only.
"""

import math
import random

from brickrl.core.features import Calibration
from brickrl.core.tasks.edge_follow import DEFAULT_REWARD, ON_EDGE, EdgeFollowTask

from .brick import SimBrick
from .educator import EDUCATOR
from .line_follow import CALIBRATION_SAMPLES, START_MM, LineFollowSim
from .mats import make_mat
from .sensors import LightModel
from .track import SPACING_MM
from .world import World

PROGRESS = "progress"
STARTS = ("straight", "anywhere")
EDGE_ZONE = (0.25, 1.0)
"""The sensor is "on an edge" when its distance from the centreline is within these
fractions of the line's width (half the width is the edge itself)."""


def edge_progress(gained, wrong_edge):
    """What a step's progress along the circuit (``gained``) is worth to the task: itself
    on the task's edge, and on the other edge minus its size. The circuit's direction
    alone would pay a policy that crosses the line and follows the other edge forward
    (it laps too): a mirror image of the task's follower, which from the task's start
    turns round about as often as it crosses, and then follows the task's edge
    backwards. Paying the task's edge only makes the task what it says: one edge."""
    return -abs(gained) if wrong_edge else gained


class EdgeFollowSim(LineFollowSim):
    """The edge follower on a mat with a track.

    Args:
        mat: a mat name or ``Mat`` with a track.
        robot: a robot spec with a "front" light sensor (default the Education base).
        reward: "progress", a sensor reward name (``core.tasks.edge_follow.REWARDS``) or
            a callable (obs, action, next_obs).
        edge: "left" or "right", the edge to follow in the circuit's direction.
        period_ms, power, gain: see ``EdgeFollowTask``.
        start: "straight", half way along the first straight (the line follower's start),
            or "anywhere" along the circuit, drawn per episode: every bend is then as
            likely to come first, not met only by a robot that has got past the others.
        seed, light, start_jitter, substep_ms, timing, radius_skid, surface_margin:
            as for ``LineFollowSim``.
    """

    def __init__(self, mat="vamplew", robot=EDUCATOR, reward=DEFAULT_REWARD, edge="left", period_ms=30, seed=0,
                 light=LightModel(), start_jitter=(5.0, 3.0), substep_ms=10, power=15, gain=None,
                 timing="ideal", radius_skid=False, surface_margin=None, start="straight"):
        if start not in STARTS:
            raise ValueError("start must be one of {}, got {!r}".format(", ".join(STARTS), start))
        if surface_margin is not None and not isinstance(mat, str):
            raise ValueError("surface_margin is for a mat given by name; a Mat brings its own size")
        self.mat = make_mat(mat, surface_margin) if isinstance(mat, str) else mat
        self.track = self.mat.track
        if self.track is None:
            raise ValueError("edge following needs a mat with a line (vamplew), not {!r}".format(self.mat.name))
        self.world = World(self.mat, robot, random.Random(seed), light=light, substep_ms=substep_ms,
                           timing=timing, radius_skid=radius_skid)
        if "front" not in self.world.robot.light_sensors:
            raise ValueError("edge following needs a 'front' light sensor on robot {}".format(self.world.robot.name))
        self.brick = SimBrick(self.world)
        self.start_jitter = start_jitter
        self.start = start
        self._start_at = int(START_MM / SPACING_MM)
        self.edge = edge
        self.pays_progress = reward == PROGRESS
        self.calibration = self.calibrate()
        options = {} if gain is None else {"gain": gain}
        self.task = EdgeFollowTask(self.brick, self.calibration, self.episode_over,
                                   DEFAULT_REWARD if self.pays_progress else reward, edge, period_ms, power,
                                   **options)
        self.n_actions = self.task.n_actions
        self.n_features = self.task.n_features
        self.heuristic = self.task.heuristic
        self.reset_truth()

    def calibrate(self):
        """Sample the sensor over white paper and over the middle of the line, as a user would."""
        w = self.world
        samples = {}
        for place, offset in (("light", 3 * self.track.width), ("dark", 0.0)):
            x, y, th = self.centre_pose()
            w.set_pose(x - math.sin(th) * offset, y + math.cos(th) * offset, th)
            reads = [w.light("front") for _ in range(CALIBRATION_SAMPLES)]
            samples[place] = sum(reads) / len(reads)
        return Calibration(light=samples["light"], dark=samples["dark"])

    def reset(self, rng):
        """As ``LineFollowSim.reset``, from a point along the circuit drawn by ``rng`` when ``start`` is "anywhere"."""
        if self.start == "anywhere":
            self._start_at = int(rng.random() * len(self.track.points))
        return super().reset(rng)

    def centre_pose(self):
        """The robot at the episode's start point (half way along the first straight, or
        the one drawn), facing along the line, its sensor over the centreline."""
        forward = self.world.robot.light_sensors["front"][0]
        i = self._start_at
        th = self.track.heading_at(i)
        x0, y0 = self.track.points[i]
        return x0 - forward * math.cos(th), y0 - forward * math.sin(th), th

    def start_pose(self):
        """As ``centre_pose``, moved sideways so that the sensor sits on the task's edge."""
        x, y, th = self.centre_pose()
        side = (1.0 if self.edge == "left" else -1.0) * self.track.width / 2.0
        return x - math.sin(th) * side, y + math.cos(th) * side, th

    def truth_point(self):
        """The colour sensor's spot on the mat: where the truth is measured."""
        return self.world.point(*self.world.robot.light_sensors["front"])

    def reset_truth(self):
        super().reset_truth()
        self.wrong_edge_decisions = 0
        self.edge_now = self.edge

    def sensor_edge(self):
        """Which edge of the line, in the circuit's direction, the sensor is on: "left",
        "right", or None (over the line's middle, or away from the line)."""
        x, y = self.truth_point()
        s, d = self.track.locate(x, y)
        width = self.track.width
        if s is None or not EDGE_ZONE[0] * width <= d <= EDGE_ZONE[1] * width:
            return None
        i = int(s / SPACING_MM) % len(self.track.points)
        px, py = self.track.points[i]
        h = self.track.heading_at(i)
        return "left" if math.cos(h) * (y - py) - math.sin(h) * (x - px) > 0 else "right"

    def step(self, action):
        before = self.progress
        obs, reward, done = self.task.step(action)
        self._update_truth()
        if -ON_EDGE < obs[0] < ON_EDGE:
            self.on_track_decisions += 1
        self.edge_now = self.sensor_edge()
        if self.on_wrong_edge():
            self.wrong_edge_decisions += 1
        if self.pays_progress:
            reward = edge_progress(self.progress - before, self.on_wrong_edge()) / 10.0
        return obs, reward, done

    def on_wrong_edge(self):
        """Whether the sensor is on the other edge of the line than the task's."""
        return self.edge_now is not None and self.edge_now != self.edge

    def info(self):
        out = super().info()
        out["edge"] = self.edge_now
        out["wrong_edge"] = self.on_wrong_edge()
        out["wrong_edge_decisions"] = self.wrong_edge_decisions
        return out
