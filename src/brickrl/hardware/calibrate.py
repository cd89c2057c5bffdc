"""Calibrating the light sensors over the light and the dark surface (Vamplew, Section 3.2).

Vamplew scaled each reading to -0.5..0.5 from a light and a dark sample; the
line-following task reads through that scaling (``core.features.Calibration``). Both
sensors are sampled together and share one scaling, as the task uses one. Python 3.5
syntax: it runs on the brick.
"""

from ..core.features import Calibration
from .ui import wait_press

SAMPLES = 20
GAP_MS = 10


def calibrate(brick, ready, sensors=("left", "right"), samples=SAMPLES, gap_ms=GAP_MS):
    """Sample ``sensors`` over each surface; returns a ``Calibration``.

    Args:
        brick: a Brick with the light sensors.
        ready: called with "light", then "dark"; returns when the robot sits there.
        samples, gap_ms: readings per sensor and the time between them (the RCX sensor
            was noisy, up to 10% on a still surface, so one reading is not enough).

    Raises:
        ValueError: the light surface did not read lighter than the dark one.
    """
    means = {}
    for surface in ("light", "dark"):
        ready(surface)
        total = 0
        for _ in range(samples):
            for sensor in sensors:
                total += brick.light(sensor)
            brick.wait(gap_ms)
        means[surface] = total / float(samples * len(sensors))
    if not means["light"] > means["dark"]:
        raise ValueError("the light surface read {:.1f} and the dark one {:.1f}: the light one must read "
                         "higher; put the sensors over white paper first, then over the line".format(
                             means["light"], means["dark"]))
    return Calibration(light=means["light"], dark=means["dark"])


def button_prompt(brick, show):
    """A ``ready`` for ``calibrate`` on the brick: a message, then a centre-button press."""

    def ready(surface):
        show("calibrate", "Calibrate: both sensors on the {} surface, then press centre".format(
            "LIGHT (paper)" if surface == "light" else "DARK (line)"))
        wait_press(brick, ("center",))

    return ready
