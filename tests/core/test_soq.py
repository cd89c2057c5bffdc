"""The SOQ update and exploration rules, one case each (DESIGN.md's reading)."""

from brickrl.core import SOQ, Random, UntriedFirst
from support import close


def _agent(**kw):
    args = dict(alpha=0.5, gamma=0.9, epsilon=0.0, rng=Random(0))
    args.update(kw)
    return SOQ(3, 4, **args)


def test_first_update_stores_the_action_even_below_the_initial_value():
    agent = _agent()
    agent.learn(0, 2, -1.0, 1, None, False)
    assert agent.table.best_action(0) == 2 and close(agent.table.value(0), -0.5)


def test_best_action_takes_a_q_learning_step():
    agent = _agent()
    agent.table.set_best(1, 3, 2.0)
    agent.table.set_best(0, 1, 1.0)
    agent.learn(0, 1, 0.5, 1, None, False)
    assert close(agent.table.value(0), 1.0 + 0.5 * (0.5 + 0.9 * 2.0 - 1.0))


def test_a_challenger_starts_from_initial_and_replaces_only_if_larger():
    agent = _agent()
    agent.table.set_best(0, 1, 1.0)
    agent.learn(0, 2, 1.0, 1, None, True)  # 0 + 0.5 * (1 - 0) = 0.5 < 1.0
    assert agent.table.best_action(0) == 1 and agent.table.value(0) == 1.0
    agent.learn(0, 3, 4.0, 1, None, True)  # 0.5 * 4 = 2.0 > 1.0
    assert agent.table.best_action(0) == 3 and agent.table.value(0) == 2.0


def test_target_variant_uses_the_full_target():
    agent = _agent(challenger="target")
    agent.table.set_best(0, 1, 1.0)
    agent.learn(0, 2, 1.5, 1, None, True)
    assert agent.table.best_action(0) == 2 and agent.table.value(0) == 1.5


def test_exploration_tries_untried_actions_first():
    agent = _agent(epsilon=1.0)
    tried = []
    for _ in range(4):
        a = agent.act(0)
        tried.append(a)
        agent.learn(0, a, -1.0, 1, None, True)
    assert sorted(tried) == [0, 1, 2, 3]


def test_random_variant_keeps_no_mask():
    agent = _agent(explore="random")
    assert not agent.table.track_tried and agent.table.nbytes() == 15


def test_greedy_uses_the_stored_best():
    agent = _agent(epsilon=UntriedFirst(1.0))
    agent.table.set_best(0, 3, 1.0)
    agent.greedy = True
    assert all(agent.act(0) == 3 for _ in range(20))


def test_one_step_challengers_displace_converged_negative_values():
    # Why test_learning gives SOQ more exploration: with a -1 step cost, a challenger's
    # one-step estimate (from initial 0) beats a best value that has converged lower.
    agent = _agent()
    agent.table.set_best(0, 0, -5.0)
    agent.learn(0, 1, -1.0, 1, None, False)  # target -1 + 0.9 * 0 = -1; estimate -0.5
    assert agent.table.best_action(0) == 1
