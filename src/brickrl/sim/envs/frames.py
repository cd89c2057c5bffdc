"""Pictures of a simulated episode for ``render()``: the mat seen from above, its walls,
the robot with a line for its heading, and the beacon. NumPy only, a few hundred
pixels drawn per frame over a background made once."""

import math

import numpy as np

from ..mats import WHITE

PX_MM = 4.0
"""Millimetres per pixel of a frame (a 2 m arena is 500 pixels wide)."""

WALL = (90, 60, 30)
ROBOT = (220, 30, 30)
HEADING = (255, 230, 0)
BEACON = (30, 90, 230)


class Frame:
    """A mat's background at ``PX_MM`` per pixel, and where a point of the mat falls on it.

    Args:
        mat: a ``mats.Mat``; its edges are drawn as walls when ``mat.walls``.
    """

    def __init__(self, mat):
        self.step = max(1, int(round(PX_MM / mat.mm_per_px)))
        self.scale = mat.mm_per_px * self.step  # mm per frame pixel
        grey = mat.reflectance[::self.step, ::self.step].astype(np.float32) * (255.0 / WHITE)
        self.background = np.repeat(np.clip(grey, 0, 255).astype(np.uint8)[::-1, :, None], 3, axis=2)
        if mat.walls:
            edge = 3
            for part in (self.background[:edge], self.background[-edge:],
                         self.background[:, :edge], self.background[:, -edge:]):
                part[...] = WALL

    def pixel(self, x, y):
        """(row, col) of the mat point (x, y) in mm (row 0 is the mat's far edge)."""
        return self.background.shape[0] - 1 - int(y / self.scale), int(x / self.scale)

    def image(self):
        return self.background.copy()

    def disc(self, image, x, y, radius_mm, colour):
        """Fill a disc of ``radius_mm`` around (x, y), clipped to the frame."""
        row, col = self.pixel(x, y)
        r = max(1, int(radius_mm / self.scale))
        rows, cols = image.shape[:2]
        r0, r1, c0, c1 = max(0, row - r), min(rows, row + r + 1), max(0, col - r), min(cols, col + r + 1)
        if r0 >= r1 or c0 >= c1:
            return
        yy, xx = np.ogrid[r0:r1, c0:c1]
        image[r0:r1, c0:c1][(yy - row) ** 2 + (xx - col) ** 2 <= r * r] = colour

    def heading(self, image, x, y, theta, length_mm, colour):
        """A line from (x, y) ``length_mm`` along heading ``theta`` (radians, 0 = +x)."""
        n = max(2, int(length_mm / self.scale) + 1)
        for i in range(n):
            d = length_mm * i / (n - 1)
            self._dot(image, x + d * math.cos(theta), y + d * math.sin(theta), colour, thick=1)

    def robot(self, image, world, colour=ROBOT):
        """The robot as a disc of half its body radius with its heading drawn to the body's edge."""
        reach = world.robot.body_radius_mm
        self.disc(image, world.x, world.y, reach / 2.0, colour)
        self.heading(image, world.x, world.y, world.theta, reach, HEADING)

    def _dot(self, image, x, y, colour, thick=0):
        row, col = self.pixel(x, y)
        rows, cols = image.shape[:2]
        r0, r1 = max(0, row - thick), min(rows, row + thick + 1)
        c0, c1 = max(0, col - thick), min(cols, col + thick + 1)
        if r0 < r1 and c0 < c1:
            image[r0:r1, c0:c1] = colour
