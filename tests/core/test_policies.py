from brickrl.core import BestActionTable, EpsilonGreedy, Greedy, QTable, Random, UntriedFirst, from_dict
from brickrl.core.policies import greedy
from support import raises


def test_greedy_breaks_ties_at_random():
    rng = Random(0)
    picks = [greedy([1.0, 3.0, 3.0, 0.0], rng) for _ in range(200)]
    assert set(picks) == {1, 2}
    assert greedy([0.0, 5.0, 1.0], rng) == 1


def test_epsilon_greedy_explores_at_its_rate():
    rng = Random(1)
    policy = EpsilonGreedy(0.2)
    picks = [policy.select([0.0, 1.0, 0.0, 0.0], 0.2, rng) for _ in range(4000)]
    off = sum(1 for a in picks if a != 1) / len(picks)
    assert 0.12 < off < 0.18  # 0.2 * 3/4


def test_epsilon_schedule_decays_to_its_floor():
    policy = EpsilonGreedy(0.5, decay=0.5, minimum=0.1)
    assert [policy.epsilon_at(k) for k in range(4)] == [0.5, 0.25, 0.125, 0.1]
    assert Greedy().epsilon_at(10) == 0.0


def test_untried_first_prefers_untried_actions():
    rng = Random(2)
    policy = UntriedFirst(1.0)
    table = BestActionTable(2, 4)
    table.set_best(0, 0, 1.0)
    table.mark_tried(0, 0)
    table.mark_tried(0, 1)
    assert all(policy.select_best(table, 0, 1.0, rng) in (2, 3) for _ in range(50))
    assert policy.select_best(table, 0, 0.0, rng) == 0
    table.mark_tried(1, 0)
    assert set(policy.select_best(table, 1, 0.0, rng) for _ in range(50)) == {1, 2, 3}
    for a in (2, 3):
        table.mark_tried(0, a)
    assert set(policy.select_best(table, 0, 1.0, rng) for _ in range(100)) == {0, 1, 2, 3}


def test_untried_first_on_a_qtable_explores_untried_actions_and_exploits_the_row():
    rng = Random(4)
    policy = UntriedFirst(1.0)
    table = QTable(2, 4, track_tried=True)
    table.set(0, 1, 2.0)
    table.mark_tried(0, 0)
    table.mark_tried(0, 1)
    assert set(policy.select_row(table, 0, 1.0, rng) for _ in range(60)) == {2, 3}
    assert policy.select_row(table, 0, 0.0, rng) == 1
    for a in (2, 3):
        table.mark_tried(0, a)
    assert set(policy.select_row(table, 0, 1.0, rng) for _ in range(100)) == {0, 1, 2, 3}
    # Without a mask it draws exactly as epsilon-greedy does.
    bare = QTable(2, 4)
    bare.set(1, 3, 1.0)
    r1, r2 = Random(9), Random(9)
    picks = [policy.select_row(bare, 1, 0.5, r1) for _ in range(40)]
    assert picks == [EpsilonGreedy.select(policy, bare.row(1), 0.5, r2) for _ in range(40)]


def test_bad_rates_are_refused_and_round_trips():
    assert "epsilon" in raises(ValueError, EpsilonGreedy, 1.5)
    assert "decay" in raises(ValueError, EpsilonGreedy, 0.1, -0.1)
    assert "epsilon" in raises(ValueError, EpsilonGreedy, float("nan"))
    for p in (EpsilonGreedy(0.3, 0.9, 0.05), Greedy(), UntriedFirst(0.1)):
        q = from_dict(p.to_dict())
        assert type(q) is type(p) and q.to_dict() == p.to_dict()
