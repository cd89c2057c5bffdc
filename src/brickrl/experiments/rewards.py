"""User reward functions: ``--reward file.py:function`` or a built-in name.

A user's function gets ``(obs, action, next_obs)`` and returns a number. It is loaded
from its file by path (not by import name, so a file in the current folder works),
and wrapped so that an exception or a result that is not a finite number stops the
run with one line naming the function, instead of a traceback from inside the loop.
"""

import importlib.util
import math
import os


class RewardError(ValueError):
    """A user's reward function could not be loaded, raised, or returned a non-number."""


class CheckedReward:
    """A reward callable that names itself when it misbehaves."""

    def __init__(self, function, spec):
        self.function = function
        self.spec = spec

    def __call__(self, obs, action, next_obs):
        try:
            value = self.function(obs, action, next_obs)
        except Exception as e:
            raise RewardError("reward {} raised {}: {}".format(self.spec, type(e).__name__, e)) from None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise RewardError("reward {} returned {!r}, not a finite number".format(self.spec, value))
        return value


def is_file_spec(spec):
    return isinstance(spec, str) and ":" in spec and spec.split(":", 1)[0].endswith(".py")


def load_reward(spec):
    """A built-in reward name passes through; ``path.py:function`` is loaded and checked."""
    if not is_file_spec(spec):
        return spec
    path, name = spec.rsplit(":", 1)
    if not os.path.isfile(path):
        raise RewardError("reward file not found: {}".format(path))
    module_spec = importlib.util.spec_from_file_location("brickrl_user_reward", path)
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except Exception as e:
        raise RewardError("reward file {} failed to import: {}: {}".format(path, type(e).__name__, e)) from None
    function = getattr(module, name, None)
    if not callable(function):
        raise RewardError("reward file {} has no function {!r}".format(path, name))
    return CheckedReward(function, spec)
