"""A robot on a mat: kinematics, motors and sensor readings, in mm, ms and degrees.

Motion: each side's speed follows its motor power through the robot's
``motors.MotorModel`` (no acceleration lag), and the pose is advanced in ``substep_ms`` sub-steps of exact
arc motion over a decision period (the papers' delay loop). Optional slip takes a
random fraction off each side's travel per sub-step; a tracked robot's turns also
lose ``turn_efficiency`` to skidding, or with ``radius_skid`` a loss that grows as the
turn tightens. Motor encoders count the motors' own rotation, slip or not, as real
encoders do. A ``timing.Timing`` can ramp the motors' speed (and the brick over the
world charges its I/O time, ``brick.SimBrick``).

A light model's ``drift`` (``light_drift.LightDrift``, a profile option) scales the
light both sensors see by one slowly drifting gain: the chassis' rocking.

All randomness (noise, slip, drift) comes from one injected ``random.Random``.
"""

import math

from .kinematics import mover, wrapped
from .robots import robot_spec
from .sensors import InfraredModel, LightModel, light_reading
from .timing import timing as timing_profile


class World:
    """One robot on one mat.

    Args:
        mat: a ``mats.Mat``.
        robot: a ``RobotSpec`` or a robot name.
        rng: a ``random.Random`` for noise and slip.
        light: the ``LightModel`` of every light sensor.
        infrared: the ``InfraredModel``.
        substep_ms: integration step.
        beacon: (x, y) of the IR beacon in mm, or None.
        timing: a ``timing.Timing`` or profile name ("ideal", "ev3dev", "pybricks").
        radius_skid: skid that depends on the turn radius: the ideal turn rate times
            1 - (1 - turn_efficiency) / (1 + |R| / half the axle), for a turn radius R
            of the axle's centre; so ``turn_efficiency`` on the spot, 1 - (1 -
            turn_efficiency) / 2 about one stopped side, and nearly 1 on wide arcs
            (a model: skid-steered tracks scrub sideways more the tighter they turn).
    """

    def __init__(self, mat, robot, rng, light=LightModel(), infrared=InfraredModel(),
                 substep_ms=10, beacon=None, timing="ideal", radius_skid=False):
        self.mat = mat
        self.robot = (robot_spec(robot) if isinstance(robot, str) else robot).check_sensors()
        if not substep_ms > 0:
            raise ValueError("substep_ms must be > 0, got {!r}".format(substep_ms))
        self.rng = rng
        self.infrared = infrared
        self.substep_ms = substep_ms
        self.beacon_at = beacon
        self.timing = timing_profile(timing)
        self.radius_skid = bool(radius_skid)
        self._footprint_mm = light.footprint_mm
        self.light_rows = mat.blurred_rows(light.footprint_mm)
        self.px_per_mm = 1.0 / mat.mm_per_px
        self.n_rows, self.n_cols = mat.rows, mat.cols
        # Per-call constants of light(), resolved once: sensor offsets in pixels, the model.
        self.light_spots = {role: (f * self.px_per_mm, l * self.px_per_mm) for role, (f, l) in self.robot.light_sensors.items()}
        self.light_noise, self.height_gain, self.light_drift = light.noise, light.height_gain, light.drift
        r = self.robot
        self.mm_per_deg = math.pi * r.wheel_diameter_mm / 360.0
        self.set_pose(mat.width / 2, mat.height / 2, 0.0)


    def __getstate__(self):
        """A copy (pickle) leaves out the blurred light map: the mat rebuilds it."""
        state = dict(self.__dict__)
        del state["light_rows"]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.light_rows = self.mat.blurred_rows(self._footprint_mm)
    def arrays(self):
        """The world's data as NumPy, for engines that step many robots at once
        (``experiments.batch``); copies, so writing to them changes nothing here.

        Returns:
            A dict: ``light``, a (rows, cols) uint8 array, the mat as the light sensors
            see it (what ``light()`` reads at row ``int(y * px_per_mm)`` and column
            ``int(x * px_per_mm)`` of a sensor's spot, before noise; 0 off the mat);
            ``px_per_mm`` (float); ``light_sensors_px``, each light sensor's (forward,
            left) offset from the robot's centre in pixels, by role; ``light_noise``,
            the width of the readings' uniform noise; ``mm_per_deg``, the track a wheel
            degree moves.
        """
        import numpy as np

        light = np.frombuffer(b"".join(self.light_rows), dtype=np.uint8).reshape(self.n_rows, self.n_cols)
        return {"light": light.copy(), "px_per_mm": self.px_per_mm, "light_sensors_px": dict(self.light_spots),
                "light_noise": self.light_noise, "mm_per_deg": self.mm_per_deg}

    def set_pose(self, x, y, theta):
        """Place the robot (mm, mm, radians), motors stopped, encoders and clock at 0."""
        self.x, self.y, self.theta = float(x), float(y), float(theta)
        self.cos_theta, self.sin_theta = math.cos(self.theta), math.sin(self.theta)
        self.powers = (0.0, 0.0)
        self.angles = [0.0, 0.0]
        self.time_ms = 0.0
        self.height_mm = 0.0
        self.dps = self.target_dps = (0.0, 0.0)
        self.drift_gain, self._drift_ms = 0.0, 0.0  # at rest, as calibrated

    def drive(self, left, right):
        """Set motor powers, -100..100 %."""
        for side, p in (("left", left), ("right", right)):
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not -100 <= p <= 100:
                raise ValueError("{} motor power must be a number in -100..100, got {!r}".format(side, p))
        self.powers = (float(left), float(right))
        self.target_dps = self.robot.motors.speeds(left, right)
        if not self.timing.ramp_dps2:
            self.dps = self.target_dps

    def advance(self, ms):
        """Let ``ms`` milliseconds pass."""
        if not ms >= 0:
            raise ValueError("ms must be >= 0, got {!r}".format(ms))
        r = self.robot
        left_dps, right_dps = self.dps
        ramping = self.dps != self.target_dps
        # Without slip or a ramp the wheel speeds are constant over the period and one
        # exact arc is the same motion as any number of sub-steps.
        steps = max(1, int(math.ceil(ms / self.substep_ms))) if r.slip or ramping else 1
        dt = ms / 1000.0 / steps
        move = mover(1, r.slip, self.rng.random, r.axle_mm, r.turn_efficiency, self.radius_skid)
        mm = self.mm_per_deg
        x, y, th = self.x, self.y, self.theta
        for _ in range(steps):
            if ramping:
                # Speeds move toward their targets at the ramp rate; a sub-step moves
                # at its mean speed.
                change = self.timing.ramp_dps2 * dt
                new_left = _toward(left_dps, self.target_dps[0], change)
                new_right = _toward(right_dps, self.target_dps[1], change)
                dl = (left_dps + new_left) / 2.0 * dt
                dr = (right_dps + new_right) / 2.0 * dt
                left_dps, right_dps = new_left, new_right
            else:
                dl = left_dps * dt
                dr = right_dps * dt
            self.angles[0] += dl
            self.angles[1] += dr
            x, y, th = move(x, y, th, dl * mm, dr * mm)
        self.x, self.y, self.theta = x, y, wrapped(th)
        self.cos_theta, self.sin_theta = math.cos(self.theta), math.sin(self.theta)
        self.dps = (left_dps, right_dps)
        self.time_ms += ms

    def point(self, forward, left):
        """A point of the robot's frame, on the mat (mm)."""
        c, s = self.cos_theta, self.sin_theta
        return self.x + c * forward - s * left, self.y + s * forward + c * left

    def light(self, sensor):
        """Reflected light 0..100 of the named light sensor."""
        place = self.light_spots.get(sensor)
        if place is None:
            raise ValueError("robot {} has no light sensor {!r}; it has: {}".format(
                self.robot.name, sensor, ", ".join(self.robot.light_sensors) or "none"))
        forward, left = place  # in pixels
        dim = max(0.0, 1.0 - self.height_gain * self.height_mm) if self.height_gain else None
        if self.light_drift is not None:
            dim = max(0.0, (1.0 if dim is None else dim) * (1.0 + self._drifted()))
        return light_reading(self.light_rows, self.n_rows, self.n_cols, self.px_per_mm, self.x, self.y,
                             self.cos_theta, self.sin_theta, forward, left, dim, self.light_noise,
                             self.rng.random())

    def _drifted(self):
        """The light drift's deviation now, stepped once each time the clock has moved."""
        if self.time_ms != self._drift_ms:
            self.drift_gain = self.light_drift.step(self.drift_gain, self.time_ms - self._drift_ms, self.rng)
            self._drift_ms = self.time_ms
        return self.drift_gain

    def beacon(self):
        """The IR beacon reading (distance, heading) or (None, None)."""
        if self.robot.ir_sensor is None:
            raise ValueError("robot {} has no infrared sensor".format(self.robot.name))
        if self.beacon_at is None:
            return None, None
        sx, sy = self.point(*self.robot.ir_sensor)
        return self.infrared.read(self.beacon_at[0] - sx, self.beacon_at[1] - sy, self.theta,
                                  self.time_ms, self.rng)

    def angle(self, motor):
        """Encoder angle of the "left" or "right" motor, whole degrees."""
        if motor not in ("left", "right"):
            raise ValueError("motor must be 'left' or 'right', got {!r}".format(motor))
        return int(round(self.angles[0 if motor == "left" else 1]))

    def off_mat(self):
        """Whether the robot's centre has left the mat."""
        return not self.mat.contains(self.x, self.y)

    def crashed(self):
        """Whether the body touches a wall (on a mat whose edges are walls)."""
        return self.mat.walls and not self.mat.contains(self.x, self.y, self.robot.body_radius_mm)


def _toward(value, target, step):
    """``value`` moved by at most ``step`` toward ``target``."""
    if value < target:
        return min(target, value + step)
    return max(target, value - step)
