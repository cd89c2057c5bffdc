"""What a real brick adds to a decision besides its wait: I/O time and motor ramps.

Profiles (docs/ev3-facts.md, "Time on a real brick"; estimates, none measured on a brick):

- ``ideal``: the default; reads and commands take no time, speeds change at once.
- ``ev3dev``: each sysfs read or write costs about 1 ms, and ev3dev2's ``on()`` makes 3
  writes per motor, so a drive command costs 6 ms and each sensor value read 1 ms
  (the IR beacon: 2, distance and heading); its default ramp is none.
- ``pybricks``: ``Motor.run`` ramps speed at about 3200 deg/s^2 (about 96 deg/s of
  change in 30 ms); its reads and commands are C calls, taken as free.

Time spent in I/O passes in the world (the robot keeps moving), and the task still
waits its full period after it, as the core tasks do.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Timing:
    """Attributes:
        read_ms: per sensor value read.
        drive_ms: per drive command (both motors).
        ramp_dps2: motor acceleration limit in deg/s^2; 0: speed changes at once.
    """

    read_ms: float = 0.0
    drive_ms: float = 0.0
    ramp_dps2: float = 0.0

    def __post_init__(self):
        for name in ("read_ms", "drive_ms", "ramp_dps2"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise ValueError("timing {} must be a number >= 0, got {!r}".format(name, value))


TIMINGS = {
    "ideal": Timing(),
    "ev3dev": Timing(read_ms=1.0, drive_ms=6.0),
    "pybricks": Timing(ramp_dps2=3200.0),
}


def timing(name_or_timing):
    """A ``Timing`` from a profile name (or a ``Timing``, as given)."""
    if isinstance(name_or_timing, Timing):
        return name_or_timing
    if name_or_timing not in TIMINGS:
        raise ValueError("unknown timing {!r}; choose from: {}".format(name_or_timing, ", ".join(TIMINGS)))
    return TIMINGS[name_or_timing]
