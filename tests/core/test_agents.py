"""What every agent promises: the interface, test mode, bad input, save and resume."""

from agents import every, linear, tabular
from brickrl.core import SOQ, LinearSarsa, QLearning, Random, Sarsa, SarsaLambda, from_dict, run_episode
from brickrl.core.compat import json
from brickrl.core.toy_tasks import Chain, Grid
from support import OneHot, raises, through_json


def _task(obs_fn, task):
    return task if obs_fn(0) == 0 else OneHot(task)


def test_act_returns_a_valid_action_and_greedy_mode_changes_nothing():
    for make, obs in every(4, 2):
        agent = make(Random(1))
        task = _task(obs, Chain(4))
        run_episode(task, agent, Random(2), 30)
        before = json.dumps(agent.to_dict())
        assert agent.act(obs(1)) in (0, 1)
        result = run_episode(task, agent, Random(2), 30, greedy=True)
        assert result["steps"] >= 1
        assert json.dumps(agent.to_dict()) == before, type(agent).__name__


def test_test_episodes_do_not_advance_the_exploration_schedule():
    agent = QLearning(4, 2, epsilon=0.5, rng=Random(0))
    agent.greedy = True
    agent.reset_episode()
    assert agent.episodes == 0
    agent.greedy = False
    agent.reset_episode()
    assert agent.episodes == 1


def test_same_seed_same_result():
    for make, obs in every(20, 4):
        results = []
        for _ in range(2):
            rng = Random(11)
            agent = make(rng)
            task = _task(obs, Grid())
            steps = [run_episode(task, agent, rng, 100)["steps"] for _ in range(5)]
            results.append((steps, json.dumps(agent.to_dict())))
        assert results[0] == results[1]


def test_round_trip_through_json_for_every_agent():
    for make, obs in every(4, 2):
        rng = Random(3)
        agent = make(rng)
        run_episode(_task(obs, Chain(4)), agent, rng, 30)
        data = through_json(agent.to_dict())
        copy = from_dict(data, Random(3))
        assert type(copy) is type(agent)
        assert copy.to_dict() == agent.to_dict()


def test_resume_continues_exactly_where_training_stopped():
    # A restart between episodes (agent dict + generator state) changes nothing.
    for make, obs in every(20, 4):
        task = _task(obs, Grid())
        rng = Random(5)
        straight = make(rng)
        for _ in range(6):
            run_episode(task, straight, rng, 60)
        rng = Random(5)
        first = make(rng)
        for _ in range(3):
            run_episode(task, first, rng, 60)
        loaded = through_json({"agent": first.to_dict(), "rng": rng.getstate()})
        rng2 = Random(0)
        rng2.setstate(loaded["rng"])
        resumed = from_dict(loaded["agent"], rng2)
        for _ in range(3):
            run_episode(task, resumed, rng2, 60)
        assert resumed.to_dict() == straight.to_dict(), type(straight).__name__


def test_bad_hyperparameters_name_the_parameter():
    cases = [
        ("alpha", dict(alpha=0.0)), ("alpha", dict(alpha=1.5)), ("gamma", dict(gamma=-0.1)),
        ("gamma", dict(gamma=1.01)), ("epsilon", dict(epsilon=2.0)),
        ("epsilon", dict(epsilon=float("nan"))), ("alpha", dict(alpha=float("inf"))),
    ]
    for name, kw in cases:
        for cls in (QLearning, Sarsa, SarsaLambda, SOQ):
            message = raises(ValueError, cls, 4, 2, **kw)
            assert name in message and "got" in message, message
        assert name in raises(ValueError, LinearSarsa, 4, 2, **kw)
    assert "lam" in raises(ValueError, SarsaLambda, 4, 2, lam=1.5)
    assert "lam" in raises(ValueError, LinearSarsa, 4, 2, lam=-0.5)
    assert "trace" in raises(ValueError, SarsaLambda, 4, 2, trace="dutch")
    assert "explore" in raises(ValueError, SOQ, 4, 2, explore="never")
    assert "table" in raises(ValueError, QLearning, 4, 2, table=QLearning(3, 2).table)


def test_bad_transitions_are_refused_and_change_nothing():
    for make, obs in every(4, 2):
        agent = make(Random(4))
        run_episode(_task(obs, Chain(4)), agent, Random(4), 20)
        before = json.dumps(agent.to_dict())
        good = (obs(0), 1, -1.0, obs(1), 0, False)
        for position, bad, name in [
            (2, float("nan"), "reward"), (2, float("inf"), "reward"), (2, "1", "reward"),
            (1, 2, "action"), (1, -1, "action"), (4, 5, "next_action"),
        ]:
            args = list(good)
            args[position] = bad
            assert name in raises(ValueError, agent.learn, *args)
        wrong = 9 if obs(0) == 0 else [0.0, 1.0]
        assert "obs" in raises(ValueError, agent.learn, wrong, *good[1:])
        assert "obs" in raises(ValueError, agent.act, wrong)
        assert json.dumps(agent.to_dict()) == before, type(agent).__name__


def test_terminal_transitions_need_no_next_step():
    for make, obs in every(4, 2):
        agent = make(Random(6))
        agent.learn(obs(2), 1, 1.0, None, None, True)
        assert agent.updates == 1


def test_from_dict_refuses_a_dict_of_another_agent():
    data = QLearning(4, 2).to_dict()
    data["type"] = "Sarsa"
    data["table"]["type"] = "BestActionTable"
    assert "BestActionTable" in raises(ValueError, from_dict, data)
    assert "unknown" in raises(ValueError, from_dict, {"type": "os.system"})


def test_factories_cover_every_exported_agent():
    names = set(type(make(Random(0))).__name__ for make in tabular(3, 2) + linear(3, 2))
    assert names == {"QLearning", "Sarsa", "SarsaLambda", "SOQ", "LinearSarsa"}


def test_malformed_dicts_raise_value_error():
    data = SOQ(4, 2).to_dict()
    del data["table"]["tried"]
    assert "tried" in raises(ValueError, from_dict, data)
    data = SOQ(4, 2).to_dict()
    data["params"]["colour"] = "red"
    assert "malformed" in raises(ValueError, from_dict, data)
    data = QLearning(4, 2).to_dict()
    data["table"]["values"] = None
    assert "malformed" in raises(ValueError, from_dict, data)
