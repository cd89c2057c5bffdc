"""The truth maps' disk cache: the same maps as a fresh build; damaged or foreign files rebuilt."""

import os

import numpy as np
import pytest

from brickrl.sim import track as track_module
from brickrl.sim import truth_cache
from brickrl.sim.mats import LINE_WIDTH_MM
from brickrl.sim.track import VAMPLEW_LAYOUT, turtle_track

SIZE = (1360.0, 1506.0)


def _track():
    return turtle_track(VAMPLEW_LAYOUT, (400.0, 300.0), 0.0, LINE_WIDTH_MM, SIZE)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _fresh(t):
    return track_module._truth_maps(t.points, t.s, t.length, SIZE)


def _files(cache):
    return sorted(p for p in os.listdir(cache) if p.endswith(".npz"))


def _same_maps(t):
    arc, dist = _fresh(t)
    np.testing.assert_array_equal(t._arc, arc)
    np.testing.assert_array_equal(t._dist, dist)
    assert t._arc.dtype == np.float64 and t._dist.dtype == np.float64


def test_maps_are_cached_and_loaded_the_same(cache, monkeypatch):
    first = _track()
    assert len(_files(cache)) == 1
    _same_maps(first)
    built = []
    original = track_module._truth_maps
    monkeypatch.setattr(track_module, "_truth_maps", lambda *a: built.append(a) or original(*a))
    second = _track()
    assert built == []  # loaded, not built
    _same_maps(second)
    for x, y in ((400.0, 300.0), (5.0, 5.0), (700.0, 800.0), (-20.0, 4000.0)):
        assert first.locate(x, y) == second.locate(x, y)
    s, d = first.locate(5.0, 5.0)
    assert s is None and d == float("inf")


@pytest.mark.parametrize("damage", ["truncate", "garbage", "flip"])
def test_a_damaged_file_is_rebuilt(cache, damage):
    _track()
    path = cache / _files(cache)[0]
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "garbage":
        data = bytearray(b"not a zip at all" * 10)
    else:
        data[len(data) // 2] ^= 0xFF  # inside the arrays: the zip CRC no longer matches
    path.write_bytes(bytes(data))
    t = _track()
    _same_maps(t)
    digest = truth_cache._digest(t.points, t.s, t.length, SIZE, (track_module.CELL_MM, track_module.BAND_MM))
    shape = (t._arc.shape, np.float64)

    def fail():
        raise AssertionError("the repaired file should have been read")

    truth_cache.cached("truth", digest, {"arc": shape, "dist": shape}, fail)  # repaired


def test_a_foreign_file_is_not_taken(cache):
    t = _track()
    path = cache / _files(cache)[0]
    # Same name, another track's maps (as a stale version would leave), then an object array.
    np.savez(str(path), arc=np.zeros_like(t._arc), dist=np.zeros_like(t._dist), digest=np.array("someone else"))
    _same_maps(_track())
    np.savez(str(path), arc=np.array([{"x": 1}], dtype=object), dist=t._dist, digest=np.array("x"))
    _same_maps(_track())


def test_an_unwritable_cache_still_gives_the_maps(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the directory would be")
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(blocker / "cache"))
    _same_maps(_track())


def test_the_cache_follows_xdg(tmp_path, monkeypatch):
    monkeypatch.delenv("BRICKRL_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert truth_cache.cache_dir() == str(tmp_path / "brickrl")


def test_built_in_mats_and_their_blur_are_cached_the_same(cache):
    from brickrl.sim import mats

    fresh = mats._vamplew()
    assert {p.split("-")[0] for p in _files(cache)} == {"truth", "mat"}
    rows = fresh.blurred_rows(4.0)
    assert {p.split("-")[0] for p in _files(cache)} == {"truth", "mat", "blur"}
    again = mats._vamplew()
    np.testing.assert_array_equal(again.reflectance, fresh.reflectance)
    assert again.blurred_rows(4.0) == rows
    assert [bytes(r) for r in fresh._blurred(4.0)] == rows  # the cache holds what PIL computes
    for name in _files(cache):  # damage every file: each is rebuilt, the same
        (cache / name).write_bytes(b"\x00" * 64)
    third = mats._vamplew()
    np.testing.assert_array_equal(third.reflectance, fresh.reflectance)
    assert third.blurred_rows(4.0) == rows
    assert third.blurred_rows(2.0) != rows  # another footprint, another image
