import pytest

from brickrl.core import Random
from brickrl.experiments.registry import AGENTS, make_agent


def test_every_agent_name_builds_its_agent():
    for name, (cls, _) in AGENTS.items():
        agent = make_agent(name, 10, 3, Random(0), alpha=0.2)
        assert type(agent) is cls and agent.step_size.alpha == 0.2


def test_unknown_names_suggest_the_closest():
    with pytest.raises(ValueError, match="did you mean 'sarsa-lambda'"):
        make_agent("sarsa-lamda", 10, 3, Random(0))
    with pytest.raises(ValueError, match="did you mean 'epsilon'"):
        make_agent("soq", 10, 3, Random(0), epsilo=0.1)


def test_numpy_integers_are_accepted_as_sizes_and_indices():
    np = pytest.importorskip("numpy")
    agent = make_agent("q-learning", np.int64(5), np.int32(2), Random(0))
    assert type(agent.n_states) is int
    agent.learn(np.int64(1), np.int64(0), 1.0, np.int64(2), np.int64(1), False)
    assert agent.act(np.int64(1)) in (0, 1)
