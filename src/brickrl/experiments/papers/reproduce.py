"""One command per paper result: ``brickrl reproduce NAME``.

Each reproduction runs its configurations over seeds (in parallel local processes),
records every run in ``OUT/results.db``, draws the report plots of its own runs in
``OUT``, and returns a JSON-ready dict whose fields the README documents. Run again
into the same ``OUT``, it runs only what the database does not hold complete
(``groups.run_all``).
"""

import json
import os

from .. import registry
from . import vamplew_table1 as table1
from ..runs.groups import own_runs, run_all
from ..names import unknown_name
from ..report.plots import report_runs
from ..runs.rows import split
from ..runs.config import RunConfig
from ..report.stats import describe, quartiles_text
from ..tasks import task_spec
from ..taskview import make_task

PAPER_AGENT = {"alpha": 0.1, "gamma": 0.9, "epsilon": 0.05, "init_scale": 0.01}
LINE_VARIANTS = (
    # (name, agent, params, task_params, reward)
    ("paper", "linear-sarsa", PAPER_AGENT, {}, "forward-on-track"),
    ("paper-on-track", "linear-sarsa", PAPER_AGENT, {}, "on-track"),
    ("traces", "linear-sarsa", dict(PAPER_AGENT, lam=0.8), {}, "forward-on-track"),
    ("tiles", "linear-sarsa", dict(PAPER_AGENT, alpha=0.05, lam=0.8, trace="replacing"),
     {"features": "tiles"}, "forward-on-track"),
)


def line_seed(rows, heuristic_steps):
    """One line-follow seed's figures (its task spec's summary) and its final greedy
    lap over the heuristic's."""
    out = task_spec("line-follow").summarize(*split(rows))
    final = out["final_test_lap_steps"]
    out["ratio_to_heuristic"] = final / heuristic_steps if final else None
    return out


PROTOCOLS = {"every": "every", "paper": "improvement"}
"""``vamplew_line``'s protocols -> ``RunConfig.test_after``: a greedy test after every
training episode (the default: every seed's learning curve is then measured at the
same episodes, so medians over seeds compare like with like), or, as Vamplew tested,
only after a training episode with signs of improvement (``tasks.line_follow.improved``)."""


PAPER_ROBOT = "vamplew"
"""The robot ``brickrl reproduce vamplew-line`` simulates unless told: the paper's RCX
Roverbot as brickrl knows it (``sim.robots.VAMPLEW``, docs/papers-robots.md). Called from
Python, ``vamplew_line`` runs the task's default robot unless given one (the EV3 Roverbot a
class uses, whose figures are pinned)."""
PAPER_SURFACE_MARGIN = 50.0
"""The sheet around the circuit with ``PAPER_ROBOT`` unless told, mm: fitted to Table 1's
on-track decisions per training episode before the first lap (71-514), which the
default 220 mm sheet stretches (a lost robot wanders on it and finds the line again);
docs/papers-robots.md."""


def _line_options(robot, timing, surface_margin):
    """The task options the reproduction was asked for (and the paper's sheet with the
    paper's robot), checked."""
    if robot == PAPER_ROBOT and surface_margin is None:
        surface_margin = PAPER_SURFACE_MARGIN
    given = {k: v for k, v in (("robot", robot), ("timing", timing), ("surface_margin", surface_margin))
             if v is not None}
    task_spec("line-follow").resolve(given)
    return given


def vamplew_line(seeds=20, episodes=30, out_dir="reproduce-vamplew-line", workers=None, engine="auto",
                 protocol="every", timing=None, surface_margin=None, robot=None, say=None):
    """Vamplew's line follower (Section 5.2, Table 1): every variant over ``seeds``.

    Fields: ``heuristic_lap_steps`` (mean over seeds), ``decision_ms`` (a decision's
    duration: the period and the timing profile's I/O), ``floor_lap_decisions`` (a lap
    driven wholly forward: the circuit over the forward action's travel per decision),
    ``protocol``, ``task_options`` (those given: ``robot``, ``timing``, ``surface_margin``,
    and with ``PAPER_ROBOT`` its sheet, ``PAPER_SURFACE_MARGIN``, unless given); per
    variant, ``per_seed`` (first training and first greedy test episode with a lap,
    1-based; the first and the final greedy lap steps; ratio of the final greedy lap to
    the heuristic; mean true progress of training episodes; training episodes that
    ended going backwards), and ``stats`` of each figure (median, quartiles, bootstrap
    95% CI of the median, n), ``success_rate`` (seeds with a greedy lap within the
    budget), ``table1`` (per seed, Table 1's columns of every episode: ``table1.rows``),
    ``before_first_lap`` (per seed, ``table1.before_first_lap``) and its
    ``before_first_lap_stats``; and ``paper`` (Table 1's figures and rows for
    comparison). ``engine``: see ``run_all``; batched variants say so in their
    ``config``. ``protocol``: a key of ``PROTOCOLS``. ``say``: see ``run_all``.
    """
    if protocol not in PROTOCOLS:
        raise unknown_name("protocol", protocol, PROTOCOLS)
    given = _line_options(robot, timing, surface_margin)
    test_after = PROTOCOLS[protocol]
    jobs = [("heuristic", RunConfig("line-follow", registry.HEURISTIC, episodes=1, seed=s, task_params=given))
            for s in range(seeds)]
    for name, agent, params, task_params, reward in LINE_VARIANTS:
        jobs += [(name, RunConfig("line-follow", agent, episodes=episodes, seed=s, params=params,
                                  task_params=dict(task_params, **given), reward=reward, test_after=test_after))
                 for s in range(seeds)]
    grouped = run_all(jobs, out_dir, workers, engine=engine, say=say)
    own = own_runs(grouped)
    heuristic = [rows[-1].steps for _, rows in grouped.pop("heuristic")]
    heuristic_steps = sum(heuristic) / len(heuristic)
    paper_table = table1.paper_rows()
    decision_ms, floor = _decision(given)
    out = {"seeds": seeds, "episodes": episodes, "protocol": protocol, "task_options": given,
           "heuristic_lap_steps": heuristic_steps, "decision_ms": decision_ms, "floor_lap_decisions": floor,
           "paper": {"first_lap_episode": "12-17", "greedy_lap_steps": 1710, "heuristic_lap_steps": 2300,
                     "ratio": 0.74, "table1": paper_table,
                     "before_first_lap": table1.before_first_lap(paper_table, 2300)},
           "variants": {}}
    for name, runs in grouped.items():
        per_seed = [line_seed(rows, heuristic_steps) for _, rows in runs]
        tables = [table1.rows(rows) for _, rows in runs]
        before = [table1.before_first_lap(t, heuristic_steps) for t in tables]
        keys = per_seed[0].keys()
        out["variants"][name] = {
            "config": runs[0][0].to_dict(),
            "per_seed": per_seed,
            "stats": {k: describe([p[k] for p in per_seed]) for k in keys},
            "success_rate": sum(1 for p in per_seed if p["first_test_lap_episode"]) / len(per_seed),
            "table1": tables,
            "before_first_lap": before,
            "before_first_lap_stats": {k: describe([b[k] for b in before]) for k in table1.FIGURES},
        }
    out["report"] = report_runs(own, out_dir)
    return out


def _decision(options):
    """(ms per decision, decisions in a lap driven wholly forward) under the task's
    options: the period plus the timing profile's I/O (a drive command and the two
    light reads of ``LineFollowTask.step``), and the circuit's length over the forward
    action's steady travel in that time (noise, slip and ramps only lengthen it)."""
    spec = task_spec("line-follow")
    sim = spec.make_sim(spec.resolve(options), 0, None)
    world, task = sim.world, sim.task
    ms = task.period_ms + world.timing.drive_ms + 2 * world.timing.read_ms
    left, right = world.robot.motors.speeds(*task.commands[0])
    return ms, sim.track.length / ((left + right) / 2 * world.mm_per_deg * ms / 1000.0)


def soq_beacon(seeds=10, episodes=1000, out_dir="reproduce-soq-beacon", workers=None, test_every=2,
               window=10, say=None):
    """Q-learning (uniform and untried-first exploration) against SOQ and the heuristic
    on the beacon task, per episode and on the robot's clock: see ``soq_beacon``."""
    from .soq_beacon import soq_beacon as run

    return run(seeds=seeds, episodes=episodes, out_dir=out_dir, workers=workers, test_every=test_every,
               window=window, say=say)


def soq_storage(seeds=1, episodes=50, out_dir="reproduce-soq-storage"):
    """The storage experiment (``experiments.storage``) at the beacon task's size.

    Fields: ``runs`` per seed, each ``storage_experiment``'s result (per strategy and
    episode: bytes, write calls, simulated seconds per cost preset; ``ratios`` of the
    journal to the whole rewrite; ``lejos_text``: the two baselines' tables as leJOS
    text, as learned and with every value learned, beside the paper's 8 and 1 minutes),
    and ``table_bytes`` of Q-learning and SOQ.
    """
    from .soq_storage import registry_agents, storage_experiment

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


def vamplew_walk(seeds=20, episodes=100, out_dir="reproduce-vamplew-walk", engine="auto"):
    """Vamplew's walker (Sections 3.1, 5.1, 6): see ``vamplew_walk.reproduce_vamplew_walk``
    for the fields and ``engine``; written to ``OUT/vamplew-walk.json`` when ``out_dir`` is given."""
    from .vamplew_walk import reproduce_vamplew_walk

    out = reproduce_vamplew_walk(seeds=seeds, episodes=episodes, engine=engine)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "vamplew-walk.json"), "w") as f:
            json.dump(out, f, indent=2)
    return out


def format_line(result, table1_seed=0):
    """vamplew-line as text: per variant, medians [quartiles] over seeds; the experience
    before the first laps beside Table 1's; and one seed's episodes as Table 1's columns
    beside the paper's (``table1_seed``, of the ``paper`` variant). A function of the
    JSON result alone (it renders a saved one)."""
    options = ", ".join("{}={}".format(k, v) for k, v in sorted(result.get("task_options", {}).items()))
    lines = ["vamplew-line: {} seeds x {} episodes, tests {}{}; heuristic lap {:.0f} steps (paper: ~2300)".format(
        result["seeds"], result["episodes"],
        "after signs of improvement (paper)" if result.get("protocol") == "paper" else "after every episode",
        "; " + options if options else "", result["heuristic_lap_steps"])]
    lines.append("{:<16} {:>8} {:>16} {:>20} {:>18} {:>14}".format(
        "variant", "success", "first test lap", "final lap steps", "x heuristic", "train progress"))
    for variant, v in result["variants"].items():
        st = v["stats"]
        lines.append("{:<16} {:>8.0%} {:>16} {:>20} {:>18} {:>14}".format(
            variant, v["success_rate"], quartiles_text(st["first_test_lap_episode"]), quartiles_text(st["final_test_lap_steps"]),
            quartiles_text(st["ratio_to_heuristic"], 2), quartiles_text(st["mean_train_progress"], 2)))
    lines.append("(first test lap: 1-based; paper (Table 1): first training lap at episode 12, first greedy lap at "
                 "17, from 0, 1710 steps, x0.74)")
    if "before_first_lap_stats" in next(iter(result["variants"].values()), {}):
        lines += ["", table1.comparison_text(result)]
        if "paper" in result["variants"] and table1_seed < result["seeds"]:
            lines += ["", table1.table_text(result, table1_seed)]
    return "\n".join(lines)


def format_beacon(result):
    """soq-beacon as a short text table."""
    from .soq_beacon import format_beacon as text

    return text(result)


def format_storage(result):
    from .soq_storage import format_report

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
