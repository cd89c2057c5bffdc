"""Helpers for the core's tests, which run under CPython (pytest) and MicroPython
(``mp_run.py``), so they use plain asserts and no pytest features."""

from brickrl.core import run_episode
from brickrl.core.compat import dumps, json


def raises(exc_type, fn, *args, **kwargs):
    """Call fn and return the message of the ``exc_type`` it must raise."""
    try:
        fn(*args, **kwargs)
    except exc_type as e:
        return str(e)
    raise AssertionError("{} did not raise {}".format(fn, exc_type.__name__))


def through_json(value):
    """``value`` after JSON text and back, the way a PC keeps an agent's dict.

    MicroPython prints floats to about 16 digits and its parser is not correctly
    rounded (the v1.11 core misreads about 1 in 10 of CPython's shortest reprs), so
    there a float comes back within a few ulps, not exactly: the structure is checked
    after the trip and each float is then carried over exactly, as the brick itself
    keeps exact values only in the binary store, never in JSON.
    """
    return _carry(json.loads(dumps(value)), value)


def _carry(back, value):
    if isinstance(value, float):
        near = abs(back - value) <= 1e-12 * max(1.0, abs(value))
        assert isinstance(back, (int, float)) and near, (back, value)
        return value
    if isinstance(value, (list, tuple)):
        assert isinstance(back, list) and len(back) == len(value), (back, value)
        return [_carry(b, v) for b, v in zip(back, value)]
    if isinstance(value, dict):
        by_text = dict((str(k), v) for k, v in value.items())  # JSON keys are text
        assert isinstance(back, dict) and sorted(back) == sorted(by_text), (back, value)
        return dict((k, _carry(b, by_text[k])) for k, b in back.items())
    assert back == value, (back, value)
    return back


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
