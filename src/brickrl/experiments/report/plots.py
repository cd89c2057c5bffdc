"""Reports: PNG plots and a JSON summary from a results database or a run directory.

``learning_curves.png``: per group of runs (same task, agent, parameters and reward,
any seed), the training return per training episode and the task's test figure
(line-follow: progress of the greedy lap, capped at one lap, below 0 backwards; beacon: greedy steps to
the beacon) at the training episode each greedy test followed, as the mean over
seeds with a 95% band; episodes are numbered from 1, as everywhere brickrl shows
them. ``lap_steps.png`` (line-follow): the steps of each group's final greedy test,
over the seeds whose final test lapped, against the heuristic's
(``arrived_steps.png`` for the beacon: arrived), each bar saying how many of its
seeds succeeded; a group none of whose seeds succeeded is shown as such, not left
out. ``report.json`` holds those figures and each run's summary figures
(``per_seed``: the beacon's ``test_arrival_rate``, ...). What each task plots is its
``TaskSpec``'s.

A group counts distinct seeds: if a database holds one seed twice (a sweep run twice
by an older brickrl), its newest complete run is the one kept, and ``runs`` says so.
The legend has a row of its own sized to the number of groups, so that many groups
never squeeze the panels.
"""

import json
import os
import warnings

import numpy as np

from ..runs.results import ResultsDB
from ..runs.rundir import load_run, read_rows
from .stats import band, describe
from ..tasks import task_spec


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


def load_source(source, accept_loss=False, say=None):
    """Runs (config dict, episode dicts), oldest first, from a database file or a run directory."""
    if os.path.isdir(source):
        config, status, summary = load_run(source, accept_loss, say)
        rows = read_rows(source)
        if summary is not None:  # a log longer than its summary (--accept-loss): the summary's rows
            rows = rows[:summary["train_episodes"] + summary["test_episodes"]]
        rows = [row.flat() for row in rows]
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


def _curve(ax, name, curves, at=None):
    """Mean over seeds with a 95% band, at episodes ``at`` (default 1, 2, ...); a
    heuristic (which does not learn) as one reference line, the median over all its
    episodes (as the success chart shows it)."""
    values = [v for c in curves for v in c if v == v]
    if name.startswith("heuristic"):
        if values:
            ax.axhline(float(np.median(values)), color="gray", linestyle="--", label=name + " (median)")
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
    xs = list(at[:n]) if at is not None else list(range(1, n + 1))
    ax.plot(xs, mean, label=name)
    ax.fill_between(xs, low, high, alpha=0.2)


def _task_row(row_axes, legend_ax, spec, groups):
    """One task's two panels (training return, greedy test figure) and its legend;
    returns the groups' entries. ``groups``: name -> {seed: rows} (distinct seeds)."""
    entries = []
    tested_after = set()
    for name, by_seed in sorted(groups.items()):
        seeds = sorted(by_seed["seeds"].items())
        runs_rows = [rows for _, rows in seeds]
        train = [[r["return"] for r in rows if r["mode"] == "train"] for rows in runs_rows]
        test = [[spec.test_figure(r) for r in rows if r["mode"] == "test"] for rows in runs_rows]
        # A greedy test is plotted at the training episode it followed (numbered from 1),
        # when the seeds were tested after the same ones.
        after = [tuple(r["episode"] + 1 for r in rows if r["mode"] == "test") for rows in runs_rows]
        n = min(len(a) for a in after) if after else 0
        same = len(set(a[:n] for a in after)) <= 1
        tested_after.add(same)
        _curve(row_axes[0], name, train)
        _curve(row_axes[1], name, test, after[0] if same and after else None)
        entry = {"task": spec.name, "group": name, "seeds": len(runs_rows), "runs": by_seed["runs"]}
        if spec.success:
            final = [[r for r in rows if r["mode"] == "test"][-1:] for rows in runs_rows]
            entry["greedy_{}_steps".format(spec.success)] = describe(
                [f[0]["steps"] if f and f[0].get(spec.success) else None for f in final])
        entry["per_seed"] = [dict(_figures(spec, rows), seed=seed) for seed, rows in seeds]
        entries.append(entry)
    row_axes[0].set(title="{}: training return".format(spec.name), xlabel="training episode", ylabel="return")
    row_axes[1].set(title="{}: greedy test".format(spec.name), ylabel=spec.test_label,
                    xlabel="training episode the test followed" if all(tested_after) else "greedy test (count)")
    for ax in row_axes:
        ax.grid(alpha=0.3)
    handles, names = row_axes[1].get_legend_handles_labels()
    legend_ax.axis("off")
    if handles:
        legend_ax.legend(handles, names, fontsize=7, loc="upper left", ncol=2, frameon=False)
    return entries


def _figures(spec, rows):
    """A run's summary figures (``TaskSpec.summarize``: the beacon's ``test_arrival_rate``, ...)."""
    from ..runs.rows import EpisodeRow, split

    return spec.summarize(*split([EpisodeRow.from_flat(r) for r in rows]))


def _success_chart(plt, spec, entries, out_dir):
    """``{success}_steps.png``: each group's final greedy test where it succeeded (lap,
    arrival): the median over the seeds whose final test succeeded, with how many did;
    a group with none is labelled so."""
    key = "greedy_{}_steps".format(spec.success)
    if not entries:
        return
    names = ["{} ({} of {} succeeded)".format(g["group"], g[key]["n_value"], g[key]["n"]) for g in entries]
    fig, ax = plt.subplots(figsize=(11, 1.5 + 0.5 * len(names)))
    medians = [g[key]["median"] or 0.0 for g in entries]
    errors = [[m - (g[key]["q1"] or 0.0) for m, g in zip(medians, entries)],
              [(g[key]["q3"] or 0.0) - m for m, g in zip(medians, entries)]]
    ax.barh(names, medians, xerr=errors, color=["tab:gray" if g["group"].startswith("heuristic") else "tab:blue"
                                                  for g in entries])
    for i, g in enumerate(entries):
        if not g[key]["n_value"]:
            ax.text(0, i, "  no seed's final test succeeded ({} seed{})".format(
                g[key]["n"], "" if g[key]["n"] == 1 else "s"), va="center",
                    fontsize=8, color="tab:red")
    ax.set(xlabel="final greedy test's steps (median over the seeds it succeeded in; bar: quartiles)",
           title="{}: steps of the final greedy test, where it succeeded ({})".format(spec.name, spec.success))
    ax.set_xlim(left=0)
    ax.tick_params(axis="y", labelsize=7)
    fig.subplots_adjust(left=0.45, right=0.97, bottom=0.2)
    fig.savefig(os.path.join(out_dir, "{}_steps.png".format(spec.success)), dpi=110, bbox_inches="tight")
    plt.close(fig)


def _groups(runs):
    """{task: {group: {"seeds": {seed: rows}, "runs": runs seen}}}, the newest run of each seed kept."""
    by_task = {}
    for config, rows in runs:
        group = by_task.setdefault(config["task"], {}).setdefault(label(config), {"seeds": {}, "runs": 0})
        group["seeds"][config.get("seed", 0)] = rows
        group["runs"] += 1
    return by_task


def report(source, out_dir, accept_loss=False, say=None):
    """Write the plots and ``report.json`` for ``source``; returns the report dict."""
    runs = load_source(source, accept_loss, say)
    if not runs:
        raise ValueError("{} holds no complete runs to report".format(source))
    return report_runs(runs, out_dir)


def report_runs(runs, out_dir):
    """Write the plots and ``report.json`` for (config dict, episode dicts) runs (a
    reproduction's own, of a database that may hold others); returns the report dict."""
    plt = pyplot()
    os.makedirs(out_dir, exist_ok=True)
    by_task = _groups(runs)
    specs = [task_spec(t) for t in sorted(by_task)]
    # Each task: its panels (4.5 in) and a legend row as tall as its groups need (two columns).
    legend_in = [0.4 + 0.16 * ((len(by_task[spec.name]) + 1) // 2) for spec in specs]
    ratios = [r for legend in legend_in for r in (4.5, legend)]
    fig = plt.figure(figsize=(11, sum(ratios)))
    grid = fig.add_gridspec(2 * len(specs), 2, height_ratios=ratios)
    summary = {"groups": []}
    for i, spec in enumerate(specs):
        row_axes = [fig.add_subplot(grid[2 * i, 0]), fig.add_subplot(grid[2 * i, 1])]
        legend_ax = fig.add_subplot(grid[2 * i + 1, :])
        summary["groups"] += _task_row(row_axes, legend_ax, spec, by_task[spec.name])
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "learning_curves.png"), dpi=110)
    plt.close(fig)
    for spec in specs:
        if spec.success:
            _success_chart(plt, spec, [g for g in summary["groups"] if g["task"] == spec.name], out_dir)
    with open(os.path.join(out_dir, "report.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return summary
