"""The four-legged walker's mechanics (Vamplew, Sections 3.1 and 5.1), and its Brick.

Each side's two legs hang from one crank of radius ``crank_mm``, turned by that side's
motor through ``gear_ratio``. At crank angle phi (0 = rest, legs at their highest and
the contact sensor pressed) a side's feet reach ``e = (1 - cos phi) / 2`` of their
full extension below the body and sit ``crank_mm * sin phi`` ahead of the hip: they
move back while low and forward while high, like the rim of a wheel.

- Traction: the side with the lower feet carries the body, and the body moves by the
  opposite of that side's foot motion, scaled by ``min(1, |e_left - e_right| /
  full_traction)``. With the sides in phase nothing carries more than the other and
  nothing moves (Section 3.1).
- Phase lock: with both motors on and the sides within ``lock_deg`` of each other,
  the feet stay put and the body rotates around the motors (Section 3.1), so both
  cranks turn together and their difference decays at ``lock_dps``.
- Slippage: an unpowered crank turns back toward rest under the robot's weight at
  ``slip_dps`` (times ``brake_factor`` with ``stop_action="brake"``; Section 5.1).
  The encoders count it, as a real rotation sensor would; step counts do not.
- Motors run at ``power / 100 * max_speed_dps`` with a random ``speed_jitter``
  fraction off or on each decision period (real motors are not metronomes).
- The front light sensor rises ``2 * crank_mm * max(e_left, e_right)`` above its
  resting height as the body rocks; ``LightModel.height_gain`` turns that into a
  darker reading.

All randomness (light noise, motor jitter) comes from the world's one ``random.Random``.
"""

import math
from collections import namedtuple
from dataclasses import dataclass

from .brick import SimBrick
from .motors import EV3_LARGE_MOTOR_DPS
from .robots import RobotSpec
from .sensors import LightModel
from .world import World

SIDES = ("left", "right")
STOP_ACTIONS = ("coast", "brake")

# The walker's body as the light-reading code sees it: it has no wheels (its legs
# move it, ``WalkerWorld.advance``), and one light sensor at the front.
WALKER_BODY = RobotSpec("walker", wheel_diameter_mm=0.0, axle_mm=100.0, body_radius_mm=140.0,
                        light_sensors={"front": (110.0, 0.0)})


@dataclass(frozen=True)
class WalkerSpec:
    """The legs, see the module docstring; angles are crank degrees unless named motor."""

    gear_ratio: float = 5.0
    crank_mm: float = 12.0
    full_traction: float = 0.02
    contact_deg: float = 20.0
    slip_dps: float = 60.0
    brake_factor: float = 0.4
    lock_deg: float = 25.0
    lock_dps: float = 60.0
    speed_jitter: float = 0.05
    max_speed_dps: float = EV3_LARGE_MOTOR_DPS

    def check(self):
        """Refuse values the mechanics cannot run on."""
        for name in ("gear_ratio", "crank_mm", "full_traction", "max_speed_dps"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError("{} must be a positive number, got {!r}".format(name, value))
        for name in ("contact_deg", "slip_dps", "brake_factor", "lock_deg", "lock_dps", "speed_jitter"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError("{} must be a number >= 0, got {!r}".format(name, value))
        if self.speed_jitter >= 1:
            raise ValueError("speed_jitter must be below 1, got {!r}".format(self.speed_jitter))
        return self


FrontLight = namedtuple("FrontLight", "rows px forward_px left_px noise height_gain")
FrontLight.__doc__ = """How the front light sensor reads the mat (``WalkerWorld.front_light``): the
blurred mat as one ``bytes`` row per pixel row, pixels per mm, the sensor's offset in
pixels, the noise span (% of range) and the height gain (fraction lost per mm)."""


def wrapped_degrees(deg):
    """An angle in degrees into -180..180."""
    return (deg + 180.0) % 360.0 - 180.0


def pressed(crank_deg, contact_deg):
    """Whether a side's contact sensor is pressed: its crank within ``contact_deg`` of rest."""
    off = wrapped_degrees(crank_deg)
    return abs(off) <= contact_deg


_RAD = math.pi / 180.0


def mechanics(legs, stop_action, dt):
    """The constants of ``walk`` for legs ``legs`` over sub-steps of ``dt`` s: (gear ratio,
    slip per sub-step, lock, lock step per sub-step, crank, full traction)."""
    return (legs.gear_ratio, legs.slip_dps * (legs.brake_factor if stop_action == "brake" else 1.0) * dt,
            legs.lock_deg, legs.lock_dps * dt, legs.crank_mm, legs.full_traction)


def walk(k0, k1, a0, a1, x, y, distance, m0, m1, on0, on1, c, s, n_sub, mech):
    """``n_sub`` sub-steps of the cranks (the module docstring's mechanics; angles in crank
    degrees) at ``k0``, ``k1``, their motors' angles ``a0``, ``a1`` (degrees), the body at
    (x, y) mm heading (c, s), ``distance`` walked: a powered crank (``on``) turns by its
    ``m`` each sub-step, an unpowered one back toward rest by at most the slip; both
    powered within the lock of each other turn at their mean while the gap closes by at
    most the lock step (``mech``: ``mechanics``). Returns (k0, k1, a0, a1, x, y, distance)."""
    gear, slip, lock, lock_step, crank_mm, full_traction = mech
    cos, sin, rad = math.cos, math.sin, _RAD
    for _ in range(n_sub):
        if not on0:  # back toward rest (a multiple of 360), never past it
            off = wrapped_degrees(k0)
            back = -off if -off < slip else slip
            m0 = back if back > -slip else -slip
        if not on1:
            off = wrapped_degrees(k1)
            back = -off if -off < slip else slip
            m1 = back if back > -slip else -slip
        d0, d1 = m0, m1
        if on0 and on1:
            gap = wrapped_degrees(k0 - k1)
            if -lock < gap < lock:  # abs(gap) < lock, without the call
                mean = (m0 + m1) / 2.0
                close = gap if gap < lock_step else lock_step
                close = (close if close > -lock_step else -lock_step) / 2.0
                d0, d1 = mean - close, mean + close
        n0, n1 = k0 + d0, k1 + d1
        a0 += d0 * gear
        a1 += d1 * gear
        # The side with the lower feet (the greater extension at the sub-step's middle)
        # carries the body, by the opposite of its feet's motion.
        e0 = (1.0 - cos((k0 + n0) / 2.0 * rad)) / 2.0
        e1 = (1.0 - cos((k1 + n1) / 2.0 * rad)) / 2.0
        if e0 >= e1:  # abs(e0 - e1) without the call: fl(e1 - e0) is exactly -fl(e0 - e1)
            foot = crank_mm * (sin(n0 * rad) - sin(k0 * rad))
            traction = (e0 - e1) / full_traction
        else:
            foot = crank_mm * (sin(n1 * rad) - sin(k1 * rad))
            traction = (e1 - e0) / full_traction
        dx = -(traction if traction < 1.0 else 1.0) * foot
        distance += dx
        x += dx * c
        y += dx * s
        k0, k1 = n0, n1
    return k0, k1, a0, a1, x, y, distance


def extension_at(k):
    """How far a side's feet reach below the body with its crank at ``k`` degrees, 0
    (rest) .. 1."""
    return (1.0 - math.cos(math.radians(k))) / 2.0


def rise(k0, k1, crank_mm):
    """How far the front sensor rises above its resting height with the cranks at
    ``k0``, ``k1`` (degrees): 2 crank times the greater extension."""
    e0 = extension_at(k0)
    e1 = extension_at(k1)
    return 2.0 * crank_mm * max(e0, e1)


class WalkerWorld(World):
    """The walker on a mat, facing +x (toward the light end of the ``gradient`` mat).

    Args:
        mat: a ``mats.Mat``.
        rng: a ``random.Random`` for light noise and motor jitter.
        legs: a ``WalkerSpec``.
        light: the front sensor's ``LightModel``.
        stop_action: "coast" or "brake", what an unpowered motor does (Section 5.1).
        substep_ms: integration step.
    """

    def __init__(self, mat, rng, legs=WalkerSpec(), light=LightModel(), stop_action="coast",
                 substep_ms=10):
        if stop_action not in STOP_ACTIONS:
            raise ValueError("stop_action must be one of {}, got {!r}".format(", ".join(STOP_ACTIONS),
                                                                              stop_action))
        self.legs = legs.check()
        self.stop_action = stop_action
        World.__init__(self, mat, WALKER_BODY, rng, light=light, substep_ms=substep_ms)

    def set_pose(self, x, y, theta):
        """Place the robot at rest: both cranks at 0 (symmetric), encoders and clock at 0."""
        World.set_pose(self, x, y, theta)
        self.cranks = [0.0, 0.0]
        self.distance_mm = 0.0

    def front_light(self):
        """The front sensor's reading model as a ``FrontLight``, for loops that read it
        without ``light`` (the fused and batched walkers)."""
        forward, left = self.light_spots["front"]
        return FrontLight(self.light_rows, self.px_per_mm, forward, left, self.light_noise, self.height_gain)

    def heading(self):
        """(cos, sin) of the body's heading: set with the pose; the walker never turns."""
        return self.cos_theta, self.sin_theta

    def extension(self, side):
        """How far the side's feet reach below the body, 0 (rest) .. 1."""
        return extension_at(self.cranks[SIDES.index(side)])

    def phase_difference(self):
        """Left crank minus right crank, degrees in -180..180."""
        return wrapped_degrees(self.cranks[0] - self.cranks[1])

    def touch(self, sensor):
        """Whether the contact sensor above the "left" or "right" motor is pressed."""
        if sensor not in SIDES:
            raise ValueError("the walker's touch sensors are 'left' and 'right', got {!r}".format(sensor))
        return pressed(self.cranks[SIDES.index(sensor)], self.legs.contact_deg)

    def advance(self, ms):
        """Let ``ms`` milliseconds pass: cranks, slippage, phase lock, traction."""
        if not ms >= 0:
            raise ValueError("ms must be >= 0, got {!r}".format(ms))
        legs = self.legs
        steps = max(1, int(math.ceil(ms / self.substep_ms)))
        dt = ms / 1000.0 / steps
        jitter = legs.speed_jitter
        rates = [p / 100.0 * legs.max_speed_dps / legs.gear_ratio
                 * (1.0 + jitter * (2.0 * self.rng.random() - 1.0) if jitter else 1.0)
                 for p in self.powers]
        on0, on1 = bool(self.powers[0]), bool(self.powers[1])
        k0, k1, self.angles[0], self.angles[1], self.x, self.y, self.distance_mm = walk(
            self.cranks[0], self.cranks[1], self.angles[0], self.angles[1], self.x, self.y, self.distance_mm,
            rates[0] * dt, rates[1] * dt, on0, on1, self.cos_theta, self.sin_theta, steps,
            mechanics(legs, self.stop_action, dt))
        self.cranks = [k0, k1]
        self.height_mm = rise(k0, k1, legs.crank_mm)
        self.time_ms += ms


class WalkerBrick(SimBrick):
    """A ``SimBrick`` over a ``WalkerWorld``: adds the two contact sensors."""

    def touch(self, sensor):
        return self.world.touch(sensor)
