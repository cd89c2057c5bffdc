import math

import numpy as np
import pytest

from brickrl.sim import load_mat, make_mat
from brickrl.sim.mats import BLACK, LINE_WIDTH_MM, WHITE, Mat
from brickrl.sim.robots import ROVERBOT
from brickrl.sim.track import SPACING_MM


def test_vamplew_circuit_has_ten_left_and_right_bends():
    mat = make_mat("vamplew")
    turns = [b.turn for b in mat.track.bends]
    assert len(turns) == 10
    assert any(t > 0 for t in turns) and any(t < 0 for t in turns)
    assert len(set(abs(t) for t in turns)) >= 5  # of varying sharpness
    # Closing the layout's loop bends its straights slightly: the bends carry the rest.
    assert 350 < sum(turns) <= 360


def test_each_bend_is_where_the_closed_circuit_turns():
    # The bends (and the truth's bend count) follow the circuit as drawn, not the layout.
    track = make_mat("vamplew").track
    n = len(track.points)

    def heading_change(a, b):
        i, j = int(a / SPACING_MM) % n, int(b / SPACING_MM) % n
        d = math.degrees(track.heading_at(j) - track.heading_at(i))
        return (d + 180) % 360 - 180

    bends = track.bends
    for bend, after in zip(bends, bends[1:] + bends[:1]):
        assert abs(heading_change(bend.start, bend.end) - bend.turn) < 3
        assert abs(heading_change(bend.end, after.start)) < 4  # the straight after it


def test_vamplew_line_is_closed_wide_enough_and_never_crosses_itself():
    mat = make_mat("vamplew")
    p = np.array(mat.track.points)
    steps = np.hypot(*np.diff(np.vstack([p, p[:1]]), axis=0).T)
    assert steps.max() < 5.0  # closed: the last point is next to the first
    (_, left), (_, right) = ROVERBOT.light_sensors["left"], ROVERBOT.light_sensors["right"]
    assert abs(left - right) + 2 * 4.0 < LINE_WIDTH_MM  # both sensor spots fit over the line
    # Points far apart along the line are far apart on the mat: no crossing, no touching.
    n = len(p)
    d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    along = np.abs(np.arange(n)[:, None] - np.arange(n)[None, :])
    along = np.minimum(along, n - along) * 4.0
    assert d[along > 200].min() > 3 * LINE_WIDTH_MM
    # The mat keeps a margin around the line.
    assert p[:, 0].min() > 150 and p[:, 1].min() > 150
    assert p[:, 0].max() < mat.width - 150 and p[:, 1].max() < mat.height - 150


def test_track_locates_points_on_and_off_the_line():
    track = make_mat("vamplew").track
    x, y = track.points[100]
    s, d = track.locate(x, y)
    assert abs(s - track.s[100]) < 3 and d < 2
    s, d = track.locate(x, y + 300)
    assert d == float("inf") or d > 100


def test_gradient_and_arena():
    g = make_mat("gradient")
    row = g.reflectance[10].astype(int)
    assert row[0] == BLACK and row[-1] == WHITE and (np.diff(row) >= 0).all()
    a = make_mat("arena")
    assert a.walls and a.track is None


def test_png_round_trip(tmp_path):
    mat = make_mat("vamplew")
    mat.to_png(tmp_path / "mat.png")
    back = load_mat(tmp_path / "mat.png", mat.width / 10, mat.height / 10)
    assert back.reflectance.shape == mat.reflectance.shape
    assert np.abs(back.reflectance.astype(int) - mat.reflectance.astype(int)).max() <= 1


def test_bad_mats_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown mat 'vampire'"):
        make_mat("vampire")
    with pytest.raises(ValueError, match="not found"):
        load_mat(tmp_path / "missing.png", 100, 100)
    (tmp_path / "notes.png").write_text("not an image")
    with pytest.raises(ValueError, match="not an image"):
        load_mat(tmp_path / "notes.png", 100, 100)
    make_mat("gradient").to_png(tmp_path / "g.png")
    for w, h in ((0, 10), (10, -5), (float("nan"), 10)):
        with pytest.raises(ValueError, match="positive"):
            load_mat(tmp_path / "g.png", w, h)
    with pytest.raises(ValueError, match="2-D"):
        Mat(np.zeros(5))


def test_a_vamplew_sheet_of_another_margin_copies_by_its_name_and_margin():
    import pickle

    from brickrl.sim.mats import SURFACE_MARGIN_MM, make_mat

    default = make_mat("vamplew")
    assert make_mat("vamplew", SURFACE_MARGIN_MM) is default and (default.width, default.height) == (1360, 1506)
    wide = make_mat("vamplew", 300)
    assert (wide.width, wide.height) == (1520, 1666)
    copy = pickle.loads(pickle.dumps(wide))
    assert copy is wide and len(pickle.dumps(wide)) < 200
    with pytest.raises(ValueError, match="margin is for the vamplew mat"):
        make_mat("arena", 100)
