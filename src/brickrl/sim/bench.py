"""Simulator speed against a reference, measured in one run (``brickrl bench``).

The figures: line-follow steps/s with linear Sarsa learning, beacon steps/s with SOQ
learning (both through the trainer's own loop, ``core.run_episode``, no Gymnasium
wrappers), and Gymnasium ``CartPole-v1`` steps/s with a random policy as the
reference. Machines here are shared and noisy, so compare the ratios, which are
measured moments apart, not the absolute numbers across runs.
"""

import time

import gymnasium as gym

from brickrl.core import SOQ, LinearSarsa, Random, run_episode

from .beacon import BeaconSim
from .line_follow import LineFollowSim


def _rate(run, steps):
    done = 0
    start = time.perf_counter()
    while done < steps:
        done += run()
    return done / (time.perf_counter() - start)


def measure(steps=30000):
    """A dict of steps/s for each workload and the ratios to CartPole."""
    rng = Random(1)
    line = LineFollowSim(seed=1)
    sarsa = LinearSarsa(2, 3, alpha=0.1, gamma=0.9, epsilon=0.05, rng=rng)
    beacon = BeaconSim(seed=1)
    soq = SOQ(beacon.n_states, beacon.n_actions, alpha=0.1, gamma=0.9, epsilon=0.1, rng=rng)
    cartpole = gym.make("CartPole-v1")
    cartpole.reset(seed=1)
    cartpole.action_space.seed(1)

    def cartpole_episode():
        n = 0
        cartpole.reset()
        while True:
            n += 1
            _, _, terminated, truncated, _ = cartpole.step(cartpole.action_space.sample())
            if terminated or truncated:
                return n

    figures = {
        "cartpole_random_steps_per_s": _rate(cartpole_episode, steps),
        "line_follow_linear_sarsa_steps_per_s": _rate(lambda: run_episode(line, sarsa, rng, 3000)["steps"], steps),
        "beacon_soq_steps_per_s": _rate(lambda: run_episode(beacon, soq, rng, 500)["steps"], steps),
    }
    ref = figures["cartpole_random_steps_per_s"]
    figures["line_follow_vs_cartpole"] = figures["line_follow_linear_sarsa_steps_per_s"] / ref
    figures["beacon_vs_cartpole"] = figures["beacon_soq_steps_per_s"] / ref
    figures["steps"] = steps
    return figures
