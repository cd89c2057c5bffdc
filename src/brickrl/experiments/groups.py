"""Many runs at once, grouped by name: how the reproductions and the demo run their jobs.

``run_all`` plays (name, RunConfig) jobs in local processes (``sweep.run_local``), or, for
groups of many seeds of one configuration, on the batched engine (``batch.py``), records
them in one results database, and returns each name's runs with their episode rows.
"""

import dataclasses
import json
import os

from . import batch
from .results import ResultsDB
from .rows import EpisodeRow
from .sweep import run_local

BATCH_SEEDS = 256
"""From this many seeds of one configuration, ``engine="auto"`` plays them on the batched
engine: on the 2-core build machine the lockstep loop passes two workers of the fused
scalar loop (about 4 us per step each) at a few hundred robots (README, Simulator speed)."""


def _batched(jobs, engine):
    """The jobs with each group of seeds the batched engine is to play marked
    ``engine="batch"``; and those groups, as lists of configs."""
    if engine == "scalar":
        return jobs, []
    groups = {}
    for _, config in jobs:
        groups.setdefault(json.dumps(dict(config.to_dict(), seed=0), sort_keys=True), []).append(config)
    chosen = {key for key, configs in groups.items()
              if (engine == "batch" or len(configs) >= BATCH_SEEDS) and batch.supports(configs[0])}
    marked = []
    for name, config in jobs:
        key = json.dumps(dict(config.to_dict(), seed=0), sort_keys=True)
        marked.append((name, dataclasses.replace(config, engine="batch") if key in chosen else config))
    by_key = {}
    for _, config in marked:
        if config.engine == "batch":
            by_key.setdefault(json.dumps(dict(config.to_dict(), seed=0), sort_keys=True), []).append(config)
    return marked, list(by_key.values())


def run_all(jobs, out_dir, workers, runs_dir=None, engine="auto"):
    """Run (name, RunConfig) jobs; returns {name: [(config, EpisodeRows), ...]} in seed
    order. With ``runs_dir``, each run's directory is kept there. ``engine``: "scalar",
    "batch" (every group the batched engine supports) or "auto" (groups of at least
    ``BATCH_SEEDS`` seeds)."""
    os.makedirs(out_dir, exist_ok=True)
    db_path = os.path.join(out_dir, "results.db")
    if os.path.exists(db_path):
        raise ValueError("{} already holds results; choose another --out".format(db_path))
    jobs, groups = _batched(jobs, engine)
    scalar = [c.to_dict() for _, c in jobs if c.engine != "batch"]
    results = run_local(scalar, db_path, workers, runs_dir) if scalar else []
    if groups:
        db = ResultsDB(db_path)
        try:
            for configs in groups:
                dirs = [os.path.join(runs_dir, "{}-{}-batch-s{}".format(c.task, c.agent, c.seed)) if runs_dir
                        else None for c in configs]
                batch.train_batch(configs, dirs, db)
        finally:
            db.close()
    failed = [r["error"] for r in results if "error" in r]
    if failed:
        raise RuntimeError("{} of {} runs failed; first: {}".format(len(failed), len(results), failed[0]))
    db = ResultsDB(db_path)
    by_config = {}
    for run in db.runs(status="complete"):
        by_config[json.dumps(run["config"], sort_keys=True)] = [EpisodeRow.from_flat(e) for e in db.episodes(run["id"])]
    db.close()
    grouped = {}
    for name, config in jobs:
        grouped.setdefault(name, []).append((config, by_config[json.dumps(config.to_dict(), sort_keys=True)]))
    return grouped
