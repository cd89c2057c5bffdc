"""Vamplew's line-following task in the simulator: the core task plus the truth.

``LineFollowSim`` runs ``core.tasks.line_follow.LineFollowTask`` over a ``SimBrick``
and also tracks what the robot cannot sense (``info()``): its signed progress along
the circuit, the bends negotiated, and whether it is on the line. That is what makes
reward hacking visible: a robot that reverses down a straight earns ``on-track``
reward while its progress falls. It also counts the decisions after which the robot
senses itself on the line (the paper's on-track test): Table 1's "cycles for which the
robot remained on the track".

An episode ends when the robot leaves the mat or completes a lap (Vamplew ended
episodes by hand "whenever the robot left the surface prepared for the task", or
when it finished): the mat is that surface, a sheet ``surface_margin`` mm beyond the
box around the circuit, and the robot has left it once its centre (the drive axle's
middle) is past the sheet's edge.
"""

import math
import random

from brickrl.core.features import Calibration
from brickrl.core.tasks.line_follow import DEFAULT_REWARD, ON_TRACK_THRESHOLD, LineFollowTask

from .brick import SimBrick
from .mats import make_mat
from .robots import robot_spec
from .sensors import LightModel
from .track import SPACING_MM, nearest
from .world import World

CALIBRATION_SAMPLES = 20
_HALF_PI, _hypot = math.pi / 2, math.hypot  # resolved once: look runs every step
START_MM = 150.0


def look(track, x, y, at_s, at_x, at_y, progress):
    """The truth from one look at the point (x, y) (``LineFollowSim._update_truth``):
    (on the line, located, arc s, progress, lap). Located is within a line width of the
    centreline, where s is measured and the move since the last located look (arc
    ``at_s`` at (at_x, at_y)) counts: any move backward, a move forward no longer than
    pi/2 times the straight distance plus a line width, else none (a shortcut); a lap
    is progress of the circuit's length. Not located: ``progress`` as given, lap None.
    ``looker``'s function."""
    return looker(track)(x, y, at_s, at_x, at_y, progress)


def looker(track):
    """``look`` on one track, its maps and sizes bound once: a function (x, y, at_s, at_x,
    at_y, progress), for loops that look every step."""
    maps, cols, rows, width, L = track.maps, track.grid_cols, track.grid_rows, track.width, track.length
    half_width, half_L, half_pi, hypot = width / 2, L / 2, _HALF_PI, _hypot

    def look_(x, y, at_s, at_x, at_y, progress):
        s, d = nearest(maps, cols, rows, x, y)
        on_line = d <= half_width
        located = d <= width
        lap = None
        if located:
            delta = (s - at_s + half_L) % L - half_L
            # delta <= width implies the shortcut test (a sum with a distance's share is
            # no less than width), so the distance is measured only for longer moves.
            if delta <= width or delta <= half_pi * hypot(x - at_x, y - at_y) + width:
                progress += delta
            lap = progress >= L
        return on_line, located, s, progress, lap

    return look_


class LineFollowSim:
    """The line follower on a mat with a track.

    Args:
        mat: a mat name or ``Mat`` (it must have a track for progress and laps).
        robot: a robot name or spec with "left" and "right" light sensors.
        reward: "on-track", "forward-on-track" or a callable (obs, action, next_obs).
        period_ms: decision period (the papers' delay loop).
        seed: seeds the world's noise and slip.
        light: the light sensors' ``LightModel``; None: the robot's own
            (``RobotSpec.light``), else the default ``LightModel()``.
        start_jitter: random start offset, (mm, degrees), per episode.
        timing, radius_skid: see ``world.World``.
        surface_margin: the sheet's margin around the circuit in mm, for a mat given
            by name (None: the mat's default, ``mats.SURFACE_MARGIN_MM``).
    """

    def __init__(self, mat="vamplew", robot="roverbot", reward=DEFAULT_REWARD, period_ms=30,
                 seed=0, light=None, start_jitter=(5.0, 3.0), substep_ms=10, powers=(15, 15, 6),
                 timing="ideal", radius_skid=False, surface_margin=None):
        if surface_margin is not None and not isinstance(mat, str):
            raise ValueError("surface_margin is for a mat given by name; a Mat brings its own size")
        self.mat = make_mat(mat, surface_margin) if isinstance(mat, str) else mat
        self.track = self.mat.track
        robot = robot_spec(robot) if isinstance(robot, str) else robot
        if light is None:
            light = robot.light or LightModel()
        self.world = World(self.mat, robot, random.Random(seed), light=light, substep_ms=substep_ms,
                           timing=timing, radius_skid=radius_skid)
        for role in ("left", "right"):
            if role not in self.world.robot.light_sensors:
                raise ValueError("line following needs a {!r} light sensor on robot {}".format(
                    role, self.world.robot.name))
        self.brick = SimBrick(self.world)
        self.start_jitter = start_jitter
        self.calibration = self.calibrate()
        self.task = LineFollowTask(self.brick, self.calibration, self.episode_over, reward,
                                   period_ms, powers)
        self.n_actions = self.task.n_actions
        self.n_features = self.task.n_features
        self.heuristic = self.task.heuristic
        self.reset_truth()

    def calibrate(self):
        """Sample both sensors over white paper and over the line, as a user would."""
        w = self.world
        if self.track is None:
            return Calibration(light=75, dark=8)
        samples = {}
        for place, offset in (("light", 3 * self.track.width), ("dark", 0.0)):
            x, y, th = self.start_pose()
            w.set_pose(x - math.sin(th) * offset, y + math.cos(th) * offset, th)
            reads = [w.light(s) for _ in range(CALIBRATION_SAMPLES) for s in ("left", "right")]
            samples[place] = sum(reads) / len(reads)
        return Calibration(light=samples["light"], dark=samples["dark"])

    def start_pose(self):
        """On the line half way along its first straight, facing along it, sensors
        over the line (no bend ends near the start, so a lap counts each bend once)."""
        forward = self.world.robot.light_sensors["left"][0]
        i = int(START_MM / SPACING_MM)
        th = self.track.heading_at(i)
        x0, y0 = self.track.points[i]
        return x0 - forward * math.cos(th), y0 - forward * math.sin(th), th

    def reseed(self, seed):
        """Reseed the world's noise and slip: an episode's own randomness (the trainer's
        per-episode seed), apart from the start pose drawn in ``reset``."""
        self.world.rng = random.Random(seed)

    def reset(self, rng):
        """Place the robot at the start (with jitter from ``rng``) and read the first obs."""
        x, y, th = self.start_pose() if self.track else (self.mat.width / 2, self.mat.height / 2, 0.0)
        mm, deg = self.start_jitter
        x += (rng.random() - 0.5) * 2 * mm
        y += (rng.random() - 0.5) * 2 * mm
        th += math.radians((rng.random() - 0.5) * 2 * deg)
        self.world.set_pose(x, y, th)
        self.reset_truth()
        return self.task.reset(rng)

    def step(self, action):
        obs, reward, done = self.task.step(action)
        if obs[0] + obs[1] < ON_TRACK_THRESHOLD:
            self.on_track_decisions += 1
        return obs, reward, done

    # -- the truth ------------------------------------------------------------------

    def reset_truth(self):
        self.on_track_decisions = 0  # sensed, as the robot's own on-track test (Table 1's count)
        self.progress = 0.0
        self.best_progress = 0.0
        self.on_track = True
        self.lap = False
        self.looked_ms = self.world.time_ms
        self.truth_s = self.start_s = self._locate()[0] if self.track else 0.0
        self.truth_at = self.truth_point()

    def truth_point(self):
        """The point between the light sensors, on the mat: where the truth is measured."""
        w = self.world
        fl, ll = w.robot.light_sensors["left"]
        fr, lr = w.robot.light_sensors["right"]
        return w.point((fl + fr) / 2.0, (ll + lr) / 2.0)

    def _locate(self):
        return self.track.locate(*self.truth_point())

    def _update_truth(self):
        """Progress from the last located look: the last look near the line.

        Only within a line width of the centreline (where a light sensor can still see
        the line) is the position along it measured: that band is far narrower than
        the tightest bend's radius and the gap between distinct parts of the circuit,
        so there it is continuous. Looks farther off are not measured, whatever
        happens there (circling, reversing). Near the line again, a move backward
        always counts; a move forward counts only when the line between the two looks
        is no longer than pi/2 times the straight distance plus a line width (the
        ratio of a semicircle to its chord, so a cut corner counts); longer, it is a
        shortcut and earns nothing.
        """
        if self.track is None or self.world.time_ms == self.looked_ms:
            return
        self.looked_ms = self.world.time_ms
        x, y = self.truth_point()
        self.on_track, located, s, progress, lap = look(self.track, x, y, self.truth_s, *self.truth_at,
                                                        self.progress)
        if not located:
            return
        self.progress = progress
        self.truth_s, self.truth_at = s, (x, y)
        self.best_progress = max(self.best_progress, self.progress)
        self.lap = lap

    def episode_over(self):
        """Off the mat, or a lap completed."""
        self._update_truth()
        return self.world.off_mat() or self.lap

    def info(self):
        """The truth the robot cannot sense."""
        self._update_truth()
        L = self.track.length if self.track else float("nan")
        return {
            "progress": self.progress / L,
            "best_progress": self.best_progress / L,
            "bends": self.track.bends_before(self.best_progress, self.start_s) if self.track else 0,
            "on_track": self.on_track,
            "on_track_decisions": self.on_track_decisions,
            "lap": self.lap,
            "off_mat": self.world.off_mat(),
            "x": self.world.x,
            "y": self.world.y,
            "theta": self.world.theta,
        }
