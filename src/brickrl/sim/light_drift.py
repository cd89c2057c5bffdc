"""A slow common drift of the light readings: the sensors' height and tilt as the robot moves.

Vamplew found the RCX light sensor's noise "further exacerbated by variations in the
height or orientation of the light sensor relative to the surface as the robot moved"
(Section 5.1). A reflective sensor a few mm above paper reads roughly as the inverse
square of its height, so a millimetre of pitch or bounce at 8 mm moves the reading by
about a quarter; the chassis rocks with each wheel turn (a 56 mm wheel turns once per
176 mm, about 75 decisions at the Roverbot's pace). Modelled as one gain shared by the
robot's light sensors, ``1 + g``, with ``g`` a first-order autoregressive process of
standard deviation ``sigma`` and time constant ``tau_ms``. A ``sensors.LightModel``
with a ``drift`` makes ``world.World.light`` apply it: ``g`` is 0 when the robot is
placed (at rest, as when the sensors were calibrated), stepped once per decision from
the world's generator, and scales the mat's reflected light before the sensor's noise.
"""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LightDrift:
    """Attributes:
        sigma: standard deviation of the gain's deviation from 1.
        tau_ms: its correlation time.
    """

    sigma: float = 0.15
    tau_ms: float = 1500.0

    def __post_init__(self):
        if not (self.sigma >= 0 and self.tau_ms > 0):
            raise ValueError("light drift needs sigma >= 0 and tau_ms > 0, got {!r}".format(self))

    def step(self, g, elapsed_ms, rng):
        """The deviation ``elapsed_ms`` after ``g``, drawn from ``rng`` (a ``random.Random``)."""
        rho = math.exp(-elapsed_ms / self.tau_ms)
        return rho * g + math.sqrt(1.0 - rho * rho) * self.sigma * rng.gauss(0.0, 1.0)
