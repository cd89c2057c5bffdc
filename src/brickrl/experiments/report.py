"""Reports: PNG plots and a JSON summary from a results database or a run directory.

``learning_curves.png``: per group of runs (same task, agent, parameters and reward,
any seed), the training return and the task's test figure (line-follow: progress of
the greedy lap, capped at one lap; beacon: greedy steps to the beacon) per episode,
as the mean over seeds with a 95% band. ``lap_steps.png`` (line-follow): greedy lap
steps of each group against the heuristic's.
"""

import json
import os
import warnings

import numpy as np

from .results import ResultsDB
from .rundir import load_run, read_rows
from .stats import band, describe


def _plt():
    try:
        import matplotlib
    except ImportError:
        raise ValueError("plots need matplotlib: pip install matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def label(config):
    """A short name for a group of runs."""
    parts = [config["agent"]]
    parts += ["{}={}".format(k, v) for k, v in sorted(config.get("params", {}).items())]
    parts += ["{}={}".format(k, v) for k, v in sorted(config.get("task_params", {}).items())]
    if config.get("reward"):
        parts.append(str(config["reward"]))
    return " ".join(parts)


def load_source(source):
    """Runs (config dict, episode dicts) from a database file or a run directory."""
    if os.path.isdir(source):
        config, status, _ = load_run(source)
        rows = [{"episode": e, "mode": m, "return": r, "steps": s, **x} for e, m, r, s, x in read_rows(source)]
        return [(config.to_dict(), rows)]
    if not os.path.isfile(source):
        raise ValueError("no results database or run directory at {}".format(source))
    with open(source, "rb") as f:
        if f.read(16) != b"SQLite format 3\x00":
            raise ValueError("{} is neither a run directory nor a results database".format(source))
    db = ResultsDB(source)
    try:
        return [(r["config"], db.episodes(r["id"])) for r in db.runs(status="complete")]
    finally:
        db.close()


def _test_figure(task, row):
    """The figure a greedy test is plotted by; NaN where a real robot could not tell."""
    if task == "line-follow":
        return float("nan") if row["progress"] is None else min(1.0, max(0.0, row["progress"]))
    if task == "walker":
        return row["speed_mm_s"]
    return row["steps"] if row["arrived"] else float("nan")


def report(source, out_dir):
    """Write the plots and ``report.json`` for ``source``; returns the report dict."""
    runs = load_source(source)
    if not runs:
        raise ValueError("{} holds no complete runs to report".format(source))
    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    groups = {}
    for config, rows in runs:
        groups.setdefault((config["task"], label(config)), []).append(rows)
    tasks = sorted(set(t for t, _ in groups))
    fig, axes = plt.subplots(len(tasks), 2, figsize=(11, 5.5 * len(tasks)), squeeze=False)
    summary = {"groups": []}
    for row_axes, task in zip(axes, tasks):
        for (t, name), runs_rows in sorted(groups.items()):
            if t != task:
                continue
            train = [[r["return"] for r in rows if r["mode"] == "train"] for rows in runs_rows]
            test = [[_test_figure(task, r) for r in rows if r["mode"] == "test"] for rows in runs_rows]
            entry = {"task": task, "group": name, "seeds": len(runs_rows)}
            for ax, curves in ((row_axes[0], train), (row_axes[1], test)):
                n = min(len(c) for c in curves)
                values = [v for c in curves for v in c if v == v]
                if name.startswith("heuristic") and values:
                    # It does not learn: one reference line, the mean over all its episodes.
                    ax.axhline(sum(values) / len(values), color="gray", linestyle="--", label=name)
                    continue
                if n == 0:
                    continue
                trimmed = np.array([c[:n] for c in curves], dtype=float)
                mean, low, high = band(trimmed)
                # The normal band is clipped to what the seeds actually reached.
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    low = np.fmax(low, np.nanmin(trimmed, axis=0))
                    high = np.fmin(high, np.nanmax(trimmed, axis=0))
                xs = list(range(1, n + 1))
                ax.plot(xs, mean, label=name)
                ax.fill_between(xs, low, high, alpha=0.2)
            laps = [[r["steps"] for r in rows if r["mode"] == "test" and r.get("lap")] for rows in runs_rows]
            if task == "line-follow":
                entry["greedy_lap_steps"] = describe([l[-1] if l else None for l in laps])
            summary["groups"].append(entry)
        row_axes[0].set(title="{}: training return".format(task), xlabel="episode", ylabel="return")
        row_axes[1].set(title="{}: greedy test".format(task), xlabel="episode",
                        ylabel={"line-follow": "lap progress", "walker": "speed (mm/s)"}.get(task, "steps to beacon"))
        for ax in row_axes:
            ax.grid(alpha=0.3)
        # One legend per task, under its row, so that it never covers a curve.
        handles, names = row_axes[1].get_legend_handles_labels()
        row_axes[0].legend(handles, names, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.18), ncol=2,
                           frameon=False)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "learning_curves.png"), dpi=110)
    plt.close(fig)
    line = [g for g in summary["groups"] if g["task"] == "line-follow" and g["greedy_lap_steps"]["n"]]
    if line:
        names = [g["group"] for g in line]
        fig, ax = plt.subplots(figsize=(11, 1.5 + 0.5 * len(names)))
        medians = [g["greedy_lap_steps"]["median"] for g in line]
        errors = [[m - g["greedy_lap_steps"]["q1"] for m, g in zip(medians, line)],
                  [g["greedy_lap_steps"]["q3"] - m for m, g in zip(medians, line)]]
        ax.barh(names, medians, xerr=errors, color=["tab:gray" if n.startswith("heuristic") else "tab:blue"
                                                      for n in names])
        ax.set(xlabel="greedy lap steps (median, interquartile range)", title="line-follow: lap steps")
        ax.tick_params(axis="y", labelsize=7)
        fig.subplots_adjust(left=0.45, right=0.97, bottom=0.2)
        fig.savefig(os.path.join(out_dir, "lap_steps.png"), dpi=110)
        plt.close(fig)
    with open(os.path.join(out_dir, "report.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return summary
