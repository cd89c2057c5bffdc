"""Reports: PNG plots and a JSON summary from a results database or a run directory.

``learning_curves.png``: per group of runs (same task, agent, parameters and reward,
any seed), the training return and the task's test figure (line-follow: progress of
the greedy lap, capped at one lap; beacon: greedy steps to the beacon) per episode,
as the mean over seeds with a 95% band. ``lap_steps.png`` (line-follow): greedy lap
steps of each group against the heuristic's (``arrived_steps.png`` for the beacon:
greedy steps to arrival). What each task plots is its ``TaskSpec``'s.
"""

import json
import os
import warnings

import numpy as np

from .results import ResultsDB
from .rundir import load_run, read_rows
from .stats import band, describe
from .tasks import task_spec


def pyplot():
    """matplotlib's pyplot on the Agg backend (files, no screen)."""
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
        rows = [row.flat() for row in read_rows(source)]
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


def _curve(ax, name, curves):
    """Mean over seeds with a 95% band; a heuristic (which does not learn) as one
    reference line, the mean over all its episodes."""
    values = [v for c in curves for v in c if v == v]
    if name.startswith("heuristic"):
        if values:
            ax.axhline(sum(values) / len(values), color="gray", linestyle="--", label=name)
        return
    n = min(len(c) for c in curves)
    if n == 0:
        return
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


def _task_row(row_axes, spec, groups):
    """One task's two panels (training return, greedy test figure); returns the groups' entries."""
    entries = []
    for name, runs_rows in sorted(groups.items()):
        train = [[r["return"] for r in rows if r["mode"] == "train"] for rows in runs_rows]
        test = [[spec.test_figure(r) for r in rows if r["mode"] == "test"] for rows in runs_rows]
        _curve(row_axes[0], name, train)
        _curve(row_axes[1], name, test)
        entry = {"task": spec.name, "group": name, "seeds": len(runs_rows)}
        if spec.success:
            last = [[r["steps"] for r in rows if r["mode"] == "test" and r.get(spec.success)] for rows in runs_rows]
            entry["greedy_{}_steps".format(spec.success)] = describe([s[-1] if s else None for s in last])
        entries.append(entry)
    row_axes[0].set(title="{}: training return".format(spec.name), xlabel="episode", ylabel="return")
    row_axes[1].set(title="{}: greedy test".format(spec.name), xlabel="episode", ylabel=spec.test_label)
    for ax in row_axes:
        ax.grid(alpha=0.3)
    # One legend per task, under its row, so that it never covers a curve.
    handles, names = row_axes[1].get_legend_handles_labels()
    row_axes[0].legend(handles, names, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.18), ncol=2,
                       frameon=False)
    return entries


def _success_chart(plt, spec, entries, out_dir):
    """``{success}_steps.png``: each group's last successful greedy test (lap, arrival)."""
    key = "greedy_{}_steps".format(spec.success)
    shown = [g for g in entries if g[key]["n"]]
    if not shown:
        return
    names = [g["group"] for g in shown]
    fig, ax = plt.subplots(figsize=(11, 1.5 + 0.5 * len(names)))
    medians = [g[key]["median"] for g in shown]
    errors = [[m - g[key]["q1"] for m, g in zip(medians, shown)],
              [g[key]["q3"] - m for m, g in zip(medians, shown)]]
    ax.barh(names, medians, xerr=errors, color=["tab:gray" if n.startswith("heuristic") else "tab:blue"
                                                  for n in names])
    ax.set(xlabel="greedy {} steps (median, interquartile range)".format(spec.success),
           title="{}: {} steps".format(spec.name, spec.success))
    ax.tick_params(axis="y", labelsize=7)
    fig.subplots_adjust(left=0.45, right=0.97, bottom=0.2)
    fig.savefig(os.path.join(out_dir, "{}_steps.png".format(spec.success)), dpi=110)
    plt.close(fig)


def report(source, out_dir):
    """Write the plots and ``report.json`` for ``source``; returns the report dict."""
    runs = load_source(source)
    if not runs:
        raise ValueError("{} holds no complete runs to report".format(source))
    plt = pyplot()
    os.makedirs(out_dir, exist_ok=True)
    by_task = {}
    for config, rows in runs:
        by_task.setdefault(config["task"], {}).setdefault(label(config), []).append(rows)
    specs = [task_spec(t) for t in sorted(by_task)]
    fig, axes = plt.subplots(len(specs), 2, figsize=(11, 5.5 * len(specs)), squeeze=False)
    summary = {"groups": []}
    for row_axes, spec in zip(axes, specs):
        summary["groups"] += _task_row(row_axes, spec, by_task[spec.name])
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "learning_curves.png"), dpi=110)
    plt.close(fig)
    for spec in specs:
        if spec.success:
            _success_chart(plt, spec, [g for g in summary["groups"] if g["task"] == spec.name], out_dir)
    with open(os.path.join(out_dir, "report.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return summary
