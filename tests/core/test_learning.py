"""Learning tests: on a corridor and on a small grid with walls, every agent's greedy
policy becomes a shortest path within a stated budget of training episodes.

"Becomes" means a greedy test episode, run every 10 training episodes as in the
papers' test mode, takes the shortest path. Every agent uses gamma 0.95 and epsilon
0.3 decaying by 2% per training episode (1% for SOQ, whose exploration must also
re-test replaced actions); step sizes are in ``CONFIGS``: accumulating traces need a
smaller one (they grow past 1 when a wall is bumped repeatedly), and so do the linear
agents, whose per-action bias doubles the effective step on one-hot features.
"""

from brickrl.core import (
    SOQ,
    EpsilonGreedy,
    LinearSarsa,
    QLearning,
    Random,
    Sarsa,
    SarsaLambda,
    UntriedFirst,
    run_episode,
)
from brickrl.core.toy_tasks import Chain, Grid
from support import OneHot

SEEDS = (0, 1, 2)
BUDGET = 200


def _configs(n, m):
    e = lambda: EpsilonGreedy(0.3, 0.98)
    return [
        (False, lambda rng: QLearning(n, m, 0.3, 0.95, e(), rng)),
        (False, lambda rng: Sarsa(n, m, 0.3, 0.95, e(), rng)),
        (False, lambda rng: SarsaLambda(n, m, 0.3, 0.95, e(), rng, lam=0.8, trace="replacing")),
        (False, lambda rng: SarsaLambda(n, m, 0.2, 0.95, e(), rng, lam=0.8, trace="accumulating")),
        (False, lambda rng: SOQ(n, m, 0.3, 0.95, UntriedFirst(0.3, 0.99), rng)),
        (True, lambda rng: LinearSarsa(n, m, 0.15, 0.95, e(), rng)),
        (True, lambda rng: LinearSarsa(n, m, 0.15, 0.95, e(), rng, lam=0.8, trace="accumulating")),
        (True, lambda rng: LinearSarsa(n, m, 0.15, 0.95, e(), rng, lam=0.8, trace="replacing")),
    ]


def episodes_to_optimal(make, task, seed):
    """Training episodes until the greedy policy is a shortest path, or None."""
    optimum = task.shortest_path()
    rng = Random(seed)
    agent = make(rng)
    for episode in range(1, BUDGET + 1):
        run_episode(task, agent, rng, 200)
        if episode % 10 == 0 and run_episode(task, agent, rng, 200, greedy=True)["steps"] == optimum:
            return episode
    return None


def _check(task):
    for linear, make in _configs(task.n_states, task.n_actions):
        view = OneHot(task) if linear else task
        for seed in SEEDS:
            assert episodes_to_optimal(make, view, seed) is not None, "{} seed {}: not optimal in {} episodes".format(
                make(Random(0)).to_dict()["params"], seed, BUDGET)


def test_every_agent_learns_the_corridor():
    _check(Chain(8))


def test_every_agent_learns_the_grid():
    _check(Grid())
