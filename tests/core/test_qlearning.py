"""Q-learning's exploration variants: uniform (the default) and untried-first (SOQ paper, II.A)."""

from brickrl.core import EpsilonGreedy, QLearning, QTable, Random, UntriedFirst, from_dict
from support import raises


def test_untried_first_tries_every_action_of_a_state_before_repeating_one():
    agent = QLearning(3, 5, alpha=0.5, epsilon=1.0, explore="untried", rng=Random(1))
    assert isinstance(agent.policy, UntriedFirst) and agent.table.track_tried
    taken = []
    for _ in range(5):
        a = agent.act(0)
        taken.append(a)
        agent.learn(0, a, -1.0, 1, None, False)
    assert sorted(taken) == [0, 1, 2, 3, 4] and agent.table.untried(0) == []
    agent.greedy = True
    agent.table.set(2, 3, 5.0)
    assert agent.act(2) == 3


def test_uniform_q_learning_keeps_no_mask_and_its_old_dicts_load():
    agent = QLearning(3, 2, epsilon=0.3, rng=Random(2))
    assert not agent.table.track_tried and type(agent.policy) is EpsilonGreedy
    data = agent.to_dict()
    assert "explore" not in data["params"]  # as saved before the option existed
    assert from_dict(data).explore == "random"
    untried = QLearning(3, 2, epsilon=0.3, explore="untried", rng=Random(2))
    untried.learn(1, 1, 0.5, 2, None, False)
    back = from_dict(untried.to_dict())
    assert back.explore == "untried" and list(back.table.tried) == list(untried.table.tried)
    assert back.to_dict() == untried.to_dict()


def test_bad_exploration_settings_are_refused():
    assert "explore" in raises(ValueError, QLearning, 3, 2, explore="softmax")
    assert "track_tried" in raises(ValueError, QLearning, 3, 2, explore="untried", table=QTable(3, 2))
    assert "UntriedFirst" in raises(ValueError, QLearning, 3, 2, epsilon=EpsilonGreedy(0.1),
                                    explore="untried")
