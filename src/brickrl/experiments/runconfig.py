"""What defines a run: ``RunConfig``, a run directory's ``config.json``."""

from dataclasses import asdict, dataclass, field

from brickrl.core.store import STRATEGIES

from . import registry

RECORD = ("none", "test", "all")
"""Which episodes' step-by-step traces a run directory keeps (``traces.py``)."""


@dataclass
class RunConfig:
    """Everything that defines a run; a run directory's ``config.json``."""

    task: str
    agent: str
    episodes: int = 30
    seed: int = 0
    params: dict = field(default_factory=dict)
    task_params: dict = field(default_factory=dict)
    reward: str = None
    test_every: int = 1
    time_limit_s: float = None
    store: str = "journal"
    record: str = "test"
    robot: str = None  # None: the simulator; "remote:HOST:PORT": a real robot

    def check(self):
        """Refuse bad values with one clear message (before anything is written)."""
        for name in ("episodes", "test_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError("{} must be an int >= 1, got {!r}".format(name, value))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError("seed must be an int >= 0, got {!r}".format(self.seed))
        if self.record not in RECORD:
            raise ValueError("record must be one of {}, got {!r}".format(", ".join(RECORD), self.record))
        if self.store not in STRATEGIES:
            raise ValueError("store must be one of {}, got {!r}".format(", ".join(STRATEGIES), self.store))
        if self.time_limit_s is not None and not self.time_limit_s > 0:
            raise ValueError("time_limit_s must be > 0, got {!r}".format(self.time_limit_s))
        if self.agent != registry.HEURISTIC:
            registry.agent_class(self.agent)
        elif self.params:
            raise ValueError("the heuristic takes no agent parameters, got {}".format(", ".join(sorted(self.params))))
        return self

    def to_dict(self):
        return asdict(self)

    @classmethod
    def from_dict(cls, data):
        known = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        return cls(**known)
