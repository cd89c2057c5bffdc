"""Training and testing runs: the papers' train and test modes, with results kept.

A run trains for ``episodes`` training episodes (exploring and learning) and, every
``test_every`` of them, runs a greedy test episode (no exploration, no updates), as
Vamplew did with the RCX buttons. Episodes are played by ``engine.Engine``, so the
agent's own generator (kept by the store) is the only state carried between them: a
run resumed after a crash continues exactly as if it had never stopped, and the same
seed gives the same run on any backend.

Run directories and their files are ``rundir.py``'s; the configuration is
``runconfig.RunConfig``; what a task reports is its ``TaskSpec``'s.
"""

import os
import sys
import time

from brickrl.core import Random
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store

from . import registry
from .engine import Engine
from .rewards import load_reward
from .rows import split
from .rundir import append_rows, atomic_json, check_dir, load_run, prepare_dir, write_rows
from .tasks import task_spec
from .taskview import make_task, view
from .traces import write_trace


class Run:
    """A configured run: its task spec and view, agent, generator and engine, built
    from a ``RunConfig``."""

    def __init__(self, config):
        self.config = config.check()
        self.spec = task_spec(config.task)
        reward = load_reward(config.reward) if config.reward else None
        tabular = config.agent in registry.TABULAR
        kinds = ("tabular" if tabular else "linear", "robot" if config.robot else "sim")
        self.task, self.options = make_task(config.task, config.seed, config.task_params, reward, config.robot,
                                            kinds if config.agent != registry.HEURISTIC else None)
        self.view = view(self.task, self.options, tabular)
        self.rng = Random(config.seed)
        if config.agent == registry.HEURISTIC:
            self.agent = registry.HeuristicAgent(lambda: self.task.heuristic(self.view.raw_obs),
                                                 getattr(self.task, "heuristic_reset", None))
        else:
            self.agent = registry.make_agent(config.agent, self.view.size, self.view.n_actions,
                                             self.rng, **config.params)
        self.engine = Engine(self.spec, self.view, self.agent, self.options["max_steps"], config.seed,
                             simulated=config.robot is None)

    def episode(self, episode, mode, record=False):
        """One episode: (``EpisodeRow``, trace or None); see ``Engine.play``."""
        return self.engine.play(episode, mode, record)

    def close(self):
        """Let go of a real robot's link (the simulator holds nothing)."""
        brick = getattr(self.task, "brick", None)
        if self.config.robot is not None and hasattr(brick, "close"):
            brick.close()

    def records(self, mode):
        return self.config.record == "all" or (self.config.record == "test" and mode == "test")


def summarize(config, rows):
    """The figures a user looks at first, from the episode rows."""
    train, test = split(rows)
    out = {"task": config.task, "agent": config.agent, "seed": config.seed,
           "train_episodes": len(train), "test_episodes": len(test)}
    out.update(task_spec(config.task).summarize(train, test))
    out["last_train_return"] = train[-1].ret if train else None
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


def _open_store(run, run_dir):
    """The run's store, opened (a store of another agent or shape is refused here,
    before any file changes), or None for the heuristic. Without a run directory the
    store is kept in memory: saving rounds values to float32 as on flash, so a run
    gives the same figures with or without files."""
    if run.config.agent == registry.HEURISTIC:
        return None
    path, fs = (os.path.join(run_dir, "agent.store"), None) if run_dir else ("agent.store", MemoryFS())
    store = Store(path, run.agent, run.rng, strategy=run.config.store, fs=fs)
    store.open()
    return store


def _resumed_rows(run, store, run_dir, rows):
    """The rows a resumed run keeps. The store is the truth about learning; the log is
    written first, so it may hold an episode the store did not save: that episode is
    run again, exactly as before, since its randomness and the restored agent are the same."""
    done = run.agent.episodes if store is not None else sum(1 for r in rows if r.mode == "train")
    rows = [r for r in rows if r.episode < done]
    write_rows(run_dir, rows)
    return rows


def _train_loop(run, store, rows, run_dir, db, run_id, show_progress):
    """Play the remaining episodes, logging each and saving the store after each."""
    config = run.config
    start = time.time()
    done = sum(1 for r in rows if r.mode == "train")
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
            steps += sum(r.steps for r in new)
            if run_dir is not None:
                append_rows(run_dir, new)
            if db:
                db.add_episodes(run_id, new)
            if store is not None:
                store.save()
            bar.update(bar_task, advance=1, rate=steps / max(1e-9, time.time() - start), ret=new[0].ret)
    return time.time() - start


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
    if config.engine == "batch":  # many seeds in lockstep: batch.py (one here)
        from .batch import train_batch

        return train_batch([config], [run_dir], db, resume)[0]
    run = Run(config)
    if run_dir is not None:
        check_dir(run_dir, config, resume)
    store = _open_store(run, run_dir)
    rows = prepare_dir(run_dir, config, resume) if run_dir is not None else []
    run_id = db.start_run(config.task, config.agent, config.seed, config.to_dict(), run_dir) if db else None
    try:
        if resume:
            rows = _resumed_rows(run, store, run_dir, rows)
        if db and rows:
            db.add_episodes(run_id, rows)
        seconds = _train_loop(run, store, rows, run_dir, db, run_id, show_progress)
        summary = summarize(config, rows)
        summary["seconds"] = round(seconds, 3)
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


EVALUATION_EPISODES = 10 ** 6
"""Evaluation episodes are numbered from here, so their seeds differ from the run's own."""


def evaluate(run_dir, episodes=10):
    """Greedy test episodes of a run's learned agent (from its store); returns a summary."""
    _, status, _ = load_run(run_dir)
    run = load_trained(run_dir)
    try:
        rows = [run.episode(EVALUATION_EPISODES + k, "test")[0] for k in range(episodes)]
    finally:
        run.close()
    out = {"run_dir": run_dir, "status": status.get("status"), "episodes": episodes,
           "mean_steps": sum(r.steps for r in rows) / episodes,
           "mean_return": sum(r.ret for r in rows) / episodes}
    out.update(run.spec.evaluate(rows))
    out["rows"] = [dict(r.metrics, steps=r.steps, **{"return": r.ret}) for r in rows]
    return out
