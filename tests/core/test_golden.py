"""Golden values: a seeded run of every agent on Chain(4) pins what it learned, on
CPython and MicroPython alike (both use IEEE doubles and ``core.rng.Random``)."""

from agents import linear, tabular
from brickrl.core import Random, run_episode
from brickrl.core.toy_tasks import Chain
from support import OneHot, close

TABULAR = [
    [-2.74192640625, -2.345503125, -2.0586125, -1.760140625, -1.524, -0.96875, 0.0, 0.0],
    [-2.740487421875, -2.51621328125, -2.5267453125, -1.760140625, -1.524, -0.96875, 0.0, 0.0],
    [-3.358816372549, -2.807429986926, -2.238859446562, -1.94349781598, -1.618125211978, -0.96875, 0.0, 0.0],
    [-3.546656043826, -2.837529178057, -2.240150790463, -1.911543456174, -1.617370209656, -0.96875, 0.0, 0.0],
    [-2.3090703125, -1.736015625, -0.96875, 0.0],
]
SOQ_ACTIONS = [1, 1, 1, 255]
# Q-learning with untried-first exploration (the last tabular factory) at epsilon 0.9,
# where it parts from uniform exploration: its values and tried masks.
Q_UNTRIED = [-2.6975859375, -2.445854296875, -2.77379984375, -1.760140625, -1.617628125, -0.96875, 0.0, 0.0]
Q_UNTRIED_TRIED = [3, 3, 3, 0]
LINEAR = [
    [[-1.061094469856, -0.616982118838, -0.523723328104, -0.093125817319, -2.27817774708],
     [-1.311389455539, -0.626073994095, 0.418844072929, 0.029050769145, -1.463066844088]],
    [[-0.95579553852, -0.72158741169, -0.721346779362, -0.093125817319, -2.475107559854],
     [-1.23550111901, -0.533491141401, 0.355890406212, 0.029050769145, -1.357549321582]],
    [[-1.427731445613, -1.309062452103, -1.410011145447, -0.093125817319, -2.547427013414],
     [-1.573166894281, -0.548198507232, 0.557266647579, 0.029050769145, -1.548366556441]],
]


def _run(agent, task, rng):
    for _ in range(5):
        run_episode(task, agent, rng, 50)
    return agent


def test_tabular_agents_golden_values():
    for i, expected in enumerate(TABULAR):
        rng = Random(7)
        agent = _run(tabular(4, 2)[i](rng), Chain(4), rng)
        assert close(agent.table.values, expected, 1e-11), type(agent).__name__
    assert list(agent.table.actions) == SOQ_ACTIONS


def test_untried_first_q_learning_golden_values():
    rng = Random(7)
    agent = _run(tabular(4, 2, epsilon=0.9)[5](rng), Chain(4), rng)
    assert close(agent.table.values, Q_UNTRIED, 1e-11) and list(agent.table.tried) == Q_UNTRIED_TRIED
    rng = Random(7)
    uniform = _run(tabular(4, 2, epsilon=0.9)[0](rng), Chain(4), rng)
    assert not close(uniform.table.values, Q_UNTRIED, 1e-3)


def test_linear_sarsa_golden_weights():
    for i, expected in enumerate(LINEAR):
        rng = Random(7)
        agent = _run(linear(4, 2)[i](rng), OneHot(Chain(4)), rng)
        for w, e in zip(agent.table.weights, expected):
            assert close(w, e, 1e-11), (i, w)
