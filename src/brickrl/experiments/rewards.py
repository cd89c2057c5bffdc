"""User reward functions: ``--reward file.py:function`` or a built-in name.

A user's function gets ``(obs, action, next_obs)`` and returns a number: ``obs`` and
``next_obs`` as the task's ``obs_doc`` says, ``action`` the action's index, which
also compares equal to its name (``action == "forward"``; an unknown name is an
error, not a silent False). Its file is
read once, as ``RewardCode`` (the source and its sha256), and run from that text: a
run directory keeps a copy (``reward.py``, the hash in ``config.json``), a sweep sends
it with each run, so the code that trained a run is the code that later commands run,
wherever they run. The function is wrapped so that an exception or a result that is
not a finite number stops the run with one line naming it, instead of a traceback,
and it keeps the range of what it returned, so that a reward that pays the same on
every step (and so teaches nothing) can be said.
"""

import hashlib
import math
import numbers
import os
import types

PINNED = "reward.py"
"""The name of a run directory's copy of its reward file."""


class RewardError(ValueError):
    """A user's reward function could not be loaded, raised, or returned a non-number."""


class Action(int):
    """An action index that also compares equal to its name: ``action == "forward"``
    and ``action in ("left", "right")`` work as ``action == 0`` does; a name the task
    does not have raises instead of being silently unequal."""

    def __new__(cls, index, names):
        action = int.__new__(cls, index)
        action.names = names
        return action

    @property
    def name(self):
        return self.names[self]

    def __eq__(self, other):
        if isinstance(other, str):
            if other not in self.names:
                raise RewardError("{!r} is not an action of this task (its actions: {})".format(
                    other, ", ".join("{} {}".format(i, n) for i, n in enumerate(self.names))))
            return self.names[self] == other
        return int.__eq__(self, other)

    def __ne__(self, other):
        equal = self.__eq__(other)
        return equal if equal is NotImplemented else not equal

    __hash__ = int.__hash__


class CheckedReward:
    """A reward callable that names itself when it misbehaves, hands the function its
    action as an ``Action`` (given the task's ``action_names``), and keeps the range of
    what it returned (``constant``)."""

    def __init__(self, function, spec, action_names=()):
        self.function = function
        self.spec = spec
        self.actions = tuple(Action(i, tuple(action_names)) for i in range(len(action_names)))
        self.calls = 0
        self._range = self._episode = None

    def __call__(self, obs, action, next_obs):
        if 0 <= action < len(self.actions):
            action = self.actions[action]
        try:
            value = self.function(obs, action, next_obs)
        except (Exception, SystemExit) as e:  # a reward's sys.exit() is its failure, not the run's end
            raise RewardError("reward {} raised {}: {}".format(self.spec, type(e).__name__, e)) from None
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise RewardError("reward {} returned {!r}, not a finite number".format(self.spec, value))
        if not isinstance(value, (int, float)):  # a NumPy scalar (numpy.float32, ...) as the float it is
            value = float(value)
        self.calls += 1
        for name in ("_range", "_episode"):
            low_high = getattr(self, name)
            if low_high is None:
                setattr(self, name, (value, value))
            elif not low_high[0] <= value <= low_high[1]:
                setattr(self, name, (min(low_high[0], value), max(low_high[1], value)))
        return value

    def constant(self):
        """(the value paid on every step since the last call, the value on every step
        so far), each None if the steps were not all paid the same (or there were none)."""
        episode, self._episode = self._episode, None
        same = [r[0] if r is not None and r[0] == r[1] else None for r in (episode, self._range)]
        return same[0], same[1]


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

    def load(self, action_names=()):
        """The checked callable (``CheckedReward``); the module is executed from the kept source."""
        module = types.ModuleType("brickrl_user_reward")
        module.__file__ = self.path
        try:
            exec(compile(self.source, self.path, "exec"), module.__dict__)
        except (Exception, SystemExit) as e:
            raise RewardError("reward file {} failed to import: {}: {}".format(
                self.path, type(e).__name__, e)) from None
        function = getattr(module, self.function, None)
        if not callable(function):
            raise RewardError("reward file {} has no function {!r}".format(self.path, self.function))
        return CheckedReward(function, self.spec, action_names)


def load_reward(spec, code=None, action_names=()):
    """A built-in reward name passes through; ``path.py:function`` is loaded (from
    ``code``, a ``RewardCode`` of it, when given; else from the file) and checked."""
    if not is_file_spec(spec):
        return spec
    return (code or RewardCode.from_file(spec)).load(action_names)
