"""One command per paper result: ``brickrl reproduce NAME``.

Each reproduction runs its configurations over seeds (in parallel local processes),
records every run in ``OUT/results.db``, draws the report plots in ``OUT``, and
returns a JSON-ready dict whose fields the README documents.
"""

import dataclasses
import json
import os

from . import batch, registry
from .report import report
from .results import ResultsDB
from .rows import EpisodeRow, split
from .runconfig import RunConfig
from .stats import describe
from .sweep import run_local
from .tasks import task_spec
from .taskview import make_task

PAPER_AGENT = {"alpha": 0.1, "gamma": 0.9, "epsilon": 0.05, "init_scale": 0.01}
LINE_VARIANTS = (
    # (name, agent, params, task_params, reward)
    ("paper", "linear-sarsa", PAPER_AGENT, {}, "forward-on-track"),
    ("paper-on-track", "linear-sarsa", PAPER_AGENT, {}, "on-track"),
    ("traces", "linear-sarsa", dict(PAPER_AGENT, lam=0.8), {}, "forward-on-track"),
    ("tiles", "linear-sarsa", dict(PAPER_AGENT, alpha=0.05, lam=0.8, trace="replacing"),
     {"features": "tiles"}, "forward-on-track"),
)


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


def line_seed(rows, heuristic_steps):
    """One line-follow seed's figures (its task spec's summary) and its final greedy
    lap over the heuristic's."""
    out = task_spec("line-follow").summarize(*split(rows))
    final = out["final_test_lap_steps"]
    out["ratio_to_heuristic"] = final / heuristic_steps if final else None
    return out


def vamplew_line(seeds=20, episodes=30, out_dir="reproduce-vamplew-line", workers=None, engine="auto"):
    """Vamplew's line follower (Section 5.2, Table 1): every variant over ``seeds``.

    Fields: ``heuristic_lap_steps`` (mean over seeds); per variant, ``per_seed`` (first
    training and first greedy test episode with a lap, 1-based; the first and the final
    greedy lap steps; ratio of the final greedy lap to the heuristic; mean true
    progress of training episodes; training episodes that ended going backwards), and
    ``stats`` of each figure (median, quartiles, bootstrap 95% CI of the median, n),
    ``success_rate`` (seeds with a greedy lap within the budget) and ``paper`` (Table
    1's figures for comparison). ``engine``: see ``run_all``; batched variants say so in
    their ``config``.
    """
    jobs = [("heuristic", RunConfig("line-follow", registry.HEURISTIC, episodes=1, seed=s))
            for s in range(seeds)]
    for name, agent, params, task_params, reward in LINE_VARIANTS:
        jobs += [(name, RunConfig("line-follow", agent, episodes=episodes, seed=s, params=params,
                                  task_params=task_params, reward=reward)) for s in range(seeds)]
    grouped = run_all(jobs, out_dir, workers, engine=engine)
    heuristic = [rows[-1].steps for _, rows in grouped.pop("heuristic")]
    heuristic_steps = sum(heuristic) / len(heuristic)
    out = {"seeds": seeds, "episodes": episodes, "heuristic_lap_steps": heuristic_steps,
           "paper": {"first_lap_episode": "12-17", "greedy_lap_steps": 1710, "heuristic_lap_steps": 2300,
                     "ratio": 0.74}, "variants": {}}
    for name, runs in grouped.items():
        per_seed = [line_seed(rows, heuristic_steps) for _, rows in runs]
        keys = per_seed[0].keys()
        out["variants"][name] = {
            "config": runs[0][0].to_dict(),
            "per_seed": per_seed,
            "stats": {k: describe([p[k] for p in per_seed]) for k in keys},
            "success_rate": sum(1 for p in per_seed if p["first_test_lap_episode"]) / len(per_seed),
        }
    out["report"] = report(os.path.join(out_dir, "results.db"), out_dir)
    return out


def soq_beacon(seeds=10, episodes=1000, out_dir="reproduce-soq-beacon", workers=None, test_every=2,
               window=10):
    """Q-learning (uniform and untried-first exploration) against SOQ and the heuristic
    on the beacon task, per episode and on the robot's clock: see ``soq_beacon``."""
    from .soq_beacon import soq_beacon as run

    return run(seeds=seeds, episodes=episodes, out_dir=out_dir, workers=workers, test_every=test_every,
               window=window)


def soq_storage(seeds=1, episodes=50, out_dir="reproduce-soq-storage"):
    """The storage experiment (``experiments.storage``) at the beacon task's size.

    Fields: ``runs`` per seed, each ``storage_experiment``'s result (per strategy and
    episode: bytes, write calls, simulated seconds per cost preset; ``ratios`` of the
    journal to the whole rewrite), and ``table_bytes`` of Q-learning and SOQ.
    """
    from .storage import registry_agents, storage_experiment

    results = []
    for seed in range(seeds):
        task, options = make_task("beacon", seed)
        make = registry_agents(task.n_states, task.n_actions, alpha=0.2, gamma=0.95, epsilon=0.1)
        results.append(storage_experiment(make, task, episodes=episodes, seed=seed,
                                          max_steps=options["max_steps"]))
    out = {"seeds": seeds, "episodes": episodes, "runs": results, "table_bytes": results[0]["table_bytes"]}
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "soq-storage.json"), "w") as f:
            json.dump(out, f, indent=2)
    return out


def vamplew_walk(seeds=20, episodes=100, out_dir="reproduce-vamplew-walk"):
    """Vamplew's walker (Sections 3.1, 5.1, 6): see ``vamplew_walk.reproduce_vamplew_walk``
    for the fields; written to ``OUT/vamplew-walk.json`` when ``out_dir`` is given."""
    from .vamplew_walk import reproduce_vamplew_walk

    out = reproduce_vamplew_walk(seeds=seeds, episodes=episodes)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "vamplew-walk.json"), "w") as f:
            json.dump(out, f, indent=2)
    return out


def _fmt(stats, digits=0):
    """Median [quartiles], and ``n=k/n`` when some seeds have no figure (left out of it)."""
    if stats["median"] is None:
        return "- (n=0/{})".format(stats["n"])
    text = "{:.{d}f} [{:.{d}f}-{:.{d}f}]".format(stats["median"], stats["q1"], stats["q3"], d=digits)
    return text + (" n={}/{}".format(stats["n_value"], stats["n"]) if stats["n_missing"] else "")


def format_line(result):
    """vamplew-line as a short text table (medians [quartiles] over seeds)."""
    lines = ["vamplew-line: {} seeds x {} episodes; heuristic lap {:.0f} steps (paper: ~2300)".format(
        result["seeds"], result["episodes"], result["heuristic_lap_steps"])]
    lines.append("{:<16} {:>8} {:>16} {:>20} {:>18} {:>14}".format(
        "variant", "success", "first test lap", "final lap steps", "x heuristic", "train progress"))
    for variant, v in result["variants"].items():
        st = v["stats"]
        lines.append("{:<16} {:>8.0%} {:>16} {:>20} {:>18} {:>14}".format(
            variant, v["success_rate"], _fmt(st["first_test_lap_episode"]), _fmt(st["final_test_lap_steps"]),
            _fmt(st["ratio_to_heuristic"], 2), _fmt(st["mean_train_progress"], 2)))
    lines.append("paper (Table 1): first lap in training around episode 12-17, greedy lap 1710 steps, x0.74")
    return "\n".join(lines)


def format_beacon(result):
    """soq-beacon as a short text table."""
    from .soq_beacon import format_beacon as text

    return text(result)


def format_storage(result):
    from .storage import format_report

    return "\n".join(format_report(r) for r in result["runs"])


def format_walk(result):
    from .vamplew_walk import format_walk as walk

    return walk(result)


REPRODUCTIONS = {
    "vamplew-line": (vamplew_line, format_line),
    "vamplew-walk": (vamplew_walk, format_walk),
    "soq-beacon": (soq_beacon, format_beacon),
    "soq-storage": (soq_storage, format_storage),
}
"""name -> (the reproduction, its text summary)."""
