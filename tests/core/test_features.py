from brickrl.core import Calibration, Discretizer, StateIndex, TileCoder, from_dict
from support import close, raises


def test_discretizer_bins_and_clips():
    heading = Discretizer(-25, 25, 5)
    assert [heading.index(x) for x in (-25, -15.1, 0, 14.9, 25, 99, -99)] == [0, 0, 2, 3, 4, 4, 0]


def test_missing_reading_gets_its_own_bin():
    d = Discretizer(0, 100, 4, missing=True)
    assert d.size == 5 and d.index(None) == 4
    assert "None" in raises(ValueError, Discretizer(0, 100, 4).index, None)


def test_state_index_combines_readings():
    # The beacon task's shape: heading x distance (with "not seen").
    s = StateIndex([Discretizer(-25, 25, 10), Discretizer(0, 100, 10, missing=True)])
    assert s.n_states == 110
    assert s.index([-25, 0]) == 0 and s.index([25, None]) == 109
    seen = set(s.index([h, d]) for h in range(-25, 26) for d in list(range(0, 101)) + [None])
    assert seen == set(range(110))
    assert "readings" in raises(ValueError, s.index, [0])


def test_calibration_maps_light_and_dark_to_half():
    c = Calibration(light=80, dark=10)
    assert close([c.scale(80), c.scale(10), c.scale(45)], [0.5, -0.5, 0.0])
    assert c.scale(100) == 0.5 and Calibration(80, 10, clip=False).scale(115) == 1.0
    assert "differ" in raises(ValueError, Calibration, 40, 40)


def test_tile_coder_has_one_active_feature_per_tiling():
    t = TileCoder([-0.5, -0.5], [0.5, 0.5], tiles=4, tilings=3)
    assert t.n_features == 3 * 25
    for x in (-0.5, -0.1, 0.0, 0.33, 0.5):
        active = t.active([x, -x])
        assert len(active) == 3
        assert [i // 25 for i in active] == [0, 1, 2]
        assert sum(t.features([x, -x])) == 3.0


def test_tile_coder_generalises_locally():
    t = TileCoder([0.0], [1.0], tiles=10, tilings=8)
    shared = lambda a, b: len(set(t.active([a])) & set(t.active([b])))
    assert shared(0.5, 0.5) == 8
    assert 0 < shared(0.5, 0.55) < 8
    assert shared(0.1, 0.9) == 0


def test_feature_round_trips_and_bad_bounds():
    for f in (Discretizer(0, 1, 3, True), StateIndex([Discretizer(0, 1, 2)]),
              Calibration(70, 5), TileCoder([0, 0], [1, 2], 3, 2)):
        assert from_dict(f.to_dict()).to_dict() == f.to_dict()
    assert "low" in raises(ValueError, Discretizer, 5, 5, 2)
    assert "bins" in raises(ValueError, Discretizer, 0, 5, 0)
    assert "reading" in raises(ValueError, Discretizer(0, 1, 2).index, float("nan"))
