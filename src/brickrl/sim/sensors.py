"""EV3 sensor models, each quirk a switchable parameter (facts from docs/ev3-facts.md).

Light: reflected light 0..100, the mat averaged over the spot (``Mat.blurred_rows``),
plus uniform noise spanning ``noise`` % of the range (Vamplew saw up to 10% on a still
surface), plus an optional height term (readings fall as the sensor rises), plus an optional slow
drift of the reflected light shared by a robot's sensors (``light_drift``, off by default).

Infrared beacon: distance rises linearly to 100 at ``full_scale_cm`` (about 80 cm, SOQ
paper) and stays at 100 up to ``max_range_cm`` (200 cm, the EV3 guide), beyond which,
or outside the field of view, the beacon is not seen (None). Heading is the bearing in
units of about 3 degrees, -25..25 (negative: to the left). Quirks: readings
scatter nearer than 35 cm (ev3dev-lang-python #520), on by default; sticking at
heading 0 / distance 100 after 20-30 s (ev3dev #1299), off by default, since when the
20-30 s start (power-on, mode switch or each read) is not known.
"""

import math
from dataclasses import dataclass

from .light_drift import LightDrift


@dataclass(frozen=True)
class LightModel:
    footprint_mm: float = 4.0
    noise: float = 10.0
    height_gain: float = 0.0  # fraction of the reading lost per mm of height
    drift: LightDrift = None  # the chassis' rocking, a ``light_drift.LightDrift``; None: none


def light_reading(rows, n_rows, n_cols, px_per_mm, x, y, c, s, forward, left, dim, noise, u):
    """A light sensor's reading 0..100: the blurred mat ``rows`` (one ``bytes`` per pixel
    row, ``n_rows`` by ``n_cols``; 0 off the mat: nothing reflects) at the spot
    ``forward``, ``left`` pixels from a robot at (x, y) mm heading (c, s) = (cos, sin),
    times ``dim`` (the height term, None: none), plus ``u``'s share of the noise span
    (``u`` a uniform draw), rounded half up (``light_reader``'s function)."""
    return light_reader(rows, n_rows, n_cols, px_per_mm, forward, left, noise)(x, y, c, s, dim, u)


def light_reader(rows, n_rows, n_cols, px_per_mm, forward, left, noise):
    """``light_reading`` of one sensor on one mat, with those constants bound once: a
    function (x, y, c, s, dim, u), for loops that read every step."""

    def read(x, y, c, s, dim, u):
        col = int(x * px_per_mm + c * forward - s * left)
        row = int(y * px_per_mm + s * forward + c * left)
        value = rows[row][col] if 0 <= row < n_rows and 0 <= col < n_cols else 0
        if dim is not None:
            value *= dim
        value += (u - 0.5) * noise
        return 0 if value < 0 else (100 if value > 100 else int(value + 0.5))

    return read


_hypot, _atan2 = math.hypot, math.atan2
_RAD_TO_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class InfraredModel:
    full_scale_cm: float = 80.0
    max_range_cm: float = 200.0
    fov_deg: float = 75.0
    degrees_per_unit: float = 3.0
    distance_noise: float = 2.0
    heading_noise: float = 1.0
    near_quirk_cm: float = 35.0  # nearer than this, readings scatter (0: off)
    stick_after_ms: float = 0.0  # e.g. 25000: then reads heading 0, distance 100

    def read(self, dx_mm, dy_mm, theta, time_ms, rng):
        """(distance, heading) of a beacon at (dx, dy) mm from the sensor, for a sensor
        facing ``theta``; (None, None) when not seen."""
        return self.reader(rng.random)(dx_mm, dy_mm, theta, time_ms)

    def reader(self, rand):
        """``read`` drawing from ``rand`` (a generator's ``random``), with this model's
        constants bound once: a function (dx_mm, dy_mm, theta, time_ms), for loops that
        read every step."""
        stick, fov, max_range, near = self.stick_after_ms, self.fov_deg, self.max_range_cm, self.near_quirk_cm
        full_scale, per_unit = self.full_scale_cm, self.degrees_per_unit
        # (rand() - 0.5) * 2 * dn: doubling is exact, so 2 * dn first is the same float.
        far_noise = 2 * self.distance_noise, 2 * self.heading_noise
        near_noise = 2 * (self.distance_noise * 5), 2 * (self.heading_noise * 4)
        hypot, atan2, to_deg = _hypot, _atan2, _RAD_TO_DEG

        def read(dx_mm, dy_mm, theta, time_ms):
            if stick and time_ms >= stick:
                distance, heading = 100, 0
            else:
                d_cm = hypot(dx_mm, dy_mm) / 10.0
                # math.degrees(v) is v * (180 / pi) in C (mathmodule.c), the same float.
                bearing = ((atan2(dy_mm, dx_mm) - theta) * to_deg + 180.0) % 360.0 - 180.0
                if d_cm > max_range or bearing > fov or bearing < -fov:  # abs(bearing) > fov
                    distance = heading = None
                else:
                    dn, hn = near_noise if near and d_cm < near else far_noise
                    distance = round(d_cm * 100.0 / full_scale + (rand() - 0.5) * dn)
                    heading = round(-bearing / per_unit + (rand() - 0.5) * hn)
                    distance = 0 if distance < 0 else (100 if distance > 100 else distance)
                    heading = -25 if heading < -25 else (25 if heading > 25 else heading)
            return distance, heading

        return read
