"""A small seeded learning run of every core agent on the toy grid (``core.toy_tasks``).

Each agent trains on the 5 x 4 grid with walls; every 10 episodes a greedy test
episode is run, and the result reports when its steps first matched the shortest
path and how long its final greedy path is. It needs nothing but the core.
"""

from brickrl.core import EpsilonGreedy, Random, UntriedFirst, run_episode
from brickrl.core.toy_tasks import Grid

from .registry import AGENTS, make_agent

CONFIGS = {
    "q-learning": dict(alpha=0.3),
    "soq": dict(alpha=0.3),
    "sarsa": dict(alpha=0.3),
    "sarsa-lambda": dict(alpha=0.3, lam=0.8),
    "linear-sarsa": dict(alpha=0.15, lam=0.8, trace="replacing"),
}


class _OneHot:
    def __init__(self, task):
        self.task = task

    def reset(self, rng):
        return self.task.features(self.task.reset(rng))

    def step(self, action):
        state, reward, terminated = self.task.step(action)
        return self.task.features(state), reward, terminated


def run_toy_demo(seed=0, episodes=200):
    """Train each agent; return one dict per agent, in registry order."""
    grid = Grid()
    optimum = grid.shortest_path()
    results = []
    for name in AGENTS:
        rng = Random(seed)
        policy = UntriedFirst(0.3, 0.99) if name == "soq" else EpsilonGreedy(0.3, 0.98)
        agent = make_agent(name, grid.n_states, grid.n_actions, rng, gamma=0.95,
                           epsilon=policy, **CONFIGS[name])
        task = _OneHot(grid) if name == "linear-sarsa" else grid
        first = None
        for episode in range(1, episodes + 1):
            run_episode(task, agent, rng, 200)
            if episode % 10 == 0 and first is None:
                if run_episode(task, agent, rng, 200, greedy=True)["steps"] == optimum:
                    first = episode
        final = run_episode(task, agent, rng, 200, greedy=True)["steps"]
        results.append({"agent": name, "first_optimal_episode": first, "final_greedy_steps": final,
                        "shortest_path": optimum, "table_bytes": agent.table.nbytes()})
    return results
