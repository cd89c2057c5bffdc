"""The fused loops play the same episodes, bit for bit, as ``core.run_episode``."""

import math

import pytest
from exact import same

from brickrl.core.policies import EpsilonGreedy
from brickrl.experiments.engines.fused import fused_loop
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.config import RunConfig

CASES = [
    ("line-follow", "linear-sarsa", {}, {"max_steps": 700}),
    ("line-follow", "linear-sarsa", {"epsilon": 0.3, "alpha": 0.3, "init_scale": 0.1}, {"max_steps": 500}),
    ("line-follow", "linear-sarsa", {"lam": 0.7}, {"max_steps": 400}),
    ("line-follow", "linear-sarsa", {"lam": 0.8, "trace": "replacing", "init_scale": 0.01}, {"max_steps": 400}),
    ("line-follow", "linear-sarsa", {"lam": 0.9, "trace": "replacing"},
     {"features": "tiles", "tiles": 3, "tilings": 2, "max_steps": 300}),
    ("line-follow", "linear-sarsa", {}, {"features": "tiles", "max_steps": 300, "robot": "rcx"}),
    ("line-follow", "linear-sarsa", {}, {"max_steps": 500, "period_ms": 45}),
    ("beacon", "soq", {}, {}),
    ("beacon", "soq", {"epsilon": 0.5, "explore": "random", "challenger": "target"}, {}),
    ("beacon", "q-learning", {}, {"max_steps": 150}),
    ("beacon", "q-learning", {"epsilon": 0.4, "alpha": 0.5}, {"period_ms": 70}),
]


def _run(task, agent, params, task_params, seed, fused):
    run = Run(RunConfig(task=task, agent=agent, seed=seed, params=params, task_params=task_params))
    assert (run.engine.fused is not None) or not fused  # the case is one a fused loop covers
    if not fused:
        run.engine.fused = None
    return run


def _state(run):
    world = run.task.world
    return (world.x, world.y, world.theta, list(world.angles), world.time_ms, world.powers, world.dps,
            run.agent.updates, run.agent.episodes, run.agent.epsilon, run.rng.getstate(), run.task.info(),
            getattr(run.agent, "traces", None))


@pytest.mark.parametrize("task, agent, params, task_params", CASES)
@pytest.mark.parametrize("seed", [0, 7])
def test_fused_episodes_are_run_episode_bit_for_bit(task, agent, params, task_params, seed):
    fused = _run(task, agent, params, task_params, seed, True)
    plain = _run(task, agent, params, task_params, seed, False)
    for episode in range(4):
        for mode in ("train", "test"):
            record = episode == 2  # a recorded episode in between: the layered loop, same stream
            row_f, _ = fused.episode(episode, mode, record)
            row_p, _ = plain.episode(episode, mode, record)
            assert same(row_f, row_p), (episode, mode)
            assert same(_state(fused), _state(plain)), (episode, mode)
    assert fused.agent.to_dict() == plain.agent.to_dict()


def test_fused_with_a_user_reward_and_a_decaying_policy():
    calls = ([], [])

    def reward_of(log):
        def reward(obs, action, next_obs):
            log.append((list(obs), action, list(next_obs)))
            return next_obs[0] - next_obs[1] + (0.5 if action == 1 else 0.0)
        return reward

    runs = []
    for fused, log in zip((True, False), calls):
        run = _run("line-follow", "linear-sarsa", {}, {"max_steps": 300}, 3, fused)
        run.task.task.reward = reward_of(log)
        run.agent.policy = EpsilonGreedy(0.4, decay=0.7)
        runs.append(run)
    for episode in range(3):
        rows = [run.episode(episode, "train")[0] for run in runs]
        assert same(rows[0], rows[1])
    assert runs[0].agent.to_dict() == runs[1].agent.to_dict()
    assert same(_state(runs[0]), _state(runs[1]))
    assert calls[0] == calls[1] and len(calls[0]) > 300


def test_a_failing_reward_fails_the_same_way():
    def reward(obs, action, next_obs):
        return "one"

    for fused in (True, False):
        run = _run("line-follow", "linear-sarsa", {}, {"max_steps": 50}, 1, fused)
        run.task.task.reward = reward
        with pytest.raises(ValueError, match="reward"):
            run.episode(0, "train")
        assert run.agent.greedy is False


def test_uncovered_cases_take_the_layered_loop():
    assert _run("line-follow", "linear-sarsa", {}, {"timing": "ev3dev"}, 0, False).engine.fused is None
    assert _run("beacon", "soq", {}, {"timing": "pybricks"}, 0, False).engine.fused is None
    assert _run("line-follow", "heuristic", {}, {}, 0, False).engine.fused is None
    assert _run("line-follow", "sarsa", {}, {}, 0, False).engine.fused is None


@pytest.mark.parametrize("features", ["raw", "tiles"])
def test_diverging_weights_stay_exact(features):
    """Weights that overflow to inf and NaN: the loop hands over to the agent's own code."""
    runs = []
    for fused in (True, False):
        run = _run("line-follow", "linear-sarsa", {"alpha": 1.0, "gamma": 1.0, "lam": 0.9},
                   {"features": features, "max_steps": 200}, 2, fused)
        run.task.task.reward = lambda obs, action, next_obs: 1e300
        runs.append(run)
    for episode in range(2):
        rows = [run.episode(episode, "train")[0] for run in runs]
        assert same(rows[0], rows[1])
        assert same(runs[0].agent.to_dict(), runs[1].agent.to_dict())
    weights = [w for row in runs[0].agent.table.weights for w in row]
    assert any(not math.isfinite(w) for w in weights)


def test_the_loop_is_chosen_again_each_episode():
    """An agent whose policy changes after the run is built is not played by a loop
    that inlines epsilon-greedy."""
    from brickrl.core.policies import UntriedFirst

    runs = []
    for fused in (True, False):
        run = _run("line-follow", "linear-sarsa", {}, {"max_steps": 200}, 4, fused)
        run.agent.policy = type("Other", (UntriedFirst,), {"select": lambda self, values, eps, rng: 1})(0.1)
        runs.append(run)
    rows = [run.episode(0, "train")[0] for run in runs]
    assert same(rows[0], rows[1])
    assert same(_state(runs[0]), _state(runs[1]))


def test_the_generator_on_whole_words_is_random_s_stream():
    """``words.word``, ``below`` and ``epsilon_greedy`` step ``core.rng.Random``'s state
    exactly as ``random``, ``randrange``, ``policies.greedy`` and ``EpsilonGreedy.select``
    do, rejections included (ranges above 2**31 reject about half their draws)."""
    from brickrl.core import Random
    from brickrl.core.policies import EpsilonGreedy, greedy
    from brickrl.experiments.engines.words import below, epsilon_greedy, word

    values_cases = ([1.0, 1.0, 0.5], [0.0] * 8, [2.0, 3.0, 3.0, 1.0, 3.0], [float("nan"), 1.0], [0.5],
                    [1.0, float("nan"), 2.0], [3.0, 1.0, 2.0])
    for seed in range(60):
        rng = Random(seed)
        g = rng.getstate()
        for n in (1, 2, 3, 7, 8, 100, 2 ** 14, 2 ** 14 + 1, 2 ** 31 + 1, 2 ** 32 - 1):
            r, *g = word(*g)
            assert r / 4294967296.0 == rng.random() and g == rng.getstate()
            pick, *g = below(n, *g)
            assert pick == rng.randrange(n) and g == rng.getstate()
        for values in values_cases:
            pick, *g = epsilon_greedy(values, 0, *g)
            assert pick == greedy(values, rng) and g == rng.getstate()
        for eps in (0.0, 0.3, 1.0):
            for values in values_cases:
                pick, *g = epsilon_greedy(values, eps * 4294967296.0, *g)
                assert pick == EpsilonGreedy(eps).select(values, eps, rng) and g == rng.getstate()


BEACON_WORLDS = [
    ("near quirk off, sticking IR", {"near_quirk_cm": 0.0, "stick_after_ms": 1500.0}, {}),
    ("noisier IR, narrow view", {"distance_noise": 6.0, "heading_noise": 3.0, "fov_deg": 30.0}, {}),
    ("radius skid", {}, {"radius_skid": True}),
    ("no slip", {}, {"slip": 0.0}),
]


@pytest.mark.parametrize("name, infrared, world", BEACON_WORLDS, ids=[w[0] for w in BEACON_WORLDS])
@pytest.mark.parametrize("agent", ["soq", "q-learning"])
def test_fused_beacon_in_other_worlds(name, infrared, world, agent):
    """The beacon loop's other branches (sticking and quirk-free IR, misses, radius skid,
    no slip), over enough episodes that the tables fill: the layered loop's episodes."""
    import dataclasses

    from brickrl.sim.sensors import InfraredModel

    runs = []
    for fused in (True, False):
        run = _run("beacon", agent, {"epsilon": 0.2}, {"max_steps": 120}, 5, fused)
        w = run.task.world
        w.infrared = InfraredModel(**infrared)
        w.radius_skid = world.get("radius_skid", False)
        if "slip" in world:
            w.robot = dataclasses.replace(w.robot, slip=world["slip"])
        assert fused_loop(run.view, run.agent) is not None  # a case the loop covers
        runs.append(run)
    for episode in range(25):
        for mode in ("train",) + (("test",) if episode % 5 == 4 else ()):
            rows = [run.episode(episode, mode)[0] for run in runs]
            assert same(rows[0], rows[1]), (episode, mode)
            assert same(_state(runs[0]), _state(runs[1])), (episode, mode)
    assert runs[0].agent.to_dict() == runs[1].agent.to_dict()
