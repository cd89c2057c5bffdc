"""The line-following circuit: a closed centerline, its bends, and where a point is on it.

The circuit is drawn like a turtle: straights and arcs, with the turn angles chosen to
sum to one full turn; the remaining gap in position is spread along the path so that
the loop closes (for the ``vamplew`` layout it is large, about 0.94 m, so the closed
circuit's bends are not the layout's: their places and turns are measured on it).
``locate`` answers, for a point on the mat, the nearest
centerline position (arc length) and the distance to it, from maps precomputed per
2 mm cell (a few MiB), so it costs two lookups per call. The maps and a turtle
circuit's geometry are built with NumPy once and cached on disk (``truth_cache``);
a process that finds them there reads them without importing NumPy.
"""

import math
from dataclasses import dataclass

from . import truth_cache

# (straight before the bend in mm, turn in degrees (+ left), radius in mm): Vamplew's
# circuit had 10 left and right bends of varying sharpness; turns sum to +360.
VAMPLEW_LAYOUT = (
    (300, 90, 180), (200, 60, 110), (120, -70, 140), (150, 100, 90), (180, 45, 260),
    (250, -45, 200), (160, 110, 120), (100, -80, 100), (220, 70, 170), (140, 80, 130),
)
SPACING_MM = 4.0
CELL_MM = 2.0
BAND_MM = 100.0
GEOMETRY_VERSION = 1
"""Bump when ``turtle_track``'s drawing changes: cached circuits then miss."""


@dataclass(frozen=True)
class Bend:
    start: float  # arc length where the bend begins (mm)
    end: float
    turn: float  # degrees, + left



def nearest(maps, cols, rows, x, y):
    """``Track.locate`` on a track's ``maps`` (arc, distance) of ``cols`` x ``rows`` cells."""
    cx = int(x / CELL_MM)
    cy = int(y / CELL_MM)
    # min(max(c, 0), n - 1), without the calls
    k = (0 if cy < 0 else (rows - 1 if cy >= rows else cy)) * cols + (0 if cx < 0 else (cols - 1 if cx >= cols else cx))
    arc, dist = maps
    s = arc[k]
    return (None if s != s else s), dist[k]

class Track:
    """A closed centerline: ``points``, a list of (x, y) in mm ``SPACING_MM`` apart,
    ``seg_len`` and ``s`` (lists: each segment's length and the arc length at each
    point) and ``length``; with maps, ``_arc`` and ``_dist`` are (rows, cols)
    memoryviews of floats per ``CELL_MM`` cell and ``_flat`` the same flattened.

    Args:
        points: the closed polyline (first point not repeated at the end).
        bends: the bends, in arc length along the line.
        width: line width in mm.
        size: (width, height) of the mat in mm, for the lookup map.
        maps: build the lookup maps (a track only measured, never located on, needs none).
        measured: (seg_len, s, length) when known (a cached circuit), else measured here.
    """

    def __init__(self, points, bends, width, size, maps=True, measured=None):
        self.mat = None  # the mat it is drawn on, if any (set by ``mats.Mat``)
        self.points = [(float(x), float(y)) for x, y in points]
        self.bends = list(bends)
        self.width = float(width)
        self.seg_len, self.s, self.length = measured if measured is not None else _measure(self.points)
        self._bend_ends = sorted(b.end for b in self.bends)
        if maps:
            self._arc, self._dist = truth_cache.load_or_build(
                _truth_maps, self.points, self.s, self.length, size, (CELL_MM, BAND_MM))
            self.grid_rows, self.grid_cols = self._arc.shape
            # Flat views: indexing one gives a Python float as fast as a list does.
            self.maps = (self._arc.cast("B").cast("d"), self._dist.cast("B").cast("d"))

    def arrays(self):
        """The truth maps as NumPy, for engines that locate many robots at once
        (``experiments.batch``); copies, so writing to them changes nothing here.

        Returns:
            A dict of two (rows, cols) float arrays over ``CELL_MM`` cells (cell
            ``(int(y / CELL_MM), int(x / CELL_MM))``, clamped to the map, as ``locate``
            reads them): ``arc``, the arc length along the line of the centerline point
            nearest the cell (NaN far from the line), and ``dist``, the cell's distance
            to the centerline in mm.
        """
        import numpy as np

        shape = (self.grid_rows, self.grid_cols)
        return {"arc": np.array(self._arc, dtype=float).reshape(shape),
                "dist": np.array(self._dist, dtype=float).reshape(shape)}

    def __reduce_ex__(self, protocol):
        """The circuit of a built-in mat is copied as that mat's (``Mat.__reduce_ex__``):
        its truth maps are rebuilt, not carried."""
        if self.mat is not None and self.mat.cache_key is not None:
            return getattr, (self.mat, "track")
        return object.__reduce_ex__(self, protocol)

    def heading_at(self, i):
        """Direction of the line at point ``i``, in radians."""
        (x0, y0), (x1, y1) = self.points[i], self.points[(i + 1) % len(self.points)]
        return math.atan2(y1 - y0, x1 - x0)

    def locate(self, x, y):
        """(arc length of the nearest centerline position, distance to it), in mm, to
        within a cell (``CELL_MM``); (None, inf) far from the line. Two array lookups."""
        return nearest(self.maps, self.grid_cols, self.grid_rows, x, y)

    def bends_before(self, progress, start):
        """Bends whose end lies within ``progress`` mm of travel forward from ``start``."""
        if progress <= 0:
            return 0
        laps, rest = divmod(progress, self.length)
        count = int(laps) * len(self._bend_ends)
        for end in self._bend_ends:
            ahead = (end - start) % self.length
            if 0 < ahead <= rest:
                count += 1
        return count


def _measure(points):
    """(seg_len, s, length) of a closed polyline, by NumPy (``length`` is its pairwise sum)."""
    import numpy as np

    p = np.asarray(points, dtype=float)
    seg = np.diff(np.vstack([p, p[:1]]), axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    s = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
    return seg_len.tolist(), s.tolist(), float(seg_len.sum())


def _truth_maps(points, s, length, size):
    """Per CELL_MM cell of the mat, at its centre: the arc length of the nearest point
    of the centerline (projected onto its segments) and the distance to it. Cells
    farther than BAND_MM from the line get (None, inf): there the robot has lost the
    line and its position along it means nothing."""
    import numpy as np

    points = np.asarray(points, dtype=float)
    cols = int(math.ceil(size[0] / CELL_MM))
    rows = int(math.ceil(size[1] / CELL_MM))
    arc = np.full((rows, cols), np.nan)
    dist = np.full((rows, cols), np.inf)
    reach = int(math.ceil(BAND_MM / CELL_MM))
    n = len(points)
    for i in range(n):
        a, b = points[i], points[(i + 1) % n]
        ab = b - a
        ab2 = float(ab @ ab)
        c0 = max(0, int(min(a[0], b[0]) / CELL_MM) - reach)
        c1 = min(cols, int(max(a[0], b[0]) / CELL_MM) + reach + 1)
        r0 = max(0, int(min(a[1], b[1]) / CELL_MM) - reach)
        r1 = min(rows, int(max(a[1], b[1]) / CELL_MM) + reach + 1)
        if c0 >= c1 or r0 >= r1:
            continue
        xs = (np.arange(c0, c1) + 0.5) * CELL_MM - a[0]
        ys = (np.arange(r0, r1) + 0.5) * CELL_MM - a[1]
        px, py = np.meshgrid(xs, ys)
        t = np.clip((px * ab[0] + py * ab[1]) / ab2, 0.0, 1.0)
        d = np.hypot(px - t * ab[0], py - t * ab[1])
        box = dist[r0:r1, c0:c1]
        closer = (d < box) & (d <= BAND_MM)
        box[closer] = d[closer]
        arc[r0:r1, c0:c1][closer] = ((s[i] + t * math.sqrt(ab2)) % length)[closer]
    return arc, dist


def turtle_track(layout, start, heading, width, size, spacing=SPACING_MM, maps=True):
    """Build a closed ``Track`` from (straight, turn, radius) steps, starting at ``start``
    facing ``heading`` (radians); ``maps``: see ``Track``. The geometry is cached on disk
    per layout, start, heading, spacing and NumPy build (``truth_cache``)."""
    layout = tuple(tuple(float(v) for v in step) for step in layout)
    start = (float(start[0]), float(start[1]))
    heading, spacing = float(heading), float(spacing)
    key = truth_cache.digest_of("turtle v{}".format(GEOMETRY_VERSION), layout, start, heading, spacing,
                                truth_cache.numpy_fingerprint())
    geometry = truth_cache.cached(
        "track", key, {"points": ("d", (None, 2)), "seg_len": ("d", (None,)), "s": ("d", (None,))},
        lambda: _turtle_geometry(layout, start, heading, spacing), check=_whole_geometry)
    flat = geometry["points"].cast("B").cast("d").tolist()
    meta = geometry["meta"]
    bends = [Bend(*b) for b in meta["bends"]]
    measured = (geometry["seg_len"].tolist(), geometry["s"].tolist(), meta["length"])
    return Track(list(zip(flat[0::2], flat[1::2])), bends, width, size, maps, measured)


def _whole_geometry(geometry):
    """Whether a read circuit's parts agree (a file may hold anything): its figures are
    what its points imply (each segment's length, the arc lengths their sums, the
    length their total, the bends on the line), to a micrometre."""
    meta, n = geometry["meta"], len(geometry["s"])
    if not (isinstance(meta, dict) and type(meta.get("length")) is float and n >= 3
            and geometry["points"].shape[0] == n == len(geometry["seg_len"])
            and isinstance(meta.get("bends"), list)
            and all(isinstance(b, list) and len(b) == 3 and all(type(v) is float for v in b)
                    for b in meta["bends"])):
        return False
    flat = geometry["points"].cast("B").cast("d")
    seg_len, s, length = geometry["seg_len"], geometry["s"], meta["length"]
    at = 0.0
    for i in range(n):
        j = (i + 1) % n
        if not (abs(s[i] - at) <= 1e-3 and abs(seg_len[i] - math.hypot(flat[2 * j] - flat[2 * i],
                                                                        flat[2 * j + 1] - flat[2 * i + 1])) <= 1e-3):
            return False
        at += seg_len[i]
    return abs(at - length) <= 1e-3 and all(0.0 <= b[0] <= b[1] <= length + 1e-3 for b in meta["bends"])


def _turtle_geometry(layout, start, heading, spacing):
    """The circuit's points, their segments' lengths and arc lengths (NumPy arrays), and
    under "meta" its length and bends (as ``Track`` and ``Bend`` take them)."""
    import numpy as np

    x, y = start
    th = heading
    pts = [(x, y)]
    corners = []  # (first, last) point index of each bend
    for straight, turn, radius in layout:
        n = max(1, int(round(straight / spacing)))
        for _ in range(n):
            x += math.cos(th) * straight / n
            y += math.sin(th) * straight / n
            pts.append((x, y))
        first = len(pts) - 1
        arc = abs(math.radians(turn)) * radius
        n = max(2, int(round(arc / spacing)))
        sign = 1.0 if turn > 0 else -1.0
        for _ in range(n):
            dth = sign * arc / n / radius
            # chord of the arc step
            x += math.cos(th + dth / 2) * 2 * radius * math.sin(abs(dth) / 2)
            y += math.sin(th + dth / 2) * 2 * radius * math.sin(abs(dth) / 2)
            th += dth
            pts.append((x, y))
        corners.append((first, len(pts) - 1))
    pts = np.array(pts)
    gap = pts[-1] - pts[0]
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    pts = pts - np.outer(along / along[-1], gap)
    pts = pts[:-1]
    # Resample at even spacing so arc length and index agree.
    closed = np.vstack([pts, pts[:1]])
    steps = np.diff(closed, axis=0)
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*steps.T))])
    n = int(cum[-1] // spacing)
    at = np.linspace(0, cum[-1], n, endpoint=False)
    even = np.column_stack([np.interp(at, cum, closed[:, 0]), np.interp(at, cum, closed[:, 1])])
    # Each bend where the closed circuit has it: its first and last points' arc length
    # (scaled to the resampled line's length) and the heading change between them.
    scale = np.hypot(*np.diff(np.vstack([even, even[:1]]), axis=0).T).sum() / cum[-1]
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    bends = []
    for first, last in corners:
        change = [headings[j % len(steps)] - headings[(j - 1) % len(steps)] for j in range(first, last)]
        turn = math.degrees(sum((c + math.pi) % (2 * math.pi) - math.pi for c in change))
        bends.append(Bend(float(cum[first] * scale), float(cum[last] * scale), float(turn)))
    seg_len, s, length = _measure(even)
    return {"points": np.ascontiguousarray(even, dtype=float), "seg_len": np.array(seg_len),
            "s": np.array(s), "meta": {"length": length, "bends": [[b.start, b.end, b.turn] for b in bends]}}
