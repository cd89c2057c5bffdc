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

Every combination of list values, times every seed, is one run. Each run is recorded
by its worker in the results database (``results.ResultsDB``), so workers write to it
in parallel. By default runs go to local processes (standard library); with a Dask
scheduler address, or ``local-cluster``, they go to Dask workers. A run's result
depends only on its configuration, so every backend gives the same figures.
"""

import hashlib
import itertools
import json
import os

from .runconfig import RunConfig, sweepable

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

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
                configs += _expand(defaults, entry, seeds)
            except ValueError as e:
                raise ValueError("run {}: {}".format(i + 1, e)) from None
    except ValueError as e:
        raise ValueError("sweep spec {}: {}".format(path, e)) from None
    # Build one of each kind now, so a bad name or value fails before any run starts.
    from .trainer import Run

    seen = set()
    for config in configs:
        key = json.dumps(dict(config.to_dict(), seed=0), sort_keys=True)
        if key not in seen:
            seen.add(key)
            Run(config)
    return configs


def run_job(config_dict, db_path, out_dir=None):
    """One run in a worker: trains, records itself in the database, returns its summary
    (or the error, so that one failed run does not stop the sweep)."""
    from .results import ResultsDB
    from .trainer import train

    config = RunConfig.from_dict(config_dict)
    db = ResultsDB(db_path)
    run_dir = None
    if out_dir:
        digest = hashlib.sha1(json.dumps(config_dict, sort_keys=True).encode()).hexdigest()[:8]
        name = "{}-{}-{}-s{}".format(config.task, config.agent, digest, config.seed)
        run_dir = os.path.join(out_dir, name)
    try:
        return {"config": config_dict, "summary": train(config, run_dir, db, show_progress=False)}
    except Exception as e:
        return {"config": config_dict, "error": "{}: {}".format(type(e).__name__, e)}
    finally:
        db.close()


def run_sweep(spec_path, db_path, workers=None, scheduler=None, out_dir=None):
    """Run every configuration of a spec; returns the list of job results, in spec order.

    Args:
        workers: local processes (default: CPU count), or workers of a local cluster.
        scheduler: None for local processes, ``"local-cluster"`` to start a Dask
            LocalCluster, or a Dask scheduler address such as ``tcp://host:8786``.
    """
    configs = [c.to_dict() for c in load_spec(spec_path)]
    if scheduler is None:
        return run_local(configs, db_path, workers, out_dir)
    return _dask(configs, db_path, workers, scheduler, out_dir)


def _create(db_path):
    """Create the database and its schema once, before the workers race for it."""
    from .results import ResultsDB

    ResultsDB(db_path).close()


def run_local(configs, db_path, workers, out_dir):
    import concurrent.futures
    import multiprocessing

    _create(db_path)
    workers = workers or os.cpu_count() or 1
    if workers == 1:
        return [run_job(c, db_path, out_dir) for c in configs]
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
        return list(pool.map(run_job, configs, [db_path] * len(configs), [out_dir] * len(configs)))


def _dask(configs, db_path, workers, scheduler, out_dir):
    try:
        from dask.distributed import Client, LocalCluster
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
        _create(db_path)
        futures = client.map(run_job, configs, db_path=db_path, out_dir=out_dir, pure=False)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
