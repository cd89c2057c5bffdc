"""Observations as an agent sees them, rebuilt on the brick from a JSON spec.

The PC's ``experiments.tasks.view`` decides how a task's observation reaches an
agent (a state index, tile features, raw readings, a one-hot state); ``export``
writes that decision as a spec and the brick rebuilds it here from core objects,
so the table learned in simulation means the same on the robot. Python 3.5 syntax.
"""

from ..core.features import StateIndex, TileCoder

KINDS = ("identity", "one-hot", "index", "tiles", "raw")


def encoder(spec):
    """The callable obs -> agent input of a spec ``{"kind": ..., ...}``."""
    kind = spec.get("kind")
    if kind == "identity":
        return lambda s: s
    if kind == "raw":
        return list
    if kind == "index":
        return StateIndex.from_dict(spec["index"]).index
    if kind == "tiles":
        return TileCoder.from_dict(spec["coder"]).features
    if kind == "one-hot":
        n = spec["size"]

        def one_hot(s):
            x = [0.0] * n
            x[s] = 1.0
            return x

        return one_hot
    raise ValueError("encoding kind must be one of {}, got {!r}".format(", ".join(KINDS), kind))


class EncodedTask:
    """A task whose observations pass through ``encode``; ``raw_obs`` keeps the last one."""

    def __init__(self, task, encode):
        self.task = task
        self.encode = encode
        self.raw_obs = None

    def reset(self, rng):
        self.raw_obs = self.task.reset(rng)
        return self.encode(self.raw_obs)

    def step(self, action):
        obs, reward, done = self.task.step(action)
        self.raw_obs = obs
        return self.encode(obs), reward, done
