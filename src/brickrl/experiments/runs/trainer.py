"""Training and testing runs: the papers' train and test modes, with results kept.

A run trains for ``episodes`` training episodes (exploring and learning) and, every
``test_every`` of them (or after signs of improvement: ``schedule.TestSchedule``), runs a
greedy test episode (no exploration, no updates), as Vamplew did with the RCX buttons. Episodes are played by ``engine.Engine``, so the
agent's own generator (kept by the store) is the only state carried between them: a
run resumed after a crash continues exactly as if it had never stopped, and the same
seed gives the same run on any backend.

Run directories and their files are ``rundir.py``'s; the configuration is
``runconfig.RunConfig``; what a task reports is its ``TaskSpec``'s.

A run directory may come from someone else, so loading one checks it: a reward file
runs only as the run's pinned copy with the recorded sha256 (``run_reward``), the store
must carry the run's identity and hold the run's state, and what its recovery
discarded is said (``check_store``); one process at a time writes a run (``lock.py``).
"""

import dataclasses
import itertools
import os
import signal
import sys
import threading
import time

from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store

from .. import registry
from .lock import lock_dir
from ..rewards import PINNED, RewardCode, is_file_spec
from .run import Run, resolved, summarize
from .rundir import (
    append_rows,
    atomic_json,
    check_clearable,
    check_dir,
    clear_run,
    foreign_files,
    holds_no_run,
    load_run,
    new_identity,
    prepare_dir,
    read_config,
    read_rows,
    sync_rows,
    write_rows,
)
from .schedule import TestSchedule
from ..tasks import task_spec
from .traces import write_trace


def _quiet(message):
    pass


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


def _store(run, run_dir, identity):
    return Store(os.path.join(run_dir, "agent.store"), run.agent, run.rng, strategy=run.config.store,
                 identity=identity)


def _open_store(run, run_dir, identity):
    """A fresh run's store (the heuristic has none). Without a run directory the store
    is kept in memory: saving rounds values to float32 as on flash, so a run gives the
    same figures with or without files."""
    if run.config.agent == registry.HEURISTIC:
        return None
    if run_dir is None:
        store = Store("agent.store", run.agent, run.rng, strategy=run.config.store, fs=MemoryFS())
    else:
        store = _store(run, run_dir, identity)
    store.open()
    return store


SAVE_STEPS = 100000
"""A simulated run saves at the first episode boundary after each multiple of this many
of its steps (tests included), at its end, at a time limit, and on a Ctrl-C between
episodes. Between saves nothing is lost but time: the store's values are rounded after
every episode as a save rounds them (``Store.settle``), so a run resumed from its last
save plays the episodes after it again exactly. 100,000 steps are about 0.4 s of play
at 2x CartPole, what a kill costs again at most (with the episode it cut), while a save
(log sync, database commit, store write) costs 4-6 ms on the shared build machine
loaded (``benchmarks/train_io.py``) and about 14 ms on a contended disk (issue 15):
1-2% and 4% of it. A robot run saves after every episode: a robot's episode cannot be
played again."""


def _due(config, before, after):
    """Whether a run saves after an episode that took it from ``before`` to ``after`` steps."""
    return config.robot is not None or before // SAVE_STEPS != after // SAVE_STEPS


def _saved_by(rows, config):
    """The fewest training episodes an interrupted run's store can hold, given its log
    ``rows`` (as ``_due`` placed the saves): the log is written first, so the store
    holds those of the last save that more rows follow, or, when the log ends where a
    save was due, of the save before."""
    marks = [0]
    steps = trained = 0
    for _, group in itertools.groupby(rows, key=lambda r: r.episode):
        group = list(group)
        before, steps = steps, steps + sum(r.steps for r in group)
        trained += sum(1 for r in group if r.mode == "train")
        if _due(config, before, steps):
            marks.append(trained)
    return marks[-2] if len(marks) > 1 and marks[-1] == trained else marks[-1]


class _Keeper:
    """Keeps a run's episodes as they end: their rows go to the log at once; at a save
    (``_due``, and at the end) the log is synced, the database rows committed and the
    store saved, in that order, so that on disk neither the database nor the store is
    ever ahead of the log, wherever the process dies; between saves the store's values
    are rounded as a save would round them (``Store.settle``).

    Attributes:
        pending: rows not yet in the database.
        logged, saved: training episodes in the log, and in the last save.
        between: whether the run is between episodes with all of them logged (a Ctrl-C
            then saves).
        on_rows: called with each episode's rows once they are logged (a TensorBoard log), or None.
    """

    def __init__(self, config, run_dir, db, run_id, store, rows, on_rows=None):
        self.config, self.run_dir, self.db, self.run_id, self.store = config, run_dir, db, run_id, store
        self.on_rows = on_rows
        self.steps = sum(r.steps for r in rows)
        self.logged = self.saved = sum(1 for r in rows if r.mode == "train")
        self.pending = []
        self.between = True
        self._unsaved = False

    def add(self, new):
        """Keep one episode's rows (its training row, and its test's)."""
        self.between = False
        if self.run_dir is not None:
            append_rows(self.run_dir, new)
        if self.on_rows is not None:
            self.on_rows(new)
        self.pending.extend(new)
        self.logged += sum(1 for r in new if r.mode == "train")
        self._unsaved = True
        before, self.steps = self.steps, self.steps + sum(r.steps for r in new)
        if _due(self.config, before, self.steps):
            self.checkpoint()
        elif self.store is not None:
            self.store.settle()
        self.between = True

    def checkpoint(self, commit=True):
        """Sync the log, commit the pending rows (unless not ``commit``) and save the store."""
        if not self._unsaved:
            return
        if self.run_dir is not None:
            sync_rows(self.run_dir)
        if commit and self.db and self.pending:
            self.db.add_episodes(self.run_id, self.pending)
            self.pending = []
        if self.store is not None:
            self.store.save()
        self._unsaved = False
        self.saved = self.logged


def _expected(run, status, summary, rows):
    """(train episodes, fewest the store may hold, agent updates or None, where from) of
    a run's store: a complete run's summary says exactly; an interrupted run's store may
    be behind its log by the episodes since its last save (``_saved_by``)."""
    if status.get("status") == "complete" and summary is not None:
        episodes = summary["train_episodes"]
        return episodes, episodes, summary.get("agent_updates"), "summary.json"
    return sum(1 for r in rows if r.mode == "train"), _saved_by(rows, run.config), None, "episodes.jsonl"


def check_store(run, run_dir, identity, accept_loss=False, say=_quiet):
    """Open a run's store and check that it holds the run's own state.

    The store's recovery report is said, line by line; a store of another run is
    refused (``Store`` checks the identity); a state that is not the run's (episodes or
    updates other than the summary's, or behind the log) is refused unless
    ``accept_loss``. Returns (store or None, {"episodes", "expected", "from",
    "discarded", "loss"}).
    """
    if run.config.agent == registry.HEURISTIC:
        return None, None
    path = os.path.join(run_dir, "agent.store")
    if not any(os.path.exists(path + ext) for ext in ("", ".1", ".log")):
        raise ValueError("{} has no learned agent (agent.store is missing)".format(run_dir))
    _, status, summary = load_run(run_dir, accept_loss, say)
    episodes, least, updates, source = _expected(run, status, summary, read_rows(run_dir))
    store = _store(run, run_dir, identity)
    report = store.open()
    for d in report.discarded:
        if d["bytes"]:  # an empty file (a save killed as it began) lost nothing
            say("{}: recovery discarded {} bytes ({})".format(d["file"], d["bytes"], d["reason"]))
    got = run.agent.episodes
    loss = None
    if got > episodes:
        loss = "holds {} training episodes, more than the run's {} ({})".format(got, episodes, source)
    elif got < least:
        loss = "holds the state after {} of the run's {} training episodes ({}){}".format(
            got, episodes, source, "; nothing learned survived" if report.seq == 0 else "")
    elif updates is not None and got == episodes and run.agent.updates != updates:
        loss = "holds {} updates, not the run's {} (summary.json)".format(run.agent.updates, updates)
    if loss is not None:
        if not accept_loss:
            raise ValueError("{} {}: it is not the run's learned state; give --accept-loss to use it "
                             "anyway".format(path, loss))
        say("{} {}; used anyway (--accept-loss)".format(path, loss))
    check = {"episodes": got, "expected": episodes, "from": source, "discarded": report.discarded, "loss": loss}
    return store, check


def run_reward(run_dir, config, meta, given=None, say=_quiet):
    """The reward code a later command runs for a run directory (None: a built-in).

    The code named by ``config.json`` is never run from where it names: only the run's
    pinned copy (``reward.py``), and only if its sha256 is the one recorded at
    training. ``given`` (a ``RewardCode`` the user named with ``--reward``) replaces it.

    Raises:
        ValueError: the copy is missing or changed, or the config names code outside the run.
    """
    if given is not None:
        say("reward: {} (named with --reward)".format(given.spec))
        return given
    if not is_file_spec(config.reward):
        return None
    config_path = os.path.join(run_dir, "config.json")
    sha = meta.get("reward_sha256")
    pinned = os.path.join(run_dir, PINNED)
    fix = "it was not run; name the reward yourself with --reward FILE.py:FUNCTION"
    if sha is None:
        raise ValueError("{} names reward code outside the run ({}) with no pinned copy; {}".format(
            config_path, config.reward, fix))
    if not os.path.isfile(pinned):
        raise ValueError("{} (the run's pinned reward) is missing; {}".format(pinned, fix))
    function = config.reward.rsplit(":", 1)[1]
    try:
        code = RewardCode.from_file("{}:{}".format(pinned, function))
    except ValueError as e:
        raise ValueError("{}; {}".format(e, fix)) from None
    if code.sha256 != sha:
        raise ValueError("{} was changed after training (its sha256 is not the one in {}); {}".format(
            pinned, config_path, fix))
    say("reward: running the run's pinned copy {}:{} (sha256 {}, trained as {})".format(
        pinned, function, sha[:12], config.reward))
    return code


class Interrupted(KeyboardInterrupt):
    """A Ctrl-C that stopped a run: ``saved`` training episodes are in its store (all
    of them in its log), ``logged`` were played; a resume plays the rest again."""

    def __init__(self, run_dir, saved, logged):
        KeyboardInterrupt.__init__(self, "interrupted")
        self.run_dir, self.saved, self.logged = run_dir, saved, logged


class _Deferred:
    """Holds a Ctrl-C (SIGINT) until the episode being played ends, so that a simulated
    run saves everything it played; a second Ctrl-C interrupts at once. A robot run
    is interrupted at once (its motors must stop): the episode it cut is played again."""

    def __init__(self, active):
        # A process that ignores Ctrl-C (a sweep's worker, whose client decides; a job started
        # in the background) goes on ignoring it.
        self.active = active and threading.current_thread() is threading.main_thread() \
            and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN
        self.asked = False
        self._old = None

    def _handle(self, signum, frame):
        if self.asked:
            raise KeyboardInterrupt
        self.asked = True

    def __enter__(self):
        if self.active:
            self._old = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc):
        if self.active:
            signal.signal(signal.SIGINT, self._old)
        return False


def _resumed_rows(run, store, run_dir, rows):
    """The rows a resumed run keeps. The store is the truth about learning; the log is
    written first, so it may hold episodes the store did not save: the log is cut back
    to the store, and those episodes are played again, exactly as before, since their
    randomness and the restored agent are the same."""
    done = run.agent.episodes if store is not None else sum(1 for r in rows if r.mode == "train")
    kept = [r for r in rows if r.episode < done]
    write_rows(run_dir, kept)  # and without a torn last line
    return kept


def _constant(run):
    """(value, value) a reward file paid on every step of the episode just played, and
    of the run so far (``CheckedReward.constant``); (None, None) for a built-in."""
    return (None, None) if run.reward is None else run.reward.constant()


def _train_loop(run, keeper, rows, show_progress, say=_quiet):
    """Play the remaining episodes, each kept by ``keeper`` as it ends; returns the seconds taken.

    Raises:
        Interrupted: a Ctrl-C, after saving what was played (``_Deferred``).
    """
    config = run.config
    start = time.time()
    done = sum(1 for r in rows if r.mode == "train")
    steps = 0
    warned = False
    with _progress(show_progress) as bar, _Deferred(config.robot is None) as ctrl_c:
        bar_task = bar.add_task("{} {} seed {}".format(config.task, config.agent, config.seed),
                                total=config.episodes, completed=done, rate=0.0, ret=0.0)
        try:
            schedule = TestSchedule(config)
            for row in rows:
                schedule.feed(row)
            for episode in range(done, config.episodes):
                if config.time_limit_s and time.time() - start > config.time_limit_s:
                    break
                keeper.between = False
                new = []
                for mode in ("train", "test"):
                    if mode == "test" and not schedule.due():
                        break
                    row, trace = run.episode(episode, mode,
                                             record=keeper.run_dir is not None and run.records(episode, mode))
                    new.append(row)
                    schedule.feed(row)
                    if trace is not None:
                        write_trace(keeper.run_dir, config.task, episode, mode, trace, replace=run.superseded(mode))
                rows.extend(new)
                keeper.add(new)
                same = _constant(run)[0]
                if same is not None and not warned:  # once: a teacher's screen is not flooded
                    warned = True
                    say("warning: reward {} returned {} on every step of episode {}: it teaches nothing there "
                        "(does it read obs and action as docs/rewards.md says?)".format(run.reward.spec, same,
                                                                                       episode + 1))
                steps += sum(r.steps for r in new)
                bar.update(bar_task, advance=1, rate=steps / max(1e-9, time.time() - start), ret=new[0].ret)
                if ctrl_c.asked:
                    raise KeyboardInterrupt
        except KeyboardInterrupt:
            if keeper.between:  # not inside an episode: what was played is all kept
                keeper.checkpoint()
            raise Interrupted(keeper.run_dir, keeper.saved, keeper.logged) from None
    keeper.checkpoint(commit=False)  # the last rows go to the database with the summary
    same = _constant(run)[1]
    if same is not None:
        say("warning: reward {} returned {} on every one of the {} steps played: the agent learned nothing "
            "from it".format(run.reward.spec, same, run.reward.calls))
    return time.time() - start


def _has_store(run_dir):
    path = os.path.join(run_dir, "agent.store")
    return any(os.path.exists(path + ext) for ext in ("", ".1", ".log"))


def _refuse_taken(run_dir, config):
    """Refuse a fresh run of ``config`` into a directory that holds one, saying how to go on."""
    if os.path.isfile(os.path.join(run_dir, "config.json")):
        held, status, summary = load_run(run_dir)
        episodes = summary["train_episodes"] if summary else sum(1 for r in read_rows(run_dir) if r.mode == "train")
        if (held.task, held.agent) != (config.task, config.agent):
            raise ValueError("{} holds a run of {} with {} ({}, {}), not of {} with {}: give another --out, or "
                             "--restart to delete it".format(run_dir, held.task, held.agent, status.get("status"),
                                                             plural(episodes, "training episode"), config.task,
                                                             config.agent))
        raise ValueError("{} already holds a run ({}, {}); continue it with --resume, or start it afresh with "
                         "--restart (deletes it), or give another --out".format(
                             run_dir, status.get("status"), plural(episodes, "training episode")))
    if not holds_no_run(run_dir):
        foreign = foreign_files(run_dir)
        if foreign:
            raise ValueError("{} is not a run directory: it holds other files ({}); give another --out (a new "
                             "or empty folder)".format(run_dir, foreign))
        raise ValueError("{} holds part of a run but no config.json (a --restart cut short?); clear it with "
                         "--restart, or give another --out".format(run_dir))


class _Resume:
    """What a resume found in a run directory, before it trains: ``fresh`` (nothing of
    the run was saved: it starts again from nothing) or ``complete`` (the summary of a
    run that has all its episodes: nothing to do)."""

    def __init__(self, fresh=False, complete=None, before=None):
        self.fresh, self.complete, self.before = fresh, complete, before


def _plan_resume(run, run_dir, accept_loss, say):
    """Whether a resume of ``run`` starts from nothing, is already complete, or goes on
    (``_Resume``); said in one line, except going on (said once the log is cut back)."""
    config = run.config
    _, status, summary = load_run(run_dir)
    if summary is not None:  # written only after the run's last save: it has all its episodes
        done = summary["train_episodes"]
        if config.episodes < done:
            raise ValueError("{} is complete with {} training episodes; --episodes {} cannot undo them".format(
                run_dir, done, config.episodes))
        if config.episodes == done:
            if status.get("status") != "complete":  # stopped between its summary and its status
                atomic_json(os.path.join(run_dir, "status.json"), {"status": "complete"})
            say("{} is complete ({} training episodes); nothing was changed (give a larger --episodes to train "
                "on)".format(run_dir, done))
            return _Resume(complete=summary)
        return _Resume(before=summary)
    if config.agent != registry.HEURISTIC and not _has_store(run_dir):
        rows = read_rows(run_dir)
        logged = sum(1 for r in rows if r.mode == "train")
        if _saved_by(rows, config) and not accept_loss:
            raise ValueError("{} has no learned agent (agent.store is missing) although its log says it was "
                             "saved; give --accept-loss to start the run again from nothing".format(run_dir))
        say("{}: nothing was saved yet ({} logged, no store); the run starts again from episode 1 "
            "and plays them again{}".format(run_dir, plural(logged, "training episode"),
                                            "" if config.robot else ", with the same result"))
        return _Resume(fresh=True)
    return _Resume()


def plural(n, word):
    return "{} {}{}".format(n, word, "" if n == 1 else "s")


def _say_kept(run_dir, config, kept, logged, say):
    if kept == logged:
        say("{}: resumed after episode {}: all {} kept".format(run_dir, kept, plural(logged, "logged training episode")))
    else:
        say("{}: resumed after episode {}: kept {} of {} logged training episodes (what its store saved); "
            "episodes {}-{} are played again{}".format(run_dir, kept, kept, logged, kept + 1, logged,
                                                      "" if config.robot else ", with the same result"))


def train(config, run_dir=None, db=None, resume=False, show_progress=True, reward_code=None, accept_loss=False,
          say=_quiet, restart=False, on_rows=None, watched=False):
    """Train (and test) one run; returns its summary dict.

    Args:
        config: a ``RunConfig``.
        run_dir: where the run's files go (None: keep nothing on disk). One writer at a
            time: a second one is refused (``lock.py``).
        db: a ``results.ResultsDB`` to record the run in, or None.
        resume: continue the run in ``run_dir`` from its store (checked: ``check_store``),
            from wherever it stopped: its log is cut back to what the store saved; with
            no store saved yet (or no run at all in ``run_dir``) the run starts from
            nothing, said in one line; a complete run is left as it is (its summary
            returned).
        show_progress: draw a progress bar when stderr is a terminal.
        reward_code: the ``RewardCode`` of a reward file (a sweep sends it; a user's
            ``--reward`` on resume); on resume it must be the code the run was trained with.
        accept_loss: resume from a store that lost part of the run.
        say: prints one line (what was pinned, loaded, kept or discarded).
        restart: delete the run in ``run_dir`` and train afresh: only once the new
            run is built and the directory locked (``rundir.clear_run``).
        on_rows: called with each episode's rows (its training row and its test's) once
            they are logged; a batched run with a directory calls it once, with all its
            rows, at its end.
        watched: a live page follows the run, so with ``record="last"`` each greedy
            test is traced as it ends (the one before replaced), not only the run's last.

    Raises:
        ValueError: bad configuration, a reward function that fails, a run directory
            that holds another run (or none, with ``resume``), a store that is not the
            run's, a run directory another writer holds.
        Interrupted: a Ctrl-C; what was played is saved (a robot run: but the episode cut).
    """
    if resume and restart:
        raise ValueError("--resume continues a run, --restart deletes it: give one of them")
    if run_dir is not None and resume and (not os.path.isdir(run_dir) or holds_no_run(run_dir)):
        # Killed before it wrote its settings (or before it made its folder): nothing to lose.
        say("{}: nothing was saved yet ({}); the run starts from episode 1".format(
            run_dir, "no such folder" if not os.path.isdir(run_dir) else "stopped before it wrote its settings"))
        resume = False
    if config.engine == "batch":  # many seeds in lockstep: batch.py (one here)
        from ..engines.batch_line_follow import train_batch

        if restart and run_dir is not None and os.path.isdir(run_dir):
            Run(config, reward_code)  # refused here if it cannot be built, before anything is deleted
            with lock_dir(run_dir, "run directory {}".format(run_dir)):
                clear_run(run_dir)
        summary = train_batch([config], [run_dir], db, resume)[0]
        if on_rows is not None and run_dir is not None:
            on_rows(read_rows(run_dir))
        return summary
    if run_dir is None:
        return _train(Run(config, reward_code), None, db, False, show_progress, None, {}, say, on_rows=on_rows)
    if resume:
        if not os.path.isfile(os.path.join(run_dir, "config.json")):
            raise ValueError("no run to resume in {} (no config.json)".format(run_dir))
        saved, meta = read_config(run_dir)
        if reward_code is not None and meta.get("reward_sha256") not in (None, reward_code.sha256):
            raise ValueError("{} is not the reward {} was trained with (its sha256 differs); a resumed run "
                             "keeps its reward".format(reward_code.spec, run_dir))
        if reward_code is not None and is_file_spec(saved.reward):
            config = dataclasses.replace(config, reward=saved.reward)
        code = run_reward(run_dir, saved, meta, reward_code, say)
    else:
        code = reward_code
        meta = {"identity": new_identity(config)}
    run = Run(config, code)
    run.trace_each_test = watched
    if run.reward_code is not None:
        meta["reward_sha256"] = run.reward_code.sha256
    with lock_dir(run_dir, "run directory {}".format(run_dir)):
        if restart:
            check_clearable(run_dir)
        elif resume:
            check_dir(run_dir, config, resume)
        else:
            _refuse_taken(run_dir, config)
        store = None
        plan = _Resume()
        if resume:
            plan = _plan_resume(run, run_dir, accept_loss, say)
            if plan.complete is not None:
                run.close()
                return plan.complete
        if resume and not plan.fresh:
            store, _ = check_store(run, run_dir, meta.get("identity"), accept_loss, say)
            logged = sum(1 for r in read_rows(run_dir) if r.mode == "train")
            if store is not None and logged < run.agent.episodes:
                raise ValueError("{} holds {} training episodes but the store {}: episodes were lost from the log, "
                                 "so the run cannot be resumed as it was".format(
                                     os.path.join(run_dir, "episodes.jsonl"), logged, run.agent.episodes))
        return _train(run, run_dir, db, resume, show_progress, store, meta, say, plan, restart, on_rows)


def _pin(run_dir, code):
    path = os.path.join(run_dir, PINNED)
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write(code.source)
    os.replace(path + ".tmp", path)


def _totals(summary, store, before, resumed_at):
    """The run's seconds and store figures: this process's, plus those of the complete
    run it extended (``before``); after an interruption only those since the resume
    are known (``counted_from_episode`` says from where)."""
    seconds = summary["seconds"]
    figures = {"store_bytes_written": store.bytes_written, "store_write_calls": store.write_calls} if store else {}
    if before is not None:
        seconds = round(seconds + before.get("seconds", 0.0), 3)
        figures = {k: v + before.get(k, 0) for k, v in figures.items()}
        resumed_at = before.get("counted_from_episode")
    summary["seconds"] = seconds
    summary.update(figures)
    if resumed_at is not None:
        summary["counted_from_episode"] = resumed_at


def _train(run, run_dir, db, resume, show_progress, store, meta, say, plan=None, restart=False, on_rows=None):
    config = run.config
    plan = plan or _Resume()
    fresh = not resume or plan.fresh
    # The database first: if it cannot be written, the run directory is not touched.
    run_id = db.start_run(config.task, config.agent, config.seed, config.to_dict(), run_dir) if db else None
    rows = []
    keeper = None
    try:
        if restart and os.path.isdir(run_dir):
            clear_run(run_dir)
        if fresh and store is None:
            store = _open_store(run, run_dir, meta.get("identity"))
        if run_dir is not None:
            rows = prepare_dir(run_dir, config, resume, dict(meta, resolved=resolved(run)))
            if run.reward_code is not None:
                _pin(run_dir, run.reward_code)
        logged = sum(1 for r in rows if r.mode == "train")
        if resume:
            rows = [] if plan.fresh else _resumed_rows(run, store, run_dir, rows)
            if plan.fresh:
                write_rows(run_dir, rows)
            elif plan.before is None:
                _say_kept(run_dir, config, sum(1 for r in rows if r.mode == "train"), logged, say)
        resumed_at = None
        if resume and not plan.fresh and plan.before is None:
            resumed_at = sum(1 for r in rows if r.mode == "train") + 1
        if db and rows:
            db.add_episodes(run_id, rows)
        keeper = _Keeper(config, run_dir, db, run_id, store, rows, on_rows)
        seconds = _train_loop(run, keeper, rows, show_progress, say)
        summary = summarize(config, rows)
        summary["seconds"] = round(seconds, 3)
        if store is not None:
            summary["agent_updates"] = run.agent.updates
        _totals(summary, store, plan.before, resumed_at)
    except BaseException as e:
        # Ctrl-C (KeyboardInterrupt, or click's Abort) carries no message: name what it was.
        why = "interrupted (resume with --resume)" if isinstance(e, KeyboardInterrupt) else (
            str(e) or type(e).__name__)
        if run_dir is not None and os.path.isfile(os.path.join(run_dir, "status.json")):
            atomic_json(os.path.join(run_dir, "status.json"), {"status": "failed", "error": why})
        if db:
            db.fail_run(run_id, "{}: {}".format(type(e).__name__, e), keeper.pending if keeper else ())
        raise
    finally:
        run.close()
    if run_dir is not None:
        atomic_json(os.path.join(run_dir, "summary.json"), summary)
        atomic_json(os.path.join(run_dir, "status.json"), {"status": "complete"})
    if db:
        db.finish_run(run_id, summary, keeper.pending)
    return summary


def load_trained(run_dir, reward_code=None, accept_loss=False, say=_quiet, simulated=False, stored=True):
    """The run (``Run``) of a run directory, its agent loaded from the run's store and
    checked (``check_store``: ``run.store_check``); its reward the pinned copy, or
    ``reward_code`` (a user's ``--reward``). ``simulated``: a run trained on a robot is
    rebuilt over the simulator (to look at what it learned without driving the robot).
    ``stored=False``: the agent as it starts, for a run that has saved no store yet."""
    config, meta = read_config(run_dir)
    load_run(run_dir, accept_loss, say)
    code = run_reward(run_dir, config, meta, reward_code, say)
    if reward_code is not None:
        config = dataclasses.replace(config, reward=reward_code.spec)
    if simulated and config.robot is not None:
        robot_only = [o.name for o in task_spec(config.task).options if o.only == "robot"]
        config = dataclasses.replace(config, robot=None, task_params={
            k: v for k, v in config.task_params.items() if k not in robot_only})
    run = Run(config, code)
    if stored:
        _, run.store_check = check_store(run, run_dir, meta.get("identity"), accept_loss, say)
    return run


EVALUATION_EPISODES = 10 ** 6
"""Evaluation episodes are numbered from here, so their seeds differ from the run's own."""


def evaluate(run_dir, episodes=10, reward_code=None, accept_loss=False, say=_quiet):
    """Greedy test episodes of a run's learned agent (from its store, checked); returns a summary."""
    _, status, _ = load_run(run_dir, accept_loss, say)
    run = load_trained(run_dir, reward_code, accept_loss, say)
    try:
        rows = [run.episode(EVALUATION_EPISODES + k, "test")[0] for k in range(episodes)]
    finally:
        run.close()
    out = {"run_dir": run_dir, "status": status.get("status"), "episodes": episodes,
           "mean_steps": sum(r.steps for r in rows) / episodes,
           "mean_return": sum(r.ret for r in rows) / episodes}
    if run.store_check is not None:
        out["store"] = run.store_check
    out.update(run.spec.evaluate(rows))
    out["rows"] = [dict(r.metrics, steps=r.steps, **{"return": r.ret}) for r in rows]
    return out
