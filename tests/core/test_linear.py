from brickrl.core import LinearApproximator, Random, from_dict
from support import close, raises


def test_value_is_dot_product_plus_bias():
    a = LinearApproximator(2, 3)
    a.weights[1] = [2.0, -1.0, 0.5]
    assert a.value([1.0, 3.0], 1) == 2.0 - 3.0 + 0.5
    assert a.values([1.0, 3.0]) == [0.0, -0.5, 0.0]


def test_step_moves_along_the_gradient():
    a = LinearApproximator(2, 1)
    a.step([0.5, -1.0], 0, 0.2)
    assert close(a.weights[0], [0.1, -0.2, 0.2])


def test_small_random_initial_weights_are_seeded():
    a = LinearApproximator(3, 2, init_scale=0.1, rng=Random(1))
    b = LinearApproximator(3, 2, init_scale=0.1, rng=Random(1))
    assert a.weights == b.weights
    assert all(abs(w) <= 0.1 for ws in a.weights for w in ws)
    assert "rng" in raises(ValueError, LinearApproximator, 3, 2, 0.1)


def test_size_and_round_trip():
    a = LinearApproximator(2, 3, init_scale=0.5, rng=Random(2))
    assert a.nbytes() == 36
    assert from_dict(a.to_dict()).weights == a.weights
    data = a.to_dict()
    data["weights"][0] = [1.0]
    assert "weights" in raises(ValueError, from_dict, data)
