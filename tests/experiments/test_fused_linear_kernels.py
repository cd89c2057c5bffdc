"""The fused linear Sarsa's unrolled sums (``linear_kernels.kernels``) are
``LinearApproximator``'s, float for float, at every feature count the engines use and
around them."""

import random

import pytest

from brickrl.core.linear import LinearApproximator
from brickrl.experiments.engines.linear_kernels import kernels


@pytest.mark.parametrize("n", [1, 2, 3, 4, 9, 12])
def test_values_value_and_step_are_the_approximator_s(n):
    g = random.Random(n)
    for _ in range(50):
        approx = LinearApproximator(n, 3)
        approx.weights = [[g.uniform(-3, 3) for _ in range(n + 1)] for _ in range(3)]
        f = [g.choice([0.0, 1.0, g.uniform(-0.5, 0.5), 1e-300]) for _ in range(n)]
        values, value, step = kernels(n)
        assert values(*approx.weights, f) == approx.values(f)
        a, amount = g.randrange(3), g.uniform(-1, 1)
        assert value(approx.weights[a], f) == approx.value(f, a)
        mine = [list(w) for w in approx.weights]
        step(mine[a], f, amount)
        approx.step(f, a, amount)
        assert mine == approx.weights


def test_a_bad_feature_count_is_refused():
    for n in (0, -1, 2.0, "3"):
        with pytest.raises(ValueError):
            kernels(n)


@pytest.mark.parametrize("accumulating", [True, False])
def test_traced_step_decays_then_marks_the_taken_action(accumulating):
    """``core.linear_sarsa.traced_step``, the traces' rule the agent and the fused loops
    share: decay by gamma lambda, the taken action's trace adds (accumulating) or takes
    (replacing) its nonzero features and 1 for the bias, then every weight moves."""
    from brickrl.core.linear_sarsa import traced_step

    weights = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
    traces = [[0.5, 0.0, 1.0], [0.0, 2.0, 1.0]]
    traced_step(weights, traces, [0.25, 0.0], 0, 2.0, 0.5, accumulating)
    if accumulating:
        assert traces == [[0.5, 0.0, 1.5], [0.0, 1.0, 0.5]]
    else:
        assert traces == [[0.25, 0.0, 1.0], [0.0, 1.0, 0.5]]
    assert weights == [[2.0 * z for z in traces[0]], [1.0 + 2.0 * z for z in traces[1]]]
