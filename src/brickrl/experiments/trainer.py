"""Training and testing runs: the papers' train and test modes, with results kept.

A run trains for ``episodes`` training episodes (exploring and learning) and, every
``test_every`` of them, runs a greedy test episode (no exploration, no updates), as
Vamplew did with the RCX buttons. Each episode's randomness (start pose, sensor
noise) comes from generators seeded by (seed, episode, mode) alone, and the agent's
own generator is kept by the store, so a run resumed after a crash continues exactly
as if it had never stopped, and the same seed gives the same run on any backend.

A run directory holds ``config.json``, ``episodes.jsonl`` (one line per episode),
the agent's store (``agent.store*``), ``status.json`` (running, complete or failed)
and, only when complete, ``summary.json``.
"""

import json
import os
import random
import sys
import time
from dataclasses import asdict, dataclass, field

from brickrl.core import Random, run_episode
from brickrl.core.fs import MemoryFS
from brickrl.core.store import STRATEGIES, Store

from . import registry
from .rewards import load_reward
from .tasks import episode_metrics, make_task, view
from .traces import write_trace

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


def episode_seed(seed, episode, mode):
    """The seed of one episode's environment: a function of (seed, episode, mode) only."""
    return (seed * 1000003 + episode * 2 + (mode == "test")) & 0xFFFFFFFF


class Run:
    """A configured run: its task view, agent and generator, built from a ``RunConfig``."""

    def __init__(self, config):
        self.config = config.check()
        reward = load_reward(config.reward) if config.reward else None
        self.task, self.options = make_task(config.task, config.seed, config.task_params, reward, config.robot)
        tabular = config.agent in registry.TABULAR
        self.view = view(self.task, self.options, tabular)
        self.rng = Random(config.seed)
        if config.agent == registry.HEURISTIC:
            self.agent = registry.HeuristicAgent(lambda: self.task.heuristic(self.view.raw_obs),
                                                 getattr(self.task, "heuristic_reset", None))
        else:
            self.agent = registry.make_agent(config.agent, self.view.size, self.view.n_actions,
                                             self.rng, **config.params)
        self.max_steps = self.options["max_steps"]

    def episode(self, episode, mode, record=False):
        """One training or test episode; returns its row (episode, mode, return, steps,
        metrics) and, when ``record``, its trace (see ``TaskView``), else None."""
        seed = episode_seed(self.config.seed, episode, mode)
        if self.config.robot is None:  # a real robot's noise is its own
            self.task.world.rng = random.Random(seed)
        self.view.trace = [] if record else None
        result = run_episode(self.view, self.agent, Random(seed), self.max_steps, greedy=(mode == "test"))
        metrics = episode_metrics(self.config.task, self.view.info())
        metrics["truncated"] = not result["terminated"]
        trace, self.view.trace = self.view.trace, None
        return (episode, mode, result["return"], result["steps"], metrics), trace

    def close(self):
        """Let go of a real robot's link (the simulator holds nothing)."""
        brick = getattr(self.task, "brick", None)
        if self.config.robot is not None and hasattr(brick, "close"):
            brick.close()

    def records(self, mode):
        return self.config.record == "all" or (self.config.record == "test" and mode == "test")


def _atomic_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=2, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def summarize(config, rows):
    """The figures a user looks at first, from the episode rows."""
    train = [r for r in rows if r[1] == "train"]
    test = [r for r in rows if r[1] == "test"]
    out = {"task": config.task, "agent": config.agent, "seed": config.seed,
           "train_episodes": len(train), "test_episodes": len(test)}
    if config.task == "line-follow":
        lap_train = [r[0] for r in train if r[4]["lap"]]
        lap_test = [r for r in test if r[4]["lap"]]
        out["first_train_lap_episode"] = lap_train[0] + 1 if lap_train else None  # 1-based, as reports count
        out["first_test_lap_episode"] = lap_test[0][0] + 1 if lap_test else None
        out["first_test_lap_steps"] = lap_test[0][3] if lap_test else None
        out["last_test_lap_steps"] = test[-1][3] if test and test[-1][4]["lap"] else None
        out["last_test_progress"] = test[-1][4]["progress"] if test else None
    elif config.task == "walker":
        recent = test[-10:]
        out["test_speed_mm_s"] = sum(r[4]["speed_mm_s"] for r in recent) / len(recent) if recent else None
        out["test_distance_mm"] = recent[-1][4]["distance_mm"] if recent else None
    else:
        recent = test[-10:]
        out["test_arrival_rate"] = sum(r[4]["arrived"] for r in recent) / len(recent) if recent else None
        arrived = [r[3] for r in recent if r[4]["arrived"]]
        out["test_steps_to_beacon"] = sum(arrived) / len(arrived) if arrived else None
    out["last_train_return"] = train[-1][2] if train else None
    return out


class _Quiet:
    def __init__(self, *args, **kwargs):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def add_task(self, *args, **kwargs):
        return 0

    def update(self, *args, **kwargs):
        pass


def _progress(show):
    """A rich progress bar on a terminal; nothing when output is piped or ``show`` is False."""
    if not show or not sys.stderr.isatty():
        return _Quiet()
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("{task.fields[rate]:>7.0f} steps/s  last return {task.fields[ret]:>8.2f}"),
                    TimeElapsedColumn(), transient=True)


def train(config, run_dir=None, db=None, resume=False, show_progress=True):
    """Train (and test) one run; returns its summary dict.

    Args:
        config: a ``RunConfig``.
        run_dir: where the run's files go (None: keep nothing on disk).
        db: a ``results.ResultsDB`` to record the run in, or None.
        resume: continue the run in ``run_dir`` from its store.
        show_progress: draw a progress bar when stderr is a terminal.

    Raises:
        ValueError: bad configuration, a reward function that fails, a run directory
            that holds another run (or none, with ``resume``).
    """
    run = Run(config)
    if run_dir is not None:
        _check_dir(run_dir, config, resume)
    store = None
    if config.agent != registry.HEURISTIC:
        # Without a run directory the store is kept in memory: saving rounds values to
        # float32 as on flash, so a run gives the same figures with or without files.
        path, fs = (os.path.join(run_dir, "agent.store"), None) if run_dir else ("agent.store", MemoryFS())
        store = Store(path, run.agent, run.rng, strategy=config.store, fs=fs)
        store.open()  # a store of another agent or shape is refused here, before any file changes
    rows = _prepare_dir(run_dir, config, resume) if run_dir is not None else []
    run_id = db.start_run(config.task, config.agent, config.seed, config.to_dict(), run_dir) if db else None
    start = time.time()
    try:
        done = sum(1 for r in rows if r[1] == "train")
        if resume:
            # The store is the truth about learning. The log is written first, so it may
            # hold an episode the store did not save: that episode is run again, exactly
            # as before, since its randomness and the restored agent are the same.
            done = run.agent.episodes if store is not None else done
            rows = [r for r in rows if r[0] < done]
            _write_rows(run_dir, rows)
        if db and rows:
            db.add_episodes(run_id, rows)
        steps = 0
        with _progress(show_progress) as bar:
            bar_task = bar.add_task("{} {} seed {}".format(config.task, config.agent, config.seed),
                                    total=config.episodes, completed=done, rate=0.0, ret=0.0)
            for episode in range(done, config.episodes):
                if config.time_limit_s and time.time() - start > config.time_limit_s:
                    break
                modes = ["train"] + (["test"] if (episode + 1) % config.test_every == 0 else [])
                new = []
                for mode in modes:
                    row, trace = run.episode(episode, mode, record=run_dir is not None and run.records(mode))
                    new.append(row)
                    if trace is not None:
                        write_trace(run_dir, config.task, episode, mode, trace)
                rows.extend(new)
                steps += sum(r[3] for r in new)
                if run_dir is not None:
                    _append_rows(run_dir, new)
                if db:
                    db.add_episodes(run_id, new)
                if store is not None:
                    store.save()
                bar.update(bar_task, advance=1, rate=steps / max(1e-9, time.time() - start), ret=new[0][2])
        summary = summarize(config, rows)
        summary["seconds"] = round(time.time() - start, 3)
        if store is not None:
            summary["store_bytes_written"] = store.bytes_written
            summary["store_write_calls"] = store.write_calls
    except BaseException as e:
        if run_dir is not None:
            _atomic_json(os.path.join(run_dir, "status.json"), {"status": "failed", "error": str(e)})
        if db:
            db.fail_run(run_id, "{}: {}".format(type(e).__name__, e))
        raise
    finally:
        run.close()
    if run_dir is not None:
        _atomic_json(os.path.join(run_dir, "summary.json"), summary)
        _atomic_json(os.path.join(run_dir, "status.json"), {"status": "complete"})
    if db:
        db.finish_run(run_id, summary)
    return summary


RESUMABLE = ("episodes", "time_limit_s")
"""What a resumed run may change; anything else would make it another run."""


def _check_dir(run_dir, config, resume):
    """Refuse a run directory that cannot take this run; changes nothing."""
    config_path = os.path.join(run_dir, "config.json")
    if not resume:
        if os.path.exists(config_path):
            raise ValueError("{} already holds a run; use --resume to continue it, or another --out".format(run_dir))
        return
    if not os.path.isfile(config_path):
        raise ValueError("no run to resume in {} (no config.json)".format(run_dir))
    with open(config_path) as f:
        saved = RunConfig.from_dict(json.load(f)).to_dict()
    wanted = config.to_dict()
    changed = sorted(k for k in wanted if k not in RESUMABLE and saved.get(k) != wanted[k])
    if changed:
        raise ValueError("{} holds a run with other settings ({}: {}); it cannot be resumed as this one".format(
            run_dir, ", ".join(changed), ", ".join("{!r} not {!r}".format(saved.get(k), wanted[k]) for k in changed)))


def _prepare_dir(run_dir, config, resume):
    """Create a run directory, or open one to resume; returns the episode rows so far."""
    config_path = os.path.join(run_dir, "config.json")
    if resume:
        # Until it completes again, the run must not look complete.
        if os.path.exists(os.path.join(run_dir, "summary.json")):
            os.remove(os.path.join(run_dir, "summary.json"))
        _atomic_json(os.path.join(run_dir, "status.json"), {"status": "running"})
        _atomic_json(config_path, config.to_dict())
        return read_rows(run_dir)
    os.makedirs(run_dir, exist_ok=True)
    _atomic_json(os.path.join(run_dir, "status.json"), {"status": "running"})
    _atomic_json(config_path, config.to_dict())
    return []


def _lines(rows):
    return "".join(json.dumps({"episode": e, "mode": m, "return": r, "steps": s, "metrics": x}, sort_keys=True)
                   + "\n" for e, m, r, s, x in rows)


def _append_rows(run_dir, rows):
    with open(os.path.join(run_dir, "episodes.jsonl"), "a") as f:
        f.write(_lines(rows))
        f.flush()


def _write_rows(run_dir, rows):
    """Replace the log with ``rows`` (dropping a torn last line), atomically."""
    path = os.path.join(run_dir, "episodes.jsonl")
    with open(path + ".tmp", "w") as f:
        f.write(_lines(rows))
        f.flush()
        os.fsync(f.fileno())
    os.replace(path + ".tmp", path)


def read_rows(run_dir):
    """The episode rows of a run directory; a torn last line (a crash) is dropped."""
    path = os.path.join(run_dir, "episodes.jsonl")
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for line in f:
            try:
                d = json.loads(line)
            except ValueError:
                break
            rows.append((d["episode"], d["mode"], d["return"], d["steps"], d["metrics"]))
    return rows


def load_run(run_dir):
    """(config, status, summary or None) of a run directory."""
    config_path = os.path.join(run_dir, "config.json")
    if not os.path.isdir(run_dir):
        raise ValueError("run directory not found: {}".format(run_dir))
    if not os.path.isfile(config_path):
        raise ValueError("{} is not a brickrl run (no config.json)".format(run_dir))
    with open(config_path) as f:
        config = RunConfig.from_dict(json.load(f))
    status = {"status": "unknown"}
    if os.path.isfile(os.path.join(run_dir, "status.json")):
        with open(os.path.join(run_dir, "status.json")) as f:
            status = json.load(f)
    summary = None
    if os.path.isfile(os.path.join(run_dir, "summary.json")):
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    return config, status, summary


def load_trained(run_dir):
    """The run (``Run``) of a run directory, its agent loaded from the run's store."""
    config, _, _ = load_run(run_dir)
    run = Run(config)
    if config.agent != registry.HEURISTIC:
        path = os.path.join(run_dir, "agent.store")
        if not os.path.exists(path) and not os.path.exists(path + ".1"):
            raise ValueError("{} has no learned agent (agent.store is missing)".format(run_dir))
        Store(path, run.agent, run.rng, strategy=config.store).open()
    return run


def evaluate(run_dir, episodes=10):
    """Greedy test episodes of a run's learned agent (from its store); returns a summary."""
    _, status, _ = load_run(run_dir)
    run = load_trained(run_dir)
    config = run.config
    rows = [run.episode(10 ** 6 + k, "test")[0] for k in range(episodes)]
    out = {"run_dir": run_dir, "status": status.get("status"), "episodes": episodes,
           "mean_steps": sum(r[3] for r in rows) / episodes,
           "mean_return": sum(r[2] for r in rows) / episodes}
    if config.task == "line-follow":
        out["lap_rate"] = sum(r[4]["lap"] for r in rows) / episodes
        laps = [r[3] for r in rows if r[4]["lap"]]
        out["mean_lap_steps"] = sum(laps) / len(laps) if laps else None
    elif config.task == "walker":
        out["mean_speed_mm_s"] = sum(r[4]["speed_mm_s"] for r in rows) / episodes
    else:
        out["arrival_rate"] = sum(r[4]["arrived"] for r in rows) / episodes
    out["rows"] = [{"steps": r[3], "return": r[2], **r[4]} for r in rows]
    return out

