"""A task seen through an encoder on the brick (``core.encoding``). Python 3.5 syntax."""

from ..core.encoding import encoder

__all__ = ["EncodedTask", "encoder"]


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
