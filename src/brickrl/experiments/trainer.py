"""Training and testing runs: the papers' train and test modes, with results kept.

A run trains for ``episodes`` training episodes (exploring and learning) and, every
``test_every`` of them, runs a greedy test episode (no exploration, no updates), as
Vamplew did with the RCX buttons. Each episode's randomness (start pose, sensor
noise) comes from generators seeded by (seed, episode, mode) alone, and the agent's
own generator is kept by the store, so a run resumed after a crash continues exactly
as if it had never stopped, and the same seed gives the same run on any backend.

Run directories and their files are ``rundir.py``'s; the configuration is
``runconfig.RunConfig``.
"""

import os
import random
import sys
import time

from brickrl.core import Random, run_episode
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store

from . import registry
from .rewards import load_reward
from .rundir import append_rows, atomic_json, check_dir, load_run, prepare_dir, write_rows
from .tasks import episode_metrics, make_task, view
from .traces import write_trace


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
        check_dir(run_dir, config, resume)
    store = None
    if config.agent != registry.HEURISTIC:
        # Without a run directory the store is kept in memory: saving rounds values to
        # float32 as on flash, so a run gives the same figures with or without files.
        path, fs = (os.path.join(run_dir, "agent.store"), None) if run_dir else ("agent.store", MemoryFS())
        store = Store(path, run.agent, run.rng, strategy=config.store, fs=fs)
        store.open()  # a store of another agent or shape is refused here, before any file changes
    rows = prepare_dir(run_dir, config, resume) if run_dir is not None else []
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
            write_rows(run_dir, rows)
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
                    append_rows(run_dir, new)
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
            atomic_json(os.path.join(run_dir, "status.json"), {"status": "failed", "error": str(e)})
        if db:
            db.fail_run(run_id, "{}: {}".format(type(e).__name__, e))
        raise
    finally:
        run.close()
    if run_dir is not None:
        atomic_json(os.path.join(run_dir, "summary.json"), summary)
        atomic_json(os.path.join(run_dir, "status.json"), {"status": "complete"})
    if db:
        db.finish_run(run_id, summary)
    return summary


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
        known = [r for r in rows if r[4]["lap"] is not None]  # a real robot sees no laps
        out["lap_rate"] = sum(r[4]["lap"] for r in known) / len(known) if known else None
        laps = [r[3] for r in known if r[4]["lap"]]
        out["mean_lap_steps"] = sum(laps) / len(laps) if laps else None
    elif config.task == "walker":
        out["mean_speed_mm_s"] = sum(r[4]["speed_mm_s"] for r in rows) / episodes
    else:
        out["arrival_rate"] = sum(r[4]["arrived"] for r in rows) / episodes
    out["rows"] = [{"steps": r[3], "return": r[2], **r[4]} for r in rows]
    return out

