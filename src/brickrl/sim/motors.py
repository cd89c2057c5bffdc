"""How a motor power (%) becomes wheel speed: a power-to-speed curve and per-motor,
per-direction gains.

The EV3 large motor under ev3dev2 runs speed-regulated, so its speed follows the power
linearly up to ``max_speed``, about 1050 deg/s (docs/ev3-facts.md): ``EV3_LINEAR``. The RCX
of Vamplew's paper set unregulated power levels; ``RCX_HYPOTHESIS`` is a guess at what
that did to a loaded Roverbot, stated as such below.
"""

from dataclasses import dataclass

EV3_LARGE_MOTOR_DPS = 1050.0


@dataclass(frozen=True)
class MotorModel:
    """Wheel speed from motor power.

    Attributes:
        curve: (power %, deg/s) points for power 0..100, rising, interpolated
            linearly; (0, 0) is implied.
        gains: ((left forward, left backward), (right forward, right backward)):
            each motor's speed in each direction is the curve's times its gain.
    """

    curve: tuple = ((100.0, EV3_LARGE_MOTOR_DPS),)
    gains: tuple = ((1.0, 1.0), (1.0, 1.0))

    def __post_init__(self):
        points = ((0.0, 0.0),) + tuple(self.curve)
        if points[-1][0] != 100.0 or any(b[0] <= a[0] or b[1] < a[1] for a, b in zip(points, points[1:])):
            raise ValueError("a motor curve must rise through powers up to 100, got {!r}".format(self.curve))
        if len(self.gains) != 2 or any(len(g) != 2 or min(g) <= 0 for g in self.gains):
            raise ValueError("motor gains must be ((left fwd, left back), (right fwd, right back)) > 0")

    def speeds(self, left, right):
        """(left, right) signed wheel speeds in deg/s for powers in -100..100 %."""
        return self._speed(0, left), self._speed(1, right)

    def _speed(self, motor, power):
        magnitude = abs(power)
        p0, v0 = 0.0, 0.0
        for p1, v1 in self.curve:
            if magnitude <= p1:
                speed = v0 + (magnitude - p0) * ((v1 - v0) / (p1 - p0))
                break
            p0, v0 = p1, v1
        forward, backward = self.gains[motor]
        return speed * forward if power >= 0 else -speed * backward


EV3_LINEAR = MotorModel()

# The RCX hypothesis. Vamplew's Roverbot turned with one motor slow in reverse and the
# other faster ahead (Section 3.2), yet the learner found that alternating the two
# turns backed the robot down a straight (Section 5.2). Any no-slip drive with
# those speeds creeps forward when alternating; it reverses only if the slow wheel
# is effectively at least as fast as the fast one. Hypothesis (not measured): the
# RCX's power levels change torque far more than speed, so a loaded wheel reaches
# nearly the same speed at any level above a few per cent (the curve below saturates
# as 1 - exp(-power / 2%), scaled so that 15% gives the EV3 Roverbot's 15% speed:
# straight driving keeps its pace), and the motors run 13% faster backward than
# forward (chosen, not measured: enough to reverse at a few per cent of straight
# pace). Then a turn at (-6, +15)% drives the wheels at about (-170, +158) deg/s,
# alternating turns back away at about 4% of straight pace, and the ratio heuristic,
# whose turns now spin nearly on the spot, laps in about 2,900 decisions.
RCX_HYPOTHESIS = MotorModel(
    curve=((1.0, 62.0), (2.0, 100.0), (4.0, 136.0), (6.0, 150.0), (10.0, 156.5), (15.0, 157.5),
           (100.0, 160.0)),
    gains=((1.0, 1.13), (1.0, 1.13)))
