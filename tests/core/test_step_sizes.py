from brickrl.core import Constant, Decaying, InverseVisits, from_dict
from support import raises


def test_step_size_schedules():
    assert Constant(0.1)(7) == 0.1 and not Constant().counts
    assert [InverseVisits()(n) for n in (1, 2, 4)] == [1.0, 0.5, 0.25]
    d = Decaying(0.5, rate=1.0, minimum=0.1)
    assert [d(n) for n in (1, 2, 4, 100)] == [0.5, 0.25, 0.125, 0.1]


def test_bad_step_sizes_are_refused():
    assert "alpha" in raises(ValueError, Constant, 0.0)
    assert "alpha" in raises(ValueError, Constant, 1.5)
    assert "rate" in raises(ValueError, Decaying, 0.5, -1.0)


def test_round_trips():
    for s in (Constant(0.2), InverseVisits(), Decaying(0.4, 0.1, 0.01)):
        assert from_dict(s.to_dict()).to_dict() == s.to_dict()
