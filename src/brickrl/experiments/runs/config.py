"""What defines a run: ``RunConfig``, a run directory's ``config.json``.

Each setting is declared once, as a field with its metadata (help, bounds, choices,
whether a resumed run may change it, whether a sweep may set it); the CLI's options
(``cli.run``), the sweep's keys (``sweep.py``) and validation (``check``) all come
from these fields, as CleanRL declares each argument once.
"""

from dataclasses import asdict, dataclass, field, fields

from brickrl.core.store import STRATEGIES

from .. import registry

ENGINES = ("scalar", "batch")
"""How episodes are played: one at a time (``engine.Engine``, fused loops where they
apply), or many seeds of one configuration in lockstep (``batch.py``)."""

TEST_AFTER = ("every", "improvement")
"""When a greedy test follows a training episode (``schedule.TestSchedule``): after every
``test_every`` of them, or after one that shows signs of improved performance, as
Vamplew tested (Section 5.2; the sign is the task's own, ``TaskSpec.improved``)."""

RECORD = ("none", "last", "test", "all")
"""Which episodes' step-by-step traces a run directory keeps (``traces.py``): none, the
last greedy test (what the replay shows), every greedy test, or every episode (what the
reward lab needs)."""


def setting(default, help, low=None, choices=None, option=None, resumable=False, sweep=True, low_open=False):
    """A run setting: ``option`` is its CLI flag (None: none of its own, as for the
    parameters given by ``--param``); ``resumable`` settings may change on ``--resume``;
    ``sweep`` settings may be written in a sweep spec."""
    meta = {"help": help, "low": low, "low_open": low_open, "choices": choices, "option": option,
            "resumable": resumable, "sweep": sweep}
    if isinstance(default, dict):
        return field(default_factory=dict, metadata=meta)
    return field(default=default, metadata=meta)


@dataclass
class RunConfig:
    """Everything that defines a run; a run directory's ``config.json``."""

    task: str = setting(None, "The task (brickrl tasks).")
    agent: str = setting(None, "Agent name (brickrl agents).", option="--agent")
    episodes: int = setting(30, "Training episodes (with --resume: the new total).", low=1, option="--episodes",
                            resumable=True)
    seed: int = setting(0, "Seeds the run: the same seed gives the same run.", low=0, option="--seed", sweep=False)
    params: dict = setting({}, "The agent's parameters (--param key=value).")
    task_params: dict = setting({}, "The task's options (--param task.key=value).")
    reward: str = setting(None, "A reward name or file.py:function (default: the task's).", option="--reward")
    test_every: int = setting(1, "A greedy test episode after every this many training episodes.", low=1,
                              option="--test-every")
    test_after: str = setting("every", "When a greedy test follows a training episode: every --test-every "
                              "episodes, or improvement: after one with signs of improved performance (the "
                              "task's own test, as Vamplew tested).", choices=TEST_AFTER, option="--test-after")
    time_limit_s: float = setting(None, "Stop starting episodes after this many seconds (the run stays complete).",
                                  low=0, low_open=True, option="--time-limit", resumable=True)
    store: str = setting("journal", "How the learned values are kept on flash (core.store).", choices=STRATEGIES,
                         option="--store")
    record: str = setting("last", "Which episodes keep step-by-step traces: the last greedy test (for replay), "
                          "every test, or all (for reward-lab).",
                          choices=RECORD, option="--record")
    engine: str = setting("scalar", "scalar: episodes one at a time, as on the brick (bit for bit); batch: "
                          "many seeds in lockstep with NumPy (line-follow and walker with linear-sarsa, beacon "
                          "with soq or q-learning; other random numbers, the same statistics).", choices=ENGINES, option="--engine")
    robot: str = setting(None, "A real robot instead of the simulator: remote:HOST:PORT (brickrl serve), or a "
                         "stock EV3: ev3:usb, ev3:bt:MAC, ev3:wifi:HOST.",
                         option="--robot", sweep=False)

    def check(self):
        """Refuse bad values with one clear message naming the setting (before anything is written)."""
        for f in fields(self):
            _check(f, getattr(self, f.name))
        if self.task is None or self.agent is None:
            raise ValueError("a run needs a task and an agent")
        if self.test_after != "every" and self.test_every != 1:
            raise ValueError("test_every is for test_after=every; with test_after={} the task's sign of improvement "
                             "decides".format(self.test_after))
        if self.agent != registry.HEURISTIC:
            registry.agent_class(self.agent)
        elif self.params:
            raise ValueError("the heuristic takes no agent parameters, got {}".format(", ".join(sorted(self.params))))
        return self

    def to_dict(self):
        return asdict(self)

    @classmethod
    def from_dict(cls, data):
        """The config of a dict (``config.json``, a sweep's run); ValueError if it is not one."""
        if not isinstance(data, dict):
            raise ValueError("a run configuration must be a JSON object, got {}".format(type(data).__name__))
        known = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        return cls(**known)

    def resumed_with(self, given):
        """This saved run's config with the settings a user ``given`` on ``--resume``
        (field name -> value); a change to a setting that is not resumable is refused
        later, by ``rundir.check_dir``, naming it."""
        return type(self).from_dict(dict(self.to_dict(), **given))


def resumable():
    """The settings a resumed run may change; anything else would make it another run."""
    return tuple(f.name for f in fields(RunConfig) if f.metadata["resumable"])


def sweepable():
    """The settings a sweep spec may give (at its top level or per run)."""
    return tuple(f.name for f in fields(RunConfig) if f.metadata["sweep"])


def _check(f, value):
    meta = f.metadata
    kind = {"int": int, "float": float, "str": str, "dict": dict}[f.type if isinstance(f.type, str) else f.type.__name__]
    if value is None and f.default is None:
        return
    if kind is float and isinstance(value, int):
        kind = int
    if isinstance(value, bool) or not isinstance(value, kind):
        raise ValueError("{} must be {}, got {!r}".format(f.name, {int: "an int", float: "a number", str: "a string",
                                                                    dict: "a table of names"}[kind], value))
    if meta["choices"] is not None and value not in meta["choices"]:
        raise ValueError("{} must be one of {}, got {!r}".format(f.name, ", ".join(meta["choices"]), value))
    low = meta["low"]
    if low is not None and (value < low or (meta["low_open"] and value == low)):
        raise ValueError("{} must be {} {}, got {!r}".format(f.name, ">" if meta["low_open"] else ">=", low, value))
