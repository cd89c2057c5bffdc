"""Why a simulated line follower learns at the pace it does: its robot's physics, and how
the paper's agent's training episodes go, per robot profile (docs/papers-robots.md).

For each robot (``--robots``, default ``roverbot,rcx,vamplew``) it prints, measured in the
simulator:

- motion per decision: the period, mm forward and degrees turned by each action, and
  the mm along the line per decision when the two turns alternate (negative: it backs
  down the line, Vamplew's exploit);
- the light sensors: white and black as calibrated, their contrast, the noise's width
  and its share of the contrast, the lag-1 autocorrelation of readings at rest, the
  spot's radius, the height term, and the latency from a reading to the action it
  chooses (the core task reads after its wait and commands at once);
- the heuristic's lap in decisions (mean and range over ``--seeds``);
- the sheet: ``--margin MM``, else the reproduction's (``reproduce.PAPER_SURFACE_MARGIN``
  for ``vamplew``, the task's default for the others);
- with ``--episodes E`` (default 30; ``--no-pace``: skip), the paper's agent (linear Sarsa, alpha
  0.1, gamma 0.9, epsilon 0.05) trained as the trainer plays it, with a greedy test after
  every episode: training episodes before the first training lap, how they ended (left
  the sheet, or cut at ``max_steps``), their decisions and on-track decisions (min,
  quartiles, max); the first training lap and, under the paper's protocol (tests only
  after signs of improvement: derived from the same run, since training episodes do not
  depend on when tests run and each test has its own generator), the first greedy lap
  (episodes from 0, as Table 1) and the on-track decisions up to it; medians
  [quartiles] over seeds, a seed without the lap counted as beyond the budget;
- with ``--drift SIGMA,TAU_MS`` (or ``none``) another light drift than the robot's
  (``sim.light_drift``: the sensors' height and tilt as the robot moves; the fast
  engines do not model it, so such runs are played through the core layers), with
  ``--noise W`` another width of the light noise, with ``--backward G`` another backward
  gain of the motors;
- with ``--reversal``, the same training under ``on-track`` and ``forward-on-track``,
  and the seeds whose final greedy episode backs down the line by alternating turns
  (``experiments.reversing``).

With ``--json PATH`` the figures are also written to PATH (``docs/figures/papers-robots-*.json``).
Seeds are ``--first-seed`` (default 0) onwards: a fit on one set of seeds is checked on another.

Usage: python benchmarks/line_learning_pace.py [--robots A,B] [--seeds N] [--first-seed S] [--episodes E]
       [--margin MM] [--drift SIGMA,TAU_MS|none] [--noise W] [--backward G]
       [--reversal] [--no-pace] [--json PATH]
"""

import dataclasses
import json
import math
import random
import sys

import numpy as np

from brickrl.core.tasks.line_follow import LEFT, RIGHT
from brickrl.experiments.papers import vamplew_table1 as table1
from brickrl.experiments.papers.reproduce import PAPER_AGENT, PAPER_ROBOT, PAPER_SURFACE_MARGIN
from brickrl.experiments.papers.reversing import greedy_steps, reverses
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.tasks import task_spec
from brickrl.sim import LineFollowSim
from brickrl.sim.light_drift import LightDrift
from brickrl.sim.robots import robot_spec

PAPER = {"heuristic_lap": 2300, "test_lap_ratio": 0.74, "train_lap_episode": 12, "test_lap_episode": 17,
         "on_track_before_train_lap": 3176, "train_lap_decisions": 2075, "on_track_to_test_lap": 8803,
         "on_track_per_pre_lap_episode": [71, 514]}
"""Table 1's figures (on-track decisions, episodes from 0) and the text's heuristic lap."""

LAPS_CAP = 6000
"""Heuristic decisions before its lap attempt is cut short."""


def _option(args, name, default, kind=str):
    return kind(args[args.index(name) + 1]) if name in args else default


def motion(robot, margin, light_over):
    """Per action: (mm forward, degrees turned) in one decision; and mm along the line per
    decision over 400 decisions of alternating turns from the start."""
    sim = _sim(robot, 0, margin, light_over)
    world, task = sim.world, sim.task
    seconds = task.period_ms / 1000.0
    actions = []
    for left, right in task.commands:
        dl, dr = world.robot.motors.speeds(left, right)
        sl, sr = dl * seconds * world.mm_per_deg, dr * seconds * world.mm_per_deg
        actions.append(((sl + sr) / 2.0, math.degrees((sr - sl) / world.robot.axle_mm * world.robot.turn_efficiency)))
    sim.reset(random.Random(0))
    n = 0
    for n in range(1, 401):
        sim.step(LEFT if n % 2 else RIGHT)
        if sim.episode_over():
            break
    return task.period_ms, actions, sim.info()["progress"] * sim.track.length / n


def _override(world, light_over):
    """Set the world's attributes in ``light_over`` (``_attributes``)."""
    for name, value in _attributes(world.robot, light_over).items():
        setattr(world, name, value)


def _attributes(robot, light_over):
    """``light_over`` as world attributes: ``backward_gain`` becomes a ``robot`` whose
    motors have that backward gain."""
    out = dict(light_over)
    if "backward_gain" in out:
        gain, motors = out.pop("backward_gain"), robot.motors
        gains = tuple((forward, gain) for forward, _ in motors.gains)
        out["robot"] = dataclasses.replace(robot, motors=dataclasses.replace(motors, gains=gains))
    return out


def _sim(robot, seed, margin, light_over):
    sim = LineFollowSim(robot=robot, seed=seed, surface_margin=margin)
    _override(sim.world, light_over)
    return sim


def light(robot, margin, light_over, reads=2000):
    """White and black as calibrated, the noise width, lag-1 autocorrelation of readings a
    decision apart with the robot at rest, spot, height."""
    sim = _sim(robot, 0, margin, light_over)
    world = sim.world
    sim.reset(random.Random(0))
    values = []
    for _ in range(reads):
        world.advance(sim.task.period_ms)
        values.append(world.light("left"))
    values = np.array(values, dtype=float)
    values -= values.mean()
    lag1 = float((values[1:] * values[:-1]).mean() / values.var()) if values.var() else 0.0
    return {"white": sim.calibration.light, "black": sim.calibration.dark, "noise": world.light_noise,
            "lag1": lag1, "spot_mm": world._footprint_mm, "height_gain": world.height_gain,
            "drift": world.light_drift}


def heuristic_laps(robot, margin, light_over, seeds):
    laps = []
    for seed in seeds:
        sim = _sim(robot, seed, margin, light_over)
        obs = sim.reset(random.Random(seed))
        for n in range(1, LAPS_CAP + 1):
            obs, _, done = sim.step(sim.heuristic(obs))
            if done:
                break
        laps.append(n if sim.info()["lap"] else None)
    return laps


def train(robot, margin, light_over, seeds, episodes, reward="forward-on-track"):
    """(configs, rows per seed, trained agents) of the paper's agent, each seed played as
    the trainer plays it (``Run.play``), with ``light_over``'s world attributes."""
    params = {"robot": robot}
    if margin is not None:
        params["surface_margin"] = margin
    configs = [RunConfig("line-follow", "linear-sarsa", episodes=episodes, seed=s, params=PAPER_AGENT,
                         task_params=params, reward=reward) for s in seeds]
    runs = [Run(c) for c in configs]
    for run in runs:
        _override(run.task.world, light_over)
    rows = [run.play() for run in runs]
    return configs, rows, [run.agent for run in runs]


def paper_protocol(rows):
    """A run's rows with only the tests Vamplew's protocol would have run."""
    improved = task_spec("line-follow").improved
    out, due, best = [], False, None
    for row in rows:
        if row.mode == "train":
            out.append(row)
            due, best = improved(row.metrics, best)
        elif due:
            out.append(row)
    return out


def _spread(values):
    """(min, q1, median, q3, max) of ``values``, or None."""
    return [float(v) for v in np.percentile(values, [0, 25, 50, 75, 100])] if values else None


def _spread_text(q):
    return "-" if q is None else "{:.0f} [{:.0f} {:.0f} {:.0f}] {:.0f}".format(*q)


def figure(values, beyond):
    """Median, quartiles and a bootstrap 95% CI of the median over seeds, each seed
    without the figure (None) counted at its ``beyond`` value (a lower bound: the budget,
    or all the experience it had); ``n``, ``without``."""
    filled = np.array([b if v is None else v for v, b in zip(values, beyond)], dtype=float)
    medians = np.median(np.random.default_rng(0).choice(filled, size=(2000, filled.size)), axis=1)
    q1, med, q3 = np.percentile(filled, [25, 50, 75])
    ci_low, ci_high = np.percentile(medians, [2.5, 97.5])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "ci_low": float(ci_low),
            "ci_high": float(ci_high), "n": len(values), "without": sum(v is None for v in values)}


def _figure_text(f, digits=0):
    text = "{:,.{d}f} [{:,.{d}f}-{:,.{d}f}] (CI {:,.{d}f}-{:,.{d}f})".format(
        f["median"], f["q1"], f["q3"], f["ci_low"], f["ci_high"], d=digits)
    return text + (" ({} of {} without)".format(f["without"], f["n"]) if f["without"] else "")


PACE = (
    # (key of table1.before_first_lap, what, Table 1's figure, digits)
    ("train_lap_episode", "first training lap, episode from 0", "12", 0),
    ("train_lap_decisions", "its decisions (Table 1: on the track)", "2,075", 0),
    ("on_track_before_train_lap", "on-track decisions before it", "3,176", 0),
    ("decisions_before_train_lap", "all decisions before it", "not reported", 0),
    ("test_lap_episode", "first greedy lap (paper protocol)", "17", 0),
    ("test_lap_ratio", "its decisions over the heuristic's lap", "0.74", 2),
    ("on_track_to_test_lap", "on-track decisions up to it", "8,803", 0),
    ("decisions_to_test_lap", "all decisions up to it", "not reported", 0),
)


def learning(robot, margin, light_over, seeds, episodes, heuristic):
    configs, rows, _ = train(robot, margin, light_over, seeds, episodes)
    cap = task_spec("line-follow").resolve({"robot": robot})["max_steps"]
    ends = {"left the sheet": 0, "cut at max_steps": 0}
    decisions, on_track, firsts, totals = [], [], [], []
    for run in rows:
        table = table1.rows(paper_protocol(run))
        first = table1.before_first_lap(table, heuristic)
        firsts.append(first)
        train_rows = [r for r in table if r["mode"] == "train"]
        totals.append({"on_track": sum(r["on_track"] for r in train_rows),
                       "decisions": sum(r["decisions"] for r in train_rows)})
        stop = first["train_lap_episode"] if first["train_lap_episode"] is not None else episodes
        for r in train_rows:
            if r["episode"] < stop:
                ends["cut at max_steps" if r["decisions"] >= cap else "left the sheet"] += 1
                decisions.append(r["decisions"])
                on_track.append(r["on_track"])
    out = {"before_first_train_lap": {"episodes": sum(ends.values()), "left_the_sheet": ends["left the sheet"],
                                      "cut_at_max_steps": ends["cut at max_steps"],
                                      "decisions_spread": _spread(decisions), "on_track_spread": _spread(on_track)}}
    print("  training episodes before the first training lap: {} ({})".format(
        out["before_first_train_lap"]["episodes"], ", ".join("{} {}".format(v, k) for k, v in ends.items())))
    print("    decisions per episode (min [q1 median q3] max): {}".format(_spread_text(_spread(decisions))))
    print("    on-track decisions per episode:                  {}  (Table 1: 71-514)".format(
        _spread_text(_spread(on_track))))
    for key, what, paper, digits in PACE:
        if key.endswith("episode"):
            beyond = [episodes] * len(firsts)
        elif key.startswith("on_track"):
            beyond = [t["on_track"] for t in totals]
        elif key.startswith("decisions"):
            beyond = [t["decisions"] for t in totals]
        else:
            beyond = [None] * len(firsts)
        values = [f[key] for f in firsts]
        if key in ("test_lap_ratio", "train_lap_decisions"):  # of the seeds with the lap only
            values, beyond = [v for v in values if v is not None], []
            beyond = [None] * len(values)
        out[key] = figure(values, beyond) if values else None
        print("  {:<40} {}  (Table 1: {})".format(what + ":", _figure_text(out[key], digits) if values else "-", paper))
    return out


def reversal(robot, margin, light_over, seeds, episodes):
    out = {}
    for reward in ("on-track", "forward-on-track"):
        configs, _, agents = train(robot, margin, light_over, seeds, episodes, reward)
        count = 0
        for config, agent in zip(configs, agents):
            steps, track = greedy_steps(config, agent, _attributes(robot_spec(robot), light_over))
            count += reverses(steps, track)
        out[reward] = count
        print("  {:<17} final greedy episode reverses by alternating turns: {} of {} seeds".format(
            reward + ":", count, len(seeds)))
    return out


def main():
    args = sys.argv[1:]
    robots = _option(args, "--robots", "roverbot,rcx,vamplew").split(",")
    first = _option(args, "--first-seed", 0, int)
    seeds = range(first, first + _option(args, "--seeds", 8, int))
    episodes = _option(args, "--episodes", 30, int)
    given_margin = _option(args, "--margin", None, float)
    light_over = {}
    drift = _option(args, "--drift", None)
    if drift is not None:
        light_over["light_drift"] = None if drift == "none" else LightDrift(*(float(v) for v in drift.split(",")))
    if "--noise" in args:
        light_over["light_noise"] = _option(args, "--noise", None, float)
    if "--backward" in args:
        light_over["backward_gain"] = _option(args, "--backward", None, float)
    out = {"command": "python benchmarks/line_learning_pace.py " + " ".join(args), "first_seed": first,
           "seeds": len(seeds), "episodes": episodes, "paper": PAPER, "robots": {}}
    for robot in robots:
        margin = given_margin if given_margin is not None else (PAPER_SURFACE_MARGIN if robot == PAPER_ROBOT else None)
        period, actions, alternating = motion(robot, margin, light_over)
        lights = light(robot, margin, light_over)
        laps = heuristic_laps(robot, margin, light_over, seeds)
        done = [n for n in laps if n is not None]
        contrast = lights["white"] - lights["black"]
        drift = lights.pop("drift")
        print("{} (surface margin {}; {})".format(robot, "default" if margin is None else "{:g} mm".format(margin),
                                                 "no light drift" if drift is None else
                                                 "light drift sigma {:g}, tau {:g} ms".format(drift.sigma, drift.tau_ms)))
        print("  decision: {} ms wait; a reading chooses the next action at once (0 ms latency)".format(period))
        for name, (forward, turn) in zip(("forward", "left", "right"), actions):
            print("  {:<8} {:+6.2f} mm, {:+6.2f} deg per decision ({:+.0f} mm/s, {:+.0f} deg/s)".format(
                name, forward, turn, forward * 1000 / period, turn * 1000 / period))
        print("  alternating left/right: {:+.2f} mm along the line per decision".format(alternating))
        print("  light: white {:.1f}, black {:.1f} (contrast {:.1f}); noise width {:g} = {:.2f} of the contrast; "
              "lag-1 autocorrelation at rest {:+.3f}; spot radius {:g} mm; height term {:g}".format(
                  lights["white"], lights["black"], contrast, lights["noise"], lights["noise"] / contrast,
                  lights["lag1"], lights["spot_mm"], lights["height_gain"]))
        heuristic = sum(done) / len(done) if done else None
        print("  heuristic lap: {} decisions (range {}-{}, {} of {} seeds lapped)  (paper: about 2,300)".format(
            "-" if heuristic is None else "{:,.0f}".format(heuristic), min(done, default="-"),
            max(done, default="-"), len(done), len(laps)))
        row = {"surface_margin_mm": margin, "light_drift": None if drift is None else
               {"sigma": drift.sigma, "tau_ms": drift.tau_ms}, "period_ms": period,
               "motion": {name: {"mm": forward, "deg": turn} for name, (forward, turn)
                          in zip(("forward", "left", "right"), actions)},
               "alternating_mm_per_decision": alternating, "light": lights,
               "heuristic_lap": {"mean": heuristic, "min": min(done, default=None), "max": max(done, default=None),
                                 "lapped": len(done), "seeds": len(laps)}}
        if episodes and "--no-pace" not in args:
            row["pace"] = learning(robot, margin, light_over, seeds, episodes,
                                   heuristic if heuristic is not None else float("nan"))
        if "--reversal" in args:
            row["reversing"] = dict(reversal(robot, margin, light_over, seeds, episodes), seeds=len(seeds))
        out["robots"][robot] = row
    if "--json" in args:
        with open(_option(args, "--json", None), "w") as f:
            json.dump(out, f, indent=1, sort_keys=True)
            f.write("\n")


if __name__ == "__main__":
    main()
