"""``reproduce soq-beacon``: Q-learning against SOQ on the beacon task, per episode and
on the robot's clock (Xu, Wu, Zhao, Sections II and IV).

The paper's claim is that SOQ "learns much faster" than Q-learning; its argument is the
EV3's file writing (about 1 minute per 20 KB, and a Q-table refresh of about 8 minutes
against SOQ's 1), so the axis it speaks of is most likely robot time. Each agent's
training is therefore put on the robot's clock: every training episode costs its
decisions x the task's decision period, plus one save of the whole table under the
``lejos-paper`` cost preset (``core.cost``), the paper's store strategy (the table
rewritten after each episode; the runs use ``store="full"``). Greedy test episodes are
the measurement, not the learning, and are left off the clock.

Three learners, with the same alpha, gamma and epsilon: Q-learning exploring uniformly
(Algorithm 1 as usually read), Q-learning with the untried-first exploration the paper
writes into its Q-learning section (II.A), and SOQ (which explores the same way), so that
the last two differ in the table only.
"""

import os

import numpy as np

from .. import registry
from ..runs.groups import own_runs, run_all
from ..runs.rows import split
from ..runs.config import RunConfig
from ..report.stats import describe, quartiles_text
from ..tasks import task_spec

BASE = {"alpha": 0.2, "gamma": 0.95, "epsilon": 0.1}
AGENTS = (
    # (name in the result, registry agent, parameters)
    ("q-learning", "q-learning", BASE),
    ("q-learning-untried", "q-learning", dict(BASE, explore="untried")),
    ("soq", "soq", BASE),
)
COST = "lejos-paper"
STORE = "whole table rewritten after each training episode (the paper's; store=full)"
THRESHOLDS = (0.5, 0.8)
"""The greedy arrival rates whose first crossing the reproduction times: 0.5, which
near-random greedy policies already touch by chance over a window of ten tests, and
0.8, which chance alone rarely reaches."""
GRID = 200
"""Points of the robot-minutes axis the seeds' curves are sampled on."""
PLOT = "soq_beacon_curves.png"
PAPER_SAVE_MINUTES = {"q-learning": 8.0, "soq": 1.0}
"""The paper's own refresh times of a whole table (Section II.B: about 8 minutes for the
Q-table, about 1 for SOQ's), which 20 KB per minute does not give (about 20 bytes per
value, i.e. text): the same runs are also timed with these, under ``paper_saves``."""


def soq_beacon(seeds=10, episodes=1000, out_dir="reproduce-soq-beacon", workers=None, test_every=2,
               window=10, say=None):
    """Every agent of ``AGENTS`` and the heuristic over ``seeds``; fields are the README's.

    Per agent: ``greedy_arrival_rate`` and ``greedy_steps_to_beacon`` over each seed's
    last five greedy tests; ``learning_curve`` (mean greedy arrival per test);
    ``table_bytes``; ``flash_minutes_per_episode`` (one whole-table save); the robot's
    clock: ``decision_minutes_per_episode`` and ``robot_minutes_per_episode`` (stats over
    seeds of each seed's mean), ``robot_minutes`` (a seed's whole training);
    ``curve`` (greedy arrival over the last ``window`` tests, per test: ``episodes``,
    ``robot_minutes`` (median over seeds), and ``median``, ``q1``, ``q3`` over seeds),
    ``curve_minutes`` (the same on a common robot-minutes grid); ``reach``: per
    threshold of ``THRESHOLDS`` (keyed "0.5", "0.8"), the training ``episodes`` and
    ``robot_minutes`` at which a seed's windowed rate first reaches it (stats; a seed
    that never does is counted in ``n_missing``);
    ``arrival_at_equal_time``: each seed's windowed rate at ``equal_time_minutes`` (top
    level), the robot time at which the shortest training of any seed and agent ends;
    ``paper_saves``: ``reach``, ``robot_minutes_per_episode`` and ``arrival_at_equal_time``
    (at ``paper_saves_equal_time_minutes``) with the paper's own save times instead
    (``PAPER_SAVE_MINUTES``). ``say``: see ``groups.run_all``.
    """
    from brickrl.core.cost import preset

    if episodes < test_every * window:
        raise ValueError("episodes must be at least {} (a window of {} greedy tests, one every {}), "
                         "got {}".format(test_every * window, window, test_every, episodes))
    grouped = run_all(_jobs(seeds, episodes, test_every), out_dir, workers, say=say)
    period_s = task_spec("beacon").defaults()["period_ms"] / 1000.0
    cost = preset(COST)
    out = {"seeds": seeds, "episodes": episodes, "test_every": test_every, "window": window,
           "thresholds": list(THRESHOLDS), "period_ms": period_s * 1000, "cost": COST, "store": STORE,
           "agents": {}}
    seeds_clock, paper_clock = {}, {}
    for name, runs in grouped.items():
        entry = _final(runs)
        if name != "heuristic":
            agent, params = next((a, p) for n, a, p in AGENTS if n == name)
            table_bytes = _table_bytes(agent, params)
            save_min = cost.seconds(table_bytes, 1) / 60.0
            entry.update(agent=agent, params=params, table_bytes=table_bytes,
                         flash_minutes_per_episode=save_min)
            clock, seeds_clock[name] = _clock(runs, period_s, save_min, window)
            entry.update(clock)
            paper_min = PAPER_SAVE_MINUTES[agent]
            clock, paper_clock[name] = _clock(runs, period_s, paper_min, window)
            entry["paper_saves"] = {"save_minutes": paper_min, "reach": clock["reach"],
                                    "robot_minutes_per_episode": clock["robot_minutes_per_episode"]}
        out["agents"][name] = entry
    _at_equal_time(out, seeds_clock, paper_clock)
    from ..report.plots import report_runs

    out["report"] = report_runs(own_runs(grouped), out_dir)
    out["plot"] = plot_curves(out, os.path.join(out_dir, PLOT))
    return out


def _jobs(seeds, episodes, test_every):
    """The heuristic's runs and every agent's, over the seeds: the paper's whole-table saves."""
    jobs = [("heuristic", RunConfig("beacon", registry.HEURISTIC, episodes=5, seed=s)) for s in range(seeds)]
    for name, agent, params in AGENTS:
        jobs += [(name, RunConfig("beacon", agent, episodes=episodes, seed=s, params=params,
                                  test_every=test_every, store="full"))
                 for s in range(seeds)]
    return jobs


def _at_equal_time(out, seeds_clock, paper_clock):
    """Each agent's windowed arrival rate at the robot time where the shortest training
    ends, under the cost preset and under the paper's own save times."""
    t = _equal_time(seeds_clock)
    if t is not None:
        out["equal_time_minutes"] = t
        for name, seeds in seeds_clock.items():
            out["agents"][name]["arrival_at_equal_time"] = describe([rate_at(s[1], s[2], t) for s in seeds])
    t = _equal_time(paper_clock)
    if t is not None:
        out["paper_saves_equal_time_minutes"] = t
        for name, seeds in paper_clock.items():
            out["agents"][name]["paper_saves"]["arrival_at_equal_time"] = describe(
                [rate_at(s[1], s[2], t) for s in seeds])


def _final(runs):
    """The last five greedy tests of each seed, and the mean curve of test arrivals."""
    steps, rates, curves = [], [], []
    for _, rows in runs:
        test = split(rows)[1]
        recent = test[-5:]
        rates.append(sum(r.metrics["arrived"] for r in recent) / len(recent))
        arrived = [r.steps for r in recent if r.metrics["arrived"]]
        steps.append(sum(arrived) / len(arrived) if arrived else None)
        curves.append([float(r.metrics["arrived"]) for r in test])
    n = min(len(c) for c in curves)
    return {"greedy_steps_to_beacon": describe(steps), "greedy_arrival_rate": describe(rates),
            "learning_curve": [sum(c[i] for c in curves) / len(curves) for i in range(n)]}


def seed_clock(rows, period_s, save_min, window):
    """One seed on the robot's clock.

    Returns (episodes, minutes, rates, per_episode, decisions_per_episode): per greedy
    test from the ``window``-th on, the training episodes before it, the robot minutes
    they took (decisions x period, plus one save each), and the arrival rate over the
    last ``window`` tests; then the seed's mean robot and decision minutes per episode.
    """
    train, test = split(rows)
    clock = {}
    total = 0.0
    for r in train:
        total += r.steps * period_s / 60.0 + save_min
        clock[r.episode] = total
    arrived = [float(r.metrics["arrived"]) for r in test]
    episodes, minutes, rates = [], [], []
    for i in range(window - 1, len(test)):
        episodes.append(test[i].episode + 1)
        minutes.append(clock[test[i].episode])
        rates.append(sum(arrived[i - window + 1:i + 1]) / window)
    decisions = sum(r.steps for r in train) * period_s / 60.0 / len(train)
    return episodes, minutes, rates, total / len(train), decisions


def _clock(runs, period_s, save_min, window):
    seeds = [seed_clock(rows, period_s, save_min, window) for _, rows in runs]
    n = min(len(s[0]) for s in seeds)
    rates = np.array([s[2][:n] for s in seeds]).reshape(len(seeds), n)
    minutes = np.array([s[1][:n] for s in seeds]).reshape(len(seeds), n)
    reach = {}
    for threshold in THRESHOLDS:
        reach_ep, reach_min = [], []
        for episodes, mins, rate, _, _ in seeds:
            first = next((i for i, r in enumerate(rate) if r >= threshold), None)
            reach_ep.append(None if first is None else episodes[first])
            reach_min.append(None if first is None else mins[first])
        reach["{:g}".format(threshold)] = {"episodes": describe(reach_ep),
                                           "robot_minutes": describe(reach_min)}
    out = {"decision_minutes_per_episode": describe([s[4] for s in seeds]),
           "robot_minutes_per_episode": describe([s[3] for s in seeds]),
           "robot_minutes": describe([s[1][-1] if s[1] else None for s in seeds]),
           "reach": reach,
           "curve": dict(episodes=seeds[0][0][:n], robot_minutes=_column(np.median, minutes),
                         **_bands(rates)),
           "curve_minutes": {"minutes": [], "median": [], "q1": [], "q3": []}}
    if n:
        # Each seed's rate as a step function of its own clock, on one grid up to the
        # shortest seed's end; before a seed's first full window it has no value (NaN).
        grid = np.linspace(0.0, float(minutes[:, -1].min()), GRID)
        sampled = np.full((len(seeds), GRID), np.nan)
        for k in range(len(seeds)):
            at = np.searchsorted(minutes[k], grid, side="right") - 1
            sampled[k] = np.where(at >= 0, rates[k][np.maximum(at, 0)], np.nan)
        out["curve_minutes"] = dict(minutes=[float(x) for x in grid], **_bands(sampled))
    return out, seeds


def rate_at(minutes, rates, t):
    """A seed's windowed arrival rate at robot minute ``t``: that of its last test
    taken by then (None before its first full window)."""
    at = int(np.searchsorted(np.asarray(minutes), t, side="right")) - 1
    return rates[at] if at >= 0 else None


def _equal_time(seeds_clock):
    """The robot time at which every agent can be compared: the end of the shortest
    seed's training among all agents (SOQ's, whose saves are shortest); None if no seed
    has a full window of tests."""
    ends = [s[1][-1] for seeds in seeds_clock.values() for s in seeds if s[1]]
    return min(ends) if ends else None


def _column(fn, a):
    return [float(v) for v in fn(a, axis=0)] if a.size else []


def _bands(a):
    """Median and quartiles over seeds (rows) of each column; NaN-safe, None where no seed has a value."""
    if not a.size:
        return {"median": [], "q1": [], "q3": []}
    out = {}
    for key, q in (("median", 50), ("q1", 25), ("q3", 75)):
        values = []
        for column in a.T:
            column = column[~np.isnan(column)]
            values.append(float(np.percentile(column, q)) if column.size else None)
        out[key] = values
    return out


def _table_bytes(agent, params):
    from brickrl.core import Random

    from ..taskview import make_task

    task, _ = make_task("beacon", 0)
    return registry.make_agent(agent, task.n_states, task.n_actions, Random(0), **params).table.nbytes()


def plot_curves(result, path):
    """Greedy arrival against training episodes and against robot minutes, one line per
    agent (median over seeds) with its interquartile band; returns the file's name."""
    from ..report.plots import pyplot

    plt = pyplot()
    fig, (by_episode, by_minute) = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for name, a in result["agents"].items():
        if "curve" not in a or not a["curve"]["episodes"]:
            continue
        for ax, x, c in ((by_episode, a["curve"]["episodes"], a["curve"]),
                         (by_minute, a["curve_minutes"]["minutes"], a["curve_minutes"])):
            nan = lambda v: [float("nan") if y is None else y for y in v]
            line, = ax.plot(x, nan(c["median"]), label=name)
            ax.fill_between(x, nan(c["q1"]), nan(c["q3"]), color=line.get_color(), alpha=0.2, linewidth=0)
    for ax in (by_episode, by_minute):
        for threshold in result["thresholds"]:
            ax.axhline(threshold, color="grey", linestyle=":", linewidth=1)
        ax.grid(alpha=0.3)
    by_episode.set_xlabel("training episodes")
    by_minute.set_xlabel("robot minutes (decisions x {:g} ms + a {} whole-table save per episode)".format(
        result["period_ms"], result["cost"]))
    by_episode.set_ylabel("greedy arrival rate, last {} tests".format(result["window"]))
    if by_episode.get_legend_handles_labels()[0]:
        by_episode.legend(loc="lower right")
    else:
        by_episode.text(0.5, 0.5, "fewer than {} greedy tests per seed".format(result["window"]),
                        ha="center", transform=by_episode.transAxes)
    fig.suptitle("soq-beacon: {} seeds x {} episodes (median, band: quartiles over seeds)".format(
        result["seeds"], result["episodes"]))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return os.path.basename(path)


def format_beacon(result):
    """soq-beacon as a short text table (medians [quartiles] over seeds)."""
    lines = ["soq-beacon: {} seeds x {} episodes, a greedy test every {}; robot clock: decisions x {:g} ms + "
             "one {} save of the whole table per episode".format(
                 result["seeds"], result["episodes"], result["test_every"], result["period_ms"],
                 result["cost"])]
    keys = ["{:g}".format(t) for t in result["thresholds"]]
    row = "{:<19} {:>17} {:>22} {:>7} {:>9} {:>9}" + " {:>16} {:>18}" * len(keys)
    head = ["agent", "arrival rate", "steps to beacon", "bytes", "flash/ep", "robot/ep"]
    for k in keys:
        head += ["episodes to " + k, "robot min to " + k]
    lines.append(row.format(*head))
    for agent, a in result["agents"].items():
        cells = [agent, quartiles_text(a["greedy_arrival_rate"], 2), quartiles_text(a["greedy_steps_to_beacon"]),
                 a.get("table_bytes", "-")]
        if "reach" in a:
            cells += ["{:.2f}".format(a["flash_minutes_per_episode"]),
                      "{:.2f}".format(a["robot_minutes_per_episode"]["median"])]
            for k in keys:
                cells += [quartiles_text(a["reach"][k]["episodes"]), quartiles_text(a["reach"][k]["robot_minutes"])]
        else:
            cells += ["-"] * (2 + 2 * len(keys))
        lines.append(row.format(*cells))
    if "equal_time_minutes" in result:
        lines.append("arrival rate at {:.0f} robot minutes (the shortest training): {}".format(
            result["equal_time_minutes"], ", ".join("{} {}".format(n, quartiles_text(a["arrival_at_equal_time"], 2))
                                                    for n, a in result["agents"].items()
                                                    if "arrival_at_equal_time" in a)))
    if "paper_saves_equal_time_minutes" in result:
        top = "{:g}".format(result["thresholds"][-1])
        paper = [(n, a["paper_saves"]) for n, a in result["agents"].items() if "paper_saves" in a]
        lines.append("with the paper's own save times (Q-table 8 min, SOQ 1 min): robot min to {} {}; "
                     "arrival rate at {:.0f} robot minutes {}".format(
                         top, ", ".join("{} {}".format(n, quartiles_text(p["reach"][top]["robot_minutes"]))
                                        for n, p in paper),
                         result["paper_saves_equal_time_minutes"],
                         ", ".join("{} {}".format(n, quartiles_text(p["arrival_at_equal_time"], 2)) for n, p in paper)))
    lines.append("(arrival rate: each seed's last five greedy tests; 'to X': the first test whose rate over "
                 "the last {} tests reaches X; flash and robot minutes per training episode)".format(
                     result["window"]))
    return "\n".join(lines)
