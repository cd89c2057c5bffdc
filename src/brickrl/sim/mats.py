"""Mats: reflectance images with a physical size, as the robot's light sensors see them.

A mat stores reflected light in EV3 percent (0..100) at ``mm_per_px`` (1 mm by
default), with y pointing up the mat. White paper reads about ``WHITE`` and black
tape about ``BLACK`` in the EV3's reflected-light mode. Built in:

- ``vamplew``: a closed black circuit on white with 10 left and right bends of varying
  sharpness, the line 40 mm wide so that both light sensors fit over it (Vamplew,
  Section 3.2), on a sheet that extends ``SURFACE_MARGIN_MM`` beyond the circuit
  (``make_mat("vamplew", margin=MM)`` for another sheet);
- ``gradient``: a smooth sheet from black (x = 0) to white, for the walking task
  (Vamplew, Section 3.1);
- ``arena``: a plain floor with walls on its four edges, for the beacon task.

``load_mat(path, width_cm, height_cm)`` reads a PNG (any image Pillow reads); its grey
levels map linearly from BLACK (0) to WHITE (255).

A mat keeps its image as bytes, one per pixel, row after row; the built-in mats come
from the disk cache (``truth_cache``) or plain Python, so that a simulator starts
without NumPy. ``reflectance`` gives the image as a NumPy array, for drawing.
"""

import functools
import math
import os

from . import truth_cache
from .track import VAMPLEW_LAYOUT, turtle_track

MAT_VERSION = 1
"""Bump when a built-in mat's drawing or a sensor's blur changes: cached images then miss."""

WHITE = 75
BLACK = 8
LINE_WIDTH_MM = 40.0
SURFACE_MARGIN_MM = 220.0
"""The vamplew sheet's margin beyond the box around the circuit's centreline (1.36 x
1.51 m in all); why this default: ``experiments/tasks/line_follow.py``, surface_margin."""
MAT_NAMES = ("vamplew", "gradient", "arena")



def inside(x, y, low_x, high_x, low_y, high_y):
    """Whether (x, y) lies in the box from (``low_x``, ``low_y``) to (``high_x``, ``high_y``),
    edges included: ``Mat.contains`` of a margin."""
    return low_x <= x <= high_x and low_y <= y <= high_y

class Mat:
    """A reflectance image and its size.

    Args:
        reflectance: (rows, cols) array of 0..100; row 0 is the mat's bottom edge (y=0).
        mm_per_px: pixel size in mm.
        name: for messages and reports.
        track: the line's centerline (``track.Track``) if the mat has one.
        walls: whether the mat's edges are walls (a robot there has crashed).
    """

    def __init__(self, reflectance, mm_per_px=1.0, name="custom", track=None, walls=False):
        import numpy as np

        reflectance = np.asarray(reflectance)
        if reflectance.ndim != 2 or min(reflectance.shape) < 2:
            raise ValueError("reflectance must be a 2-D image, got shape {}".format(reflectance.shape))
        pixels = np.clip(reflectance, 0, 100).astype(np.uint8)
        self._setup(pixels.tobytes(), pixels.shape, mm_per_px, name, track, walls)

    @classmethod
    def _of_pixels(cls, pixels, shape, name, track=None, walls=False):
        """A built-in mat from its pixels (bytes, 0..100, row after row, or a function
        giving them when first needed), at 1 mm per pixel, without NumPy."""
        mat = cls.__new__(cls)
        mat._setup(pixels, shape, 1.0, name, track, walls)
        return mat

    def _setup(self, pixels, shape, mm_per_px, name, track, walls):
        if not mm_per_px > 0:
            raise ValueError("mm_per_px must be > 0, got {!r}".format(mm_per_px))
        # A simulator reads the blurred image (``blurred_rows``), so a built-in mat's own
        # is read from the cache only when drawn or blurred anew.
        self._pixels, self._load = (None, pixels) if callable(pixels) else (bytes(pixels), None)
        self.mm_per_px = float(mm_per_px)
        self.rows, self.cols = shape
        self.width = self.cols * self.mm_per_px
        self.height = self.rows * self.mm_per_px
        self.name = name
        self.track = track
        if track is not None:
            track.mat = self
        self.walls = walls
        self.cache_key = None  # a built-in mat's digest: its blurred images are cached on disk
        self.made = ()  # a built-in mat's ``make_mat`` arguments after its name

    @property
    def reflectance(self):
        """The image, a read-only (rows, cols) NumPy array of uint8 (imports NumPy)."""
        import numpy as np

        return np.frombuffer(self.pixels(), dtype=np.uint8).reshape(self.rows, self.cols)

    def pixels(self):
        """The image as bytes, one per pixel (0..100), row after row from the bottom edge."""
        if self._pixels is None:
            self._pixels = self._load()
            self._load = None
        return self._pixels

    def __reduce_ex__(self, protocol):
        """A built-in mat is copied (pickled) by its name: ``make_mat`` rebuilds it, from the
        disk cache, so a simulator or env copy carries no image."""
        if self.cache_key is not None and self.name in MAT_NAMES:
            return make_mat, (self.name,) + self.made
        return object.__reduce_ex__(self, protocol)

    def contains(self, x, y, margin=0.0):
        """Whether (x, y) in mm lies on the mat, at least ``margin`` mm inside its edges."""
        return inside(x, y, margin, self.width - margin, margin, self.height - margin)

    @functools.lru_cache(maxsize=8)
    def blurred_rows(self, footprint_mm):
        """The mat as a light sensor of spot radius ``footprint_mm`` sees it, one
        ``bytes`` row per pixel row (fast to index from Python)."""
        if self.cache_key is None:
            data = memoryview(self._blurred(footprint_mm)).cast("B")
        else:
            image = truth_cache.cached("blur", truth_cache.digest_of(self.cache_key, float(footprint_mm)),
                                       {"image": ("B", (self.rows, self.cols))},
                                       lambda: {"image": self._blurred(footprint_mm)})["image"]
            data = image.cast("B")
        cols = self.cols
        return [data[i:i + cols].tobytes() for i in range(0, self.rows * cols, cols)]

    def _blurred(self, footprint_mm):
        import numpy as np
        from PIL import Image, ImageFilter

        image = Image.fromarray(self.reflectance)
        if footprint_mm > 0:
            # A Gaussian of sigma r/2 puts most of the weight inside the spot.
            image = image.filter(ImageFilter.GaussianBlur(footprint_mm / 2.0 / self.mm_per_px))
        return np.ascontiguousarray(image, dtype=np.uint8)

    def to_png(self, path):
        """Save the mat as a greyscale PNG (white paper = 255), top edge up, to a path or file."""
        import numpy as np
        from PIL import Image

        grey = (self.reflectance.astype(float) - BLACK) / (WHITE - BLACK) * 255
        Image.fromarray(np.clip(grey, 0, 255).astype(np.uint8)[::-1]).save(path, format="PNG")


def make_mat(name, margin=None):
    """A built-in mat by name (cached: mats are read-only); ``margin``: the vamplew
    sheet's margin around its circuit in mm (default ``SURFACE_MARGIN_MM``)."""
    if margin is not None and name != "vamplew":
        raise ValueError("a margin is for the vamplew mat (its circuit), not {!r}".format(name))
    if margin is not None and float(margin) == SURFACE_MARGIN_MM:
        margin = None  # one cached copy of the default sheet
    return _made(name, None if margin is None else float(margin))


@functools.lru_cache(maxsize=8)
def _made(name, margin):
    if name == "vamplew":
        return _vamplew(SURFACE_MARGIN_MM if margin is None else margin)
    if name == "gradient":
        return _gradient()
    if name == "arena":
        return _arena()
    raise ValueError("unknown mat {!r}; choose from: {}".format(name, ", ".join(MAT_NAMES)))


def _vamplew(margin=SURFACE_MARGIN_MM):
    probe = turtle_track(VAMPLEW_LAYOUT, (0.0, 0.0), 0.0, LINE_WIDTH_MM, (10.0, 10.0), maps=False)
    xs, ys = zip(*probe.points)
    low, high = (min(xs), min(ys)), (max(xs), max(ys))
    size = (float(math.ceil(high[0] - low[0] + 2 * margin)), float(math.ceil(high[1] - low[1] + 2 * margin)))
    start = (margin - low[0], margin - low[1])
    track = turtle_track(VAMPLEW_LAYOUT, start, 0.0, LINE_WIDTH_MM, size)
    key = truth_cache.digest_of("vamplew", MAT_VERSION, truth_cache.doubles(track.points), LINE_WIDTH_MM,
                                WHITE, BLACK, size)
    shape = (int(size[1]), int(size[0]))

    def draw():
        import numpy as np
        from PIL import Image, ImageDraw

        image = Image.new("L", (int(size[0]), int(size[1])), WHITE)
        pen = ImageDraw.Draw(image)
        r = LINE_WIDTH_MM / 2
        for x, y in track.points:
            pen.ellipse([x - r, y - r, x + r, y + r], fill=BLACK)
        return {"image": np.asarray(image, dtype=np.uint8)}

    def pixels():
        return truth_cache.cached("mat", key, {"image": ("B", shape)}, draw)["image"].tobytes()

    mat = Mat._of_pixels(pixels, shape, "vamplew", track=track)
    mat.cache_key = key
    mat.made = () if margin == SURFACE_MARGIN_MM else (margin,)
    return mat


def _gradient(width=2000, height=600):
    # np.linspace(BLACK, WHITE, width) as uint8 (i * step + start, the last value the
    # stop), row after row.
    step = (WHITE - BLACK) / (width - 1)
    row = bytes([int(i * step + BLACK) for i in range(width - 1)] + [WHITE])
    mat = Mat._of_pixels(row * height, (height, width), "gradient")
    mat.cache_key = truth_cache.digest_of("gradient", MAT_VERSION, mat.pixels())
    return mat


def _arena(width=2000, height=1600, floor=50):
    mat = Mat._of_pixels(bytes([floor]) * (width * height), (height, width), "arena", walls=True)
    mat.cache_key = truth_cache.digest_of("arena", MAT_VERSION, width, height, floor)
    return mat


def load_mat(path, width_cm, height_cm, mm_per_px=1.0):
    """A mat from an image file and its physical size.

    Raises:
        ValueError: the file is missing or not an image, or a size is not positive.
    """
    for name, value in (("width_cm", width_cm), ("height_cm", height_cm), ("mm_per_px", mm_per_px)):
        if not isinstance(value, (int, float)) or not value > 0 or not math.isfinite(value):
            raise ValueError("{} must be a positive number, got {!r}".format(name, value))
    import numpy as np
    from PIL import Image, UnidentifiedImageError

    if not os.path.isfile(path):
        raise ValueError("mat file not found: {}".format(path))
    try:
        with Image.open(path) as image:
            grey = image.convert("L")
    except (UnidentifiedImageError, OSError) as e:
        raise ValueError("mat file {} is not an image Pillow can read ({})".format(path, e)) from None
    cols = max(2, int(round(width_cm * 10 / mm_per_px)))
    rows = max(2, int(round(height_cm * 10 / mm_per_px)))
    grey = np.asarray(grey.resize((cols, rows), Image.BILINEAR), dtype=float)[::-1]
    name = os.path.splitext(os.path.basename(path))[0]
    return Mat(BLACK + grey / 255.0 * (WHITE - BLACK), mm_per_px, name)
