"""Many runs at once, grouped by name: how the reproductions and the demo run their jobs.

``run_all`` plays (name, RunConfig) jobs as a sweep does (``sweep.run_local``: local
worker processes, a group of seeds on the batched engine where ``engine_choice``
picks it), records them in one results database, and returns each name's runs with
their episode rows. Run again into the same folder, it skips the runs already complete
in its database (a repeat finishes at once, a cut-short one runs the rest, other
options add their runs beside the ones there): a run's result depends only on its
configuration.
"""

import json
import os

from ..engines.choice import choose
from .results import ResultsDB
from .rows import EpisodeRow
from .sweep import run_local


def run_all(jobs, out_dir, workers, runs_dir=None, engine="auto", say=None):
    """Run (name, RunConfig) jobs; returns {name: [(config, EpisodeRows), ...]} in seed
    order, each config as it ran (``engine="batch"`` for a batched group). With
    ``runs_dir``, each run's directory is kept there. ``engine``: "scalar", "batch"
    (every group the batched engine supports) or "auto" (``engine_choice.choose``).
    ``say`` prints one line (the runs skipped as complete)."""
    os.makedirs(out_dir, exist_ok=True)
    db_path = os.path.join(out_dir, "results.db")
    names = [name for name, _ in jobs]
    configs = choose([config for _, config in jobs], engine)
    results = run_local([c.to_dict() for c in configs], db_path, workers, runs_dir, say)
    failed = [r["error"] for r in results if "error" in r]
    if failed:
        raise RuntimeError("{} of {} runs failed; first: {}".format(len(failed), len(results), failed[0]))
    db = ResultsDB(db_path)
    by_config = {}
    for run in db.runs(status="complete"):
        by_config[json.dumps(run["config"], sort_keys=True)] = [EpisodeRow.from_flat(e) for e in db.episodes(run["id"])]
    db.close()
    grouped = {}
    for name, config in zip(names, configs):
        grouped.setdefault(name, []).append((config, by_config[json.dumps(config.to_dict(), sort_keys=True)]))
    return grouped


def own_runs(grouped):
    """``run_all``'s runs as (config dict, episode dicts), for ``report.plots.report_runs``:
    the report of these jobs alone, whatever else their database holds."""
    return [(config.to_dict(), [row.flat() for row in rows])
            for runs in grouped.values() for config, rows in runs]
