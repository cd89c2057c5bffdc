"""Sweeps: many runs from one spec file, on local processes or a Dask cluster.

A spec is TOML::

    task = "line-follow"
    episodes = 20
    seeds = 5                 # 0..4, or a list such as [0, 3, 7]
    reward = "forward-on-track"

    [[run]]
    agent = "linear-sarsa"
    params = { alpha = [0.05, 0.1], epsilon = 0.05 }   # a list is a grid axis
    task_params = { features = ["raw", "tiles"] }

Every combination of list values, times every seed, is one run. A run travels whole:
its configuration and its reward file's source (``rewards.RewardCode``, read once by
the client); a worker trains in a folder of its own and returns the rows, the summary
and, with ``--out``, the run directory's files; only the client writes the results
database (``results.ResultsDB``) and the run directories, so a worker in another
folder or on another machine uses none of its own files and writes none of the
client's. By default runs go to local processes (standard library); with a Dask
scheduler address, or ``local-cluster``, they go to Dask workers. A run's result
depends only on its configuration, so every backend gives the same figures. A
``[[run]]`` that names no ``engine`` gets ``engine_choice``'s "auto": its groups of
many seeds are marked ``engine = "batch"`` (their hashes say so) and each such group
is played by one worker on the batched engine (``run_batch_job``).

Each run has a hash of its configuration and reward source: a sweep run again into the
same database skips the runs already complete (saying so) and runs again, or with
``--out`` resumes from their directories, the ones left incomplete. One sweep at a
time writes a database (``lock.py``).

While a sweep runs, its live page (``brickrl watch DB``) reads every run's state from the
database: the runs not yet started are listed as queued (``ResultsDB.queue_runs``), and
a local worker reports each episode as it ends (``_Live``), which the client writes as
the run's episodes so far at most every ``LIVE_S``; the run's record replaces them when
it ends. Dask workers, and a batched group of seeds, report nothing until their runs end.

Faults: a Dask worker lost for good (Dask's ``KilledWorker``, after its retries) stops
the sweep with one line naming it and what the database keeps (the runs finished
before; a sweep run again runs the rest); a cluster without workers is said to be
waited for. A local sweep's workers watch their parent: killed however it is
(SIGTERM, SIGINT, SIGKILL), it leaves no worker behind (``PARENT_POLL_S``).
"""

import contextlib
import hashlib
import itertools
import json
import os
import shutil
import signal
import sqlite3
import threading
import time

from ..engines.choice import choose, group_key
from .lock import LOCK, lock_dir, lock_file
from .progress import runs_progress
from ..rewards import RewardCode, is_file_spec
from .rows import EpisodeRow
from .config import RunConfig, sweepable
from .rundir import check_files

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

PARENT_POLL_S = 0.5
"""How often a local worker checks that the sweep that started it still lives."""
LIVE_S = 0.5
"""How often the client writes the episodes its local workers reported."""
IDLE_SAY_S = 5.0
"""How long a Dask sweep waits with no worker before saying so."""
SPEC_KEYS = ("seeds", "run")
"""A spec's own keys; every other key is a ``RunConfig`` setting (``runconfig.sweepable``)."""


def _grid(mapping):
    keys = sorted(mapping)
    axes = [mapping[k] if isinstance(mapping[k], list) else [mapping[k]] for k in keys]
    return [dict(zip(keys, combo)) for combo in itertools.product(*axes)]


def _read(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ValueError("sweep spec not found: {}".format(path)) from None
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ValueError("sweep spec {} is not valid TOML: {}".format(path, e)) from None


def _seeds(spec):
    seeds = spec.get("seeds", 1)
    seeds = list(range(seeds)) if isinstance(seeds, int) and not isinstance(seeds, bool) else seeds
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) for s in seeds):
        raise ValueError("seeds must be a count or a non-empty list of ints")
    return seeds


def _expand(defaults, entry, seeds):
    """The configs of one ``[[run]]``: its settings over the spec's, a grid over every
    list in ``params`` and ``task_params``, times the seeds."""
    bad = sorted(set(entry) - set(sweepable()))
    if bad:
        raise ValueError("unknown keys {}".format(", ".join(bad)))
    settings = dict(defaults, **entry)
    if "agent" not in settings:
        raise ValueError("has no agent")
    for key in ("params", "task_params"):
        if not isinstance(settings.get(key, {}), dict):
            raise ValueError("{} must be a table such as {{ alpha = 0.1 }}".format(key))
    return [RunConfig.from_dict(dict(settings, params=params, task_params=task_params, seed=seed)).check()
            for params in _grid(settings.get("params", {}))
            for task_params in _grid(settings.get("task_params", {})) for seed in seeds]


def load_spec(path):
    """The run configurations of a spec file; ValueError for an unreadable or malformed one."""
    return [job.config for job in load_jobs(path)]


class Job:
    """One run of a sweep: its ``RunConfig``, its reward code (or None) and its hash."""

    def __init__(self, config, reward_code=None):
        self.config = config
        if reward_code is None and is_file_spec(config.reward):
            reward_code = RewardCode.from_file(config.reward)
        self.reward_code = reward_code
        text = json.dumps(config.to_dict(), sort_keys=True)
        if reward_code is not None:
            text += reward_code.sha256
        self.hash = hashlib.sha256(text.encode()).hexdigest()[:16]

    def name(self):
        """The run directory's name under ``--out``."""
        c = self.config
        return "{}-{}-{}-s{}".format(c.task, c.agent, self.hash[:8], c.seed)


def load_jobs(path):
    """The ``Job``s of a spec file, each reward file read once (from the current folder)."""
    spec = _read(path)
    unknown = sorted(set(spec) - set(sweepable()) - set(SPEC_KEYS))
    if unknown:
        raise ValueError("sweep spec {}: unknown keys {}".format(path, ", ".join(unknown)))
    if "task" not in spec or "run" not in spec:
        raise ValueError("sweep spec {}: missing {!r}".format(path, "task" if "task" not in spec else "run"))
    runs = spec["run"] if isinstance(spec["run"], list) else [spec["run"]]
    defaults = {k: v for k, v in spec.items() if k not in SPEC_KEYS}
    configs = []
    try:
        seeds = _seeds(spec)
        for i, entry in enumerate(runs):
            if not isinstance(entry, dict):
                raise ValueError("run {} is not a table".format(i + 1))
            try:
                expanded = _expand(defaults, entry, seeds)
            except ValueError as e:
                raise ValueError("run {}: {}".format(i + 1, e)) from None
            # A spec that names no engine gets the rule of the reproductions and the demo.
            configs += expanded if "engine" in dict(defaults, **entry) else choose(expanded, "auto")
    except ValueError as e:
        raise ValueError("sweep spec {}: {}".format(path, e)) from None
    codes = {}
    for config in configs:
        if is_file_spec(config.reward) and config.reward not in codes:
            codes[config.reward] = RewardCode.from_file(config.reward)
    return check_jobs([Job(c, codes.get(c.reward)) for c in configs])


def check_jobs(jobs):
    """Build one run of each kind now, so a bad name or value fails before any run starts."""
    from .run import Run

    seen = set()
    for job in jobs:
        key = json.dumps(dict(job.config.to_dict(), seed=0), sort_keys=True)
        if key not in seen:
            seen.add(key)
            Run(job.config, job.reward_code)
    return jobs


def _pack(folder):
    """{relative path: bytes} of a run directory (its lock excepted)."""
    files = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            rel = os.path.relpath(path, folder)
            if rel != LOCK and not rel.endswith(".tmp"):
                with open(path, "rb") as f:
                    files[rel] = f.read()
    return files


def _unpack(files, folder):
    for rel, data in files.items():
        parts = rel.replace("\\", "/").split("/")
        if os.path.isabs(rel) or ".." in parts:
            raise ValueError("a run's files name a path outside it: {!r}".format(rel))
        path = os.path.join(folder, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)


_live = None
"""Where this process's runs report their episodes as they end: a local worker's queue to
the client (``_start_worker``), the client's ``_Live`` for a run it plays itself, or None."""


class _Live:
    """The client's side of the runs' reports: each run shows as running with its episodes
    so far, written at most every LIVE_S (a report of a run already recorded is dropped)."""

    def __init__(self, db, jobs, out_dir):
        self.db, self.jobs, self.out_dir = db, {job.hash: job for job in jobs}, out_dir
        self.ids, self.rows, self.ended, self.written = {}, {}, set(), 0.0

    def put(self, report):
        """Keep one report, ``(hash, rows)`` (None: the run has started)."""
        job_hash, rows = report
        if job_hash not in self.ended and job_hash in self.jobs:
            self.rows.setdefault(job_hash, []).extend(rows or ())
        if time.time() - self.written >= LIVE_S:
            self.write()

    def write(self):
        for job_hash, rows in self.rows.items():
            if job_hash not in self.ids:
                job = self.jobs[job_hash]
                c = job.config
                run_dir = os.path.join(self.out_dir, job.name()) if self.out_dir else None  # a resumed run's
                run_dir = run_dir if run_dir and os.path.isdir(run_dir) else None
                self.ids[job_hash] = self.db.start_run(c.task, c.agent, c.seed, c.to_dict(), run_dir, job_hash)
            if rows:
                self.db.add_episodes(self.ids[job_hash], [tuple(r) for r in rows])
        self.rows, self.written = {}, time.time()

    def drain(self, reports):
        """Keep what a queue of reports holds now."""
        import queue

        while True:
            try:
                self.put(reports.get_nowait())
            except queue.Empty:
                return

    def end(self, job_hash):
        """The run is being recorded: what it reports from now on is not written."""
        self.ended.add(job_hash)
        self.rows.pop(job_hash, None)

    def abandon(self):
        """The sweep stops: a run started and not recorded is failed, so that nothing looks running."""
        for job_hash, run_id in self.ids.items():
            if job_hash not in self.ended:
                self.ended.add(job_hash)
                with contextlib.suppress(sqlite3.Error):  # a database that failed: the sweep's own error stands
                    self.db.fail_run(run_id, "interrupted: the sweep stopped before this run ended (run the "
                                             "sweep again to run it)")


def _report(job_hash, rows):
    if _live is not None:
        _live.put((job_hash, None if rows is None else [list(r) for r in rows]))


def run_job(job):
    """One run in a worker, in a temporary folder of its own: returns {"hash", "config",
    "summary" or "error", "rows", "files" (the run directory, if kept) and "notes"}.
    ``job`` is plain data: {"config", "hash", "reward" (``RewardCode.to_job``), "keep",
    "files" (a run directory to resume, or None)}; an error is returned, so that one
    failed run does not stop the sweep."""
    import tempfile

    from .results import Recorder
    from .trainer import train

    config = RunConfig.from_dict(job["config"])
    code = RewardCode.from_job(job["reward"])
    out = {"hash": job["hash"], "config": job["config"], "rows": [], "files": None, "notes": []}
    with tempfile.TemporaryDirectory(prefix="brickrl-run-") as tmp:
        run_dir = os.path.join(tmp, "run") if job["keep"] else None
        resume = bool(job.get("files"))
        recorder = Recorder()
        _report(job["hash"], None)

        def on_rows(rows):
            _report(job["hash"], rows)

        try:
            if resume:
                _unpack(job["files"], run_dir)
                try:
                    summary = train(config, run_dir, recorder, resume=True, show_progress=False, reward_code=code,
                                    say=out["notes"].append, on_rows=on_rows)
                except ValueError as e:
                    out["notes"].append("could not resume ({}); run again from the start".format(e))
                    shutil.rmtree(run_dir)
                    resume = False
            if not resume:
                summary = train(config, run_dir, recorder, show_progress=False, reward_code=code, on_rows=on_rows)
            out["summary"] = summary
        except Exception as e:
            out["error"] = "{}: {}".format(type(e).__name__, e)
        out["rows"] = [list(r) for r in recorder.episodes()]
        if run_dir is not None and os.path.isdir(run_dir):
            out["files"] = _pack(run_dir)
    return out


def run_batch_job(jobs):
    """Jobs of one configuration (but their seeds) marked ``engine="batch"``, played
    together on the batched engine in one worker: a list of ``run_job``'s results, in
    order. A batch run is played whole (it cannot resume), so a job's ``files`` are not used."""
    import tempfile

    from ..engines.batch_line_follow import train_batch
    from .results import Recorder

    outs = [{"hash": j["hash"], "config": j["config"], "rows": [], "files": None, "notes": []} for j in jobs]
    with tempfile.TemporaryDirectory(prefix="brickrl-batch-") as tmp:
        dirs = [os.path.join(tmp, str(i)) if j["keep"] else None for i, j in enumerate(jobs)]
        recorder = Recorder()
        try:
            summaries = train_batch([RunConfig.from_dict(j["config"]) for j in jobs], dirs, recorder)
        except Exception as e:
            for out in outs:
                out["error"] = "{}: {}".format(type(e).__name__, e)
            return outs
        for i, (out, summary, run_dir) in enumerate(zip(outs, summaries, dirs)):
            out["summary"] = summary
            out["rows"] = [list(r) for r in recorder.episodes(i + 1)]
            if run_dir is not None:
                out["files"] = _pack(run_dir)
    return outs


def _work(unit):
    """One unit of work in a worker: a batch group of job dicts, or one job; a list of results."""
    if unit[0]["config"].get("engine") == "batch":
        return run_batch_job(unit)
    return [run_job(job) for job in unit]


def _units(todo):
    """The job dicts to run, as units: each group of batch jobs together, every other job alone."""
    units, batches = [], {}
    for data in todo:
        config = RunConfig.from_dict(data["config"])
        if config.engine == "batch":
            if group_key(config) not in batches:
                batches[group_key(config)] = []
                units.append(batches[group_key(config)])
            batches[group_key(config)].append(data)
        else:
            units.append([data])
    return units


def run_sweep(spec_path, db_path, workers=None, scheduler=None, out_dir=None, say=None, on_run=None):
    """Run every configuration of a spec; returns the list of job results, in spec order
    (a run already complete in the database is {"hash", "config", "skipped": True, "summary"}).

    Args:
        workers: local processes (default: CPU count), or workers of a local cluster.
        scheduler: None for local processes, ``"local-cluster"`` to start a Dask
            LocalCluster, or a Dask scheduler address such as ``tcp://host:8786``.
        say: prints one line (runs skipped or resumed).
        on_run: called as ``on_run(config, hash, rows)`` with each run's ``EpisodeRow``s
            once it is recorded (a TensorBoard log), or None.
    """
    jobs = load_jobs(spec_path)
    return run_jobs(jobs, db_path, workers, out_dir, scheduler, say, on_run=on_run)


def run_local(configs, db_path, workers, out_dir, say=None):
    """Run ``RunConfig`` dicts on local processes into ``db_path`` (see ``run_jobs``)."""
    return run_jobs(check_jobs([Job(RunConfig.from_dict(c)) for c in configs]), db_path, workers, out_dir,
                    label="training", say=say)


def run_jobs(jobs, db_path, workers=None, out_dir=None, scheduler=None, say=None, label="sweep", on_run=None):
    """Run ``Job``s, skipping those complete in the database; the client alone writes
    the database and the run directories under ``out_dir``, holding both locks."""
    from .results import ResultsDB

    say = say or (lambda message: None)
    with contextlib.ExitStack() as stack:
        stack.enter_context(lock_file(db_path, "results database {}".format(db_path)))
        if out_dir:
            stack.enter_context(lock_dir(out_dir, "sweep output {}".format(out_dir)))
        db = ResultsDB(db_path)
        stack.callback(db.close)
        results, todo = _plan(jobs, db.by_hash(), out_dir, say)
        skipped = len(results)
        if skipped:
            say("{} of {} runs are already complete in {}: skipped".format(skipped, len(jobs), db_path))
        resumed = sum(1 for _, data in todo if data["files"])
        if resumed:
            say("{} incomplete runs resume from their directories in {}".format(resumed, out_dir))
        by_hash = {j.hash: j for j, _ in todo}
        db.queue_runs([(j.config.task, j.config.agent, j.config.seed, j.config.to_dict(), j.hash) for j, _ in todo])
        stack.callback(db.clear_queue)
        live = _Live(db, by_hash.values(), out_dir)
        done = 0
        with runs_progress(label, len(jobs), skipped) as bar:
            try:
                for unit in _execute(_units([data for _, data in todo]), workers, scheduler, say, live):
                    for result in unit:
                        live.end(result["hash"])
                        _record(db, result, out_dir, by_hash[result["hash"]])
                        if on_run is not None:
                            on_run(by_hash[result["hash"]].config, result["hash"],
                                   [EpisodeRow(*r) for r in result["rows"]])
                        results[result["hash"]] = result
                        done += 1
                        bar.advance()
            except WorkerLost as e:
                raise WorkerLost("{}; kept: {} of the {} runs to do, finished before, in {} (run the sweep again to "
                                 "run the rest)".format(e, done, len(todo), db_path)) from None
            finally:
                live.abandon()
        summaries = {r["config_hash"]: r["summary"] for r in db.runs(status="complete")}
        for result in results.values():
            if result.get("skipped"):
                result["summary"] = summaries[result["hash"]]
    return [results[job.hash] for job in jobs]


def _plan(jobs, known, out_dir, say):
    """The jobs' results so far (those ``known`` complete, marked skipped) and the
    (job, its worker's data) to run, an incomplete run's directory packed to resume from."""
    results, todo = {}, []
    for job in jobs:
        status, _ = known.get(job.hash, (None, None))
        if status == "complete":
            results[job.hash] = {"hash": job.hash, "config": job.config.to_dict(), "skipped": True}
            continue
        files = None
        if (status is not None and out_dir and job.config.engine != "batch"
                and os.path.isfile(os.path.join(out_dir, job.name(), "config.json"))):
            try:
                check_files(os.path.join(out_dir, job.name()))
                files = _pack(os.path.join(out_dir, job.name()))
            except ValueError as e:
                say("not resumed, run again from the start: {}".format(e))
        todo.append((job, {"config": job.config.to_dict(), "hash": job.hash, "keep": bool(out_dir),
                           "reward": job.reward_code.to_job() if job.reward_code else None, "files": files}))
    return results, todo


def _record(db, result, out_dir, job):
    """Write one finished run: its directory (replacing an old one whole), then its database rows."""
    config = job.config
    run_dir = None
    if out_dir and result["files"] is not None:
        run_dir = os.path.join(out_dir, job.name())
        tmp = run_dir + ".incoming"
        if os.path.exists(tmp):
            shutil.rmtree(tmp)
        _unpack(result["files"], tmp)
        if os.path.exists(run_dir):
            shutil.rmtree(run_dir)
        os.replace(tmp, run_dir)
    run_id = db.start_run(config.task, config.agent, config.seed, config.to_dict(), run_dir, job.hash)
    db.add_episodes(run_id, [tuple(r) for r in result["rows"]])
    if "error" in result:
        db.fail_run(run_id, result["error"])
    else:
        db.finish_run(run_id, result["summary"])
    result.pop("files")


class WorkerLost(RuntimeError):
    """A Dask worker was lost for good while running a sweep's unit."""


def _start_worker(parent, reports):
    """A local worker's start: its runs report to the client on ``reports`` (a queue), and
    a thread ends the worker once ``parent`` (the sweep's process) is gone, however it went
    (a SIGKILL runs no clean-up of its own). A terminal's Ctrl-C reaches the whole process
    group: the worker ignores it, and the client, which holds the database, stops the sweep."""
    global _live
    _live = reports
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _execute(units, workers, scheduler, say=None, live=None):
    """The results of each unit (``_units``) as it finishes: inline, on local processes or
    on Dask; the local runs' reports of their episodes go to ``live`` (a ``_Live``)."""
    global _live
    if not units:
        return
    if scheduler is not None:
        yield from _dask(units, workers, scheduler, say or (lambda message: None))
        return
    import concurrent.futures
    import multiprocessing

    workers = min(len(units), workers or os.cpu_count() or 1)
    if workers == 1:
        _live = live
        try:
            for unit in units:
                yield _work(unit)
        finally:
            _live = None
        return
    context = multiprocessing.get_context("spawn")
    reports = context.Queue()
    pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=_start_worker,
                                                  initargs=(os.getpid(), reports if live is not None else None))
    try:
        pending = {pool.submit(_work, unit) for unit in units}
        while pending:
            done, pending = concurrent.futures.wait(pending, LIVE_S, concurrent.futures.FIRST_COMPLETED)
            if live is not None:
                live.drain(reports)
                live.write()
            for future in done:
                yield future.result()
    except BaseException:
        # Interrupted (Ctrl-C, an error): the workers' runs are dropped, not waited for.
        pool.shutdown(wait=False, cancel_futures=True)
        for child in multiprocessing.active_children():
            child.terminate()
        raise
    pool.shutdown()


def _dask(units, workers, scheduler, say):
    try:
        from dask.distributed import Client, LocalCluster, wait
        from distributed.scheduler import KilledWorker
    except ImportError:
        raise ValueError("Dask is not installed: pip install 'brickrl[dask]'") from None
    cluster = None
    if scheduler == "local-cluster":
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as e:
            raise ValueError("cannot reach the Dask scheduler at {}: {}".format(scheduler, e)) from None
    try:
        futures = client.map(_work, units, pure=False)
        runs = {f.key: ", ".join("{task} {agent} seed {seed}".format(**job["config"]) for job in unit)
                for f, unit in zip(futures, units)}
        pending = set(futures)
        idle_since, said = time.time(), False
        while pending:
            try:
                done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:  # Dask's, a TimeoutError: nothing finished within the second
                done = set()
            for future in done:
                try:
                    yield future.result()
                except KilledWorker as e:
                    where = getattr(e.last_worker, "address", None) or "a worker"
                    raise WorkerLost("Dask worker {} was lost for good running {} (KilledWorker)".format(
                        where, runs.get(future.key, e.task))) from None
            if done or client.scheduler_info(n_workers=-1).get("workers"):
                idle_since, said = time.time(), False
            elif not said and time.time() - idle_since > IDLE_SAY_S:
                say("the Dask scheduler {} has no workers: waiting for one ({} units to run; Ctrl-C to "
                    "stop)".format(scheduler, len(pending)))
                said = True
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
