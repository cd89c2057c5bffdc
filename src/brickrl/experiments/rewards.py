"""User reward functions: ``--reward file.py:function`` or a built-in name.

A user's function gets ``(obs, action, next_obs)`` and returns a number. Its file is
read once, as ``RewardCode`` (the source and its sha256), and run from that text: a
run directory keeps a copy (``reward.py``, the hash in ``config.json``), a sweep sends
it with each run, so the code that trained a run is the code that later commands run,
wherever they run. The function is wrapped so that an exception or a result that is
not a finite number stops the run with one line naming it, instead of a traceback.
"""

import hashlib
import math
import os
import types

PINNED = "reward.py"
"""The name of a run directory's copy of its reward file."""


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


def sha256(source):
    return hashlib.sha256(source.encode("utf-8")).hexdigest()


class RewardCode:
    """A reward file's source, read once: what is run, pinned and sent to workers.

    Args:
        spec: the ``file.py:function`` it was named by (kept for messages and records).
        source: the file's text.
    """

    def __init__(self, spec, source):
        self.spec = spec
        self.path, self.function = spec.rsplit(":", 1)
        self.source = source
        self.sha256 = sha256(source)

    @classmethod
    def from_file(cls, spec):
        path = spec.rsplit(":", 1)[0]
        if not os.path.isfile(path):
            raise RewardError("reward file not found: {}".format(path))
        try:
            with open(path, encoding="utf-8") as f:
                return cls(spec, f.read())
        except UnicodeDecodeError as e:
            raise RewardError("reward file {} is not UTF-8 text: {}".format(path, e)) from None

    def to_job(self):
        """What a sweep sends with a run (plain data)."""
        return {"spec": self.spec, "source": self.source}

    @classmethod
    def from_job(cls, data):
        return None if data is None else cls(data["spec"], data["source"])

    def load(self):
        """The checked callable; the module is executed from the kept source."""
        module = types.ModuleType("brickrl_user_reward")
        module.__file__ = self.path
        try:
            exec(compile(self.source, self.path, "exec"), module.__dict__)
        except Exception as e:
            raise RewardError("reward file {} failed to import: {}: {}".format(
                self.path, type(e).__name__, e)) from None
        function = getattr(module, self.function, None)
        if not callable(function):
            raise RewardError("reward file {} has no function {!r}".format(self.path, self.function))
        return CheckedReward(function, self.spec)


def load_reward(spec, code=None):
    """A built-in reward name passes through; ``path.py:function`` is loaded (from
    ``code``, a ``RewardCode`` of it, when given; else from the file) and checked."""
    if not is_file_spec(spec):
        return spec
    return (code or RewardCode.from_file(spec)).load()
