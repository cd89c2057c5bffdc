import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import brickrl.sim  # noqa: F401  (registers the environments)
from brickrl.core import LinearSarsa, QLearning, Random

IDS = ("brickrl/LineFollow-v0", "brickrl/BeaconSeek-v0")


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", IDS)
def test_seeded_rollout_repeats(env_id):
    def rollout():
        env = gym.make(env_id)
        obs, _ = env.reset(seed=123)
        env.action_space.seed(123)
        out = [np.asarray(obs).tolist()]
        for _ in range(200):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            out.append((np.asarray(obs).tolist(), r, term, info["x"]))
            if term or trunc:
                obs, _ = env.reset()
        return out

    assert rollout() == rollout()


def test_time_limit_comes_from_the_wrapper():
    env = gym.make("brickrl/BeaconSeek-v0", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        *_, truncated, _ = env.step(1)
    assert truncated


def _train(env, agent, episodes, obs_fn):
    """A plain Gymnasium loop, as any Gymnasium agent would drive the env."""
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        agent.reset_episode()
        action = agent.act(obs_fn(obs))
        while True:
            nxt, reward, term, trunc, info = env.step(action)
            nxt_action = None if term else agent.act(obs_fn(nxt))
            agent.learn(obs_fn(obs), action, reward, obs_fn(nxt), nxt_action, term)
            if term or trunc:
                break
            obs, action = nxt, nxt_action
    return info


def test_an_agent_learns_the_line_through_the_gymnasium_api():
    env = gym.make("brickrl/LineFollow-v0", max_episode_steps=4000)
    agent = LinearSarsa(2, 3, alpha=0.1, gamma=0.9, epsilon=0.05, init_scale=0.01, rng=Random(0))
    laps = [_train(env, agent, 1, lambda o: o.tolist())["lap"] for _ in range(12)]
    assert any(laps[-4:])


def test_an_agent_learns_to_find_the_beacon_through_the_gymnasium_api():
    env = gym.make("brickrl/BeaconSeek-v0", heading_bins=7, distance_bins=4)
    agent = QLearning(env.observation_space.n, 8, alpha=0.3, gamma=0.95, epsilon=0.1, rng=Random(0))
    early = [_train(env, agent, 1, int)["arrived"] for _ in range(50)]
    late = [_train(env, agent, 1, int)["arrived"] for _ in range(50)]
    assert sum(late) > sum(early)
