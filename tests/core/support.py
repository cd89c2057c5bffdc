"""Helpers for the core's tests, which run under CPython (pytest) and MicroPython
(``mp_run.py``), so they use plain asserts and no pytest features."""

from brickrl.core import run_episode


def raises(exc_type, fn, *args, **kwargs):
    """Call fn and return the message of the ``exc_type`` it must raise."""
    try:
        fn(*args, **kwargs)
    except exc_type as e:
        return str(e)
    raise AssertionError("{} did not raise {}".format(fn, exc_type.__name__))


def close(a, b, tol=1e-9):
    """Whether two numbers, or two equally long sequences of numbers, agree within tol."""
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    return abs(a - b) <= tol


class OneHot:
    """A toy task seen through its one-hot features, for linear agents."""

    def __init__(self, task):
        self.task = task
        self.n_states = task.n_states
        self.n_actions = task.n_actions

    def shortest_path(self):
        return self.task.shortest_path()

    def reset(self, rng):
        return self.task.features(self.task.reset(rng))

    def step(self, action):
        state, reward, terminated = self.task.step(action)
        return self.task.features(state), reward, terminated


def train(task, agent, rng, episodes, max_steps=200):
    for _ in range(episodes):
        run_episode(task, agent, rng, max_steps)
    return run_episode(task, agent, rng, max_steps, greedy=True)
