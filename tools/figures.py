"""The documentation's figures, regenerated: ``make figures`` (``python -m tools.figures``).

Every figure a page (README.md, or a page of ``docs/``: ``pages()``) quotes from a
reproduction comes from one entry of ``FIGURES``: a reproduction of
``reproduce.REPRODUCTIONS`` (or another experiment) at the size the page states.
``make_figures`` reruns them and keeps each result in ``docs/figures/NAME.json``;
``render`` rewrites a page's generated parts from those files, and
``tests/experiments/test_figures.py`` fails when a page differs from what they render, so
no figure is edited by hand:

- a block ``<!-- figures: NAME VIEW -->`` ... ``<!-- /figures -->`` holds
  ``figure_views.VIEWS[VIEW](doc)``; VIEW ``text`` (the default) is the reproduction's
  own text summary, fenced, so a change to a reproduction's output needs only a rerun;
  several NAMEs joined by commas give the view a list of files;
- an inline value ``<!-- figure: NAME PATH SPEC -->...<!-- /figure -->`` holds
  ``format(value, SPEC)`` of the result's value at PATH (keys and list indices joined
  by ``/``); ``@KEY`` is ``KEY`` of how it ran (``@seconds``, its wall time); SPEC ``qD``
  writes a ``stats.describe`` dict as median [quartiles], ``cD`` as median [bootstrap
  95% CI], with D digits; PATH ``=NAME:ARGS`` is
  ``figure_views.DERIVED[NAME]``, a value computed from one or more files (NAMEs joined
  by commas).

A figure file is ``{"figure", "reproduction", "kwargs", "result", "run"}``: the result
is deterministic (same code, same file); ``run`` (wall time, machine, when) is not, and
nothing compares it. Figures marked ``machine_dependent`` (speeds) are measurements of
the machine, not of the code.
"""

import argparse
import importlib.util
import json
import os
import platform
import re
import sys
import tempfile
import time

FIGURES_DIR = os.path.join("docs", "figures")
DOCS_DIR = "docs"
README = "README.md"


def pages(root="."):
    """The pages that may quote figures, relative to ``root``: the README and every
    markdown file under ``docs/``, in a stable order."""
    found = [README] if os.path.exists(os.path.join(root, README)) else []
    for folder, dirs, files in os.walk(os.path.join(root, DOCS_DIR)):
        dirs.sort()
        found += sorted(os.path.relpath(os.path.join(folder, f), root) for f in files if f.endswith(".md"))
    return found


class Figure:
    """One figure file: ``run(**kwargs)`` of a reproduction, or of another experiment.

    Args:
        name: the file's name, ``docs/figures/NAME.json``.
        reproduction: a name of ``reproduce.REPRODUCTIONS``, or None with ``run``.
        kwargs: its arguments (the size its page states); ``out_dir`` is a scratch folder.
        run: for figures that are not reproductions, ``run(**kwargs)`` returns the result.
        machine_dependent: speeds and times: a measurement of the machine that ran it.
        keep: ``keep(result)`` is what the file keeps (default: all of it).
        needs: modules it imports that brickrl's test install lacks (optional extras).
    """

    def __init__(self, name, reproduction=None, kwargs=None, run=None, machine_dependent=False, keep=None,
                 needs=()):
        self.name = name
        self.reproduction = reproduction
        self.kwargs = dict(kwargs or {})
        self.run = run
        self.machine_dependent = machine_dependent
        self.keep = keep or (lambda result: result)
        self.needs = needs

    def compute(self):
        """The result (JSON-ready) and the wall time it took, in seconds."""
        start = time.time()
        if self.run is not None:
            result = self.run(**self.kwargs)
        else:
            from brickrl.experiments.papers.reproduce import REPRODUCTIONS

            reproduction, _ = REPRODUCTIONS[self.reproduction]
            with tempfile.TemporaryDirectory() as scratch:
                result = reproduction(out_dir=os.path.join(scratch, self.name), **self.kwargs)
        return self.keep(json.loads(json.dumps(result))), time.time() - start

def _storage_summaries(result):
    """A storage result without its per-episode rows (megabytes at 3,000 episodes): each
    run's summary, ratios and leJOS text stay."""
    for experiment in result.get("runs", []) if "seeds" in result else [result]:
        for run in experiment["runs"]:
            run.pop("episodes", None)
    return result


def _beacon_curves(result):
    """soq-beacon without what no view reads (most of the result): per agent, the
    greedy-arrival curve keeps its episodes and median only; no per-test learning curve,
    no curve on the robot-minutes grid, no report or plot paths."""
    for key in ("report", "plot"):
        result.pop(key, None)
    for agent in result["agents"].values():
        agent.pop("learning_curve", None)
        agent.pop("curve_minutes", None)
        if "curve" in agent:
            agent["curve"] = {k: agent["curve"][k] for k in ("episodes", "median")}
    return result


def _line_text(result):
    """vamplew-line for its text summary: Table 1's rows of seed 0 of ``paper`` only
    (the text prints that seed; the rows of all seeds and variants are most of the
    result), no per-seed figures (their stats stay), no report."""
    result.pop("report", None)
    for name, variant in result["variants"].items():
        variant.pop("per_seed", None)
        variant.pop("before_first_lap", None)
        tables = variant.pop("table1", [])
        if name == "paper":
            variant["table1"] = tables[:1]
    return result


def _line_paper_variant(result, rows=True):
    """vamplew-line's ``paper`` variant only, as the Table 1 views read it: its
    ``stats``, ``success_rate`` and ``before_first_lap_stats``, and (``rows``) of Table 1's
    rows only each seed's training episodes before its first training lap."""
    result.pop("report", None)
    paper = result["variants"]["paper"]
    kept = {k: paper[k] for k in ("stats", "success_rate", "before_first_lap_stats")}
    if rows:
        kept["table1"] = [_before_train_lap(table) for table in paper["table1"]]
    result["variants"] = {"paper": kept}
    return result


def _before_train_lap(table):
    train = [r for r in table if r["mode"] == "train"]
    lap = next((r["episode"] for r in train if r["lap"]), None)
    return [r for r in train if lap is None or r["episode"] < lap]


def _storage_grid(episodes=200, seed=0):
    """The storage experiment on the toy grid seen by 1000-state x 8-action agents
    (``storage.Embedded``): the beacon task's table size on a task that visits about a
    dozen states an episode."""
    from brickrl.core import UntriedFirst
    from brickrl.core.toy_tasks import Grid

    from brickrl.experiments.papers.soq_storage import Embedded, registry_agents, storage_experiment

    make = registry_agents(1000, 8, alpha=0.3, gamma=0.95, epsilon=UntriedFirst(0.2, 0.99, 0.02))
    return storage_experiment(make, Embedded(Grid(), 1000, 8), episodes=episodes, seed=seed)


def _line_facts():
    """The simulated line follower's physical floor: the circuit's length, the Roverbot's
    speed at its forward power, and the fewest decisions a lap driven entirely forward
    can take."""
    import math

    from brickrl.sim import LineFollowSim

    sim = LineFollowSim()
    robot = sim.world.robot
    left, right = sim.task.commands[0]
    deg_s = robot.motors.speeds(left, right)[0]
    speed = deg_s / 360.0 * math.pi * robot.wheel_diameter_mm
    length = sim.track.length
    return {"circuit_mm": length, "forward_power": left, "forward_mm_s": speed, "period_ms": sim.task.period_ms,
            "floor_decisions": length / (speed * sim.task.period_ms / 1000.0)}


CHALLENGERS = (
    # (name in the result, registry agent, parameters beyond soq-beacon's BASE)
    ("q-learning", "q-learning", {}),
    ("soq", "soq", {}),
    ("soq-target", "soq", {"challenger": "target"}),
)
"""The challenger study: SOQ's one-step challenger (the default), its ``target`` variant,
and Q-learning, at soq-beacon's settings (agents.md, "SOQ as brickrl reads it")."""


def _challenger(seeds=10, episodes=1000, test_every=2, window=10):
    """Each agent of ``CHALLENGERS`` on the beacon task as soq-beacon trains it, and per
    seed the greedy arrival rate over its last ``window`` tests (one every
    ``test_every`` training episodes); ``stats`` and ``mean`` over seeds."""
    from brickrl.experiments.papers.soq_beacon import BASE
    from brickrl.experiments.report.stats import describe
    from brickrl.experiments.runs.config import RunConfig
    from brickrl.experiments.runs.groups import run_all
    from brickrl.experiments.runs.rows import split

    jobs = [(name, RunConfig("beacon", agent, episodes=episodes, seed=s, params=dict(BASE, **params),
                             test_every=test_every))
            for name, agent, params in CHALLENGERS for s in range(seeds)]
    with tempfile.TemporaryDirectory() as scratch:
        grouped = run_all(jobs, scratch, None)
    out = {"seeds": seeds, "episodes": episodes, "test_every": test_every, "window": window, "agents": {}}
    for name, agent, params in CHALLENGERS:
        rates = []
        for _, rows in grouped[name]:
            recent = split(rows)[1][-window:]
            rates.append(sum(r.metrics["arrived"] for r in recent) / float(len(recent)))
        out["agents"][name] = {"agent": agent, "params": dict(BASE, **params), "per_seed": rates,
                               "stats": describe(rates), "mean": sum(rates) / len(rates)}
    return out


def _walk(**kwargs):
    """vamplew-walk with the light sensor's noise, its height term or the task's dead band
    changed (``reproduce_vamplew_walk``'s arguments)."""
    from brickrl.experiments.papers.vamplew_walk import reproduce_vamplew_walk

    return reproduce_vamplew_walk(**kwargs)


def _demo(seeds=3, episodes=15):
    """``brickrl demo``'s summary (its replay's path left out)."""
    from brickrl.experiments.demo import run_demo

    with tempfile.TemporaryDirectory() as scratch:
        summary = run_demo(os.path.join(scratch, "demo"), seeds, episodes)
    summary.pop("replay", None)
    return summary


SB3 = ("torch", "stable_baselines3")
SB3_INSTALL = ("pip install torch --index-url https://download.pytorch.org/whl/cpu && pip install -e '.[sb3]' "
               "(docs/gymnasium.md)")


def _sb3(**kwargs):
    """``benchmarks/sb3_check.py``'s figures of one task: PPO at its defaults (needs
    torch and ``brickrl[sb3]``; its wall time is the machine's)."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks"))
    try:
        import sb3_check
    finally:
        sys.path.pop(0)
    sb3_check.torch.set_num_threads(1)
    task = kwargs.pop("task")
    if task == "line-follow":
        return sb3_check.line_follow(kwargs["steps"], kwargs["eval_every"], kwargs["seed"], False)
    return sb3_check.beacon(kwargs["steps"], kwargs["seed"], kwargs.get("crash_cost"))


CROSSOVER_POINTS = ([["line", n, 10] for n in (32, 64, 128, 256)] + [["soq", n, 100] for n in (32, 64, 128, 256)]
                    + [["line", 128, e] for e in (2, 30)] + [["soq", 128, e] for e in (4, 20)])
"""The crossover the docs quote: seeds at the reproductions' budgets, then other budgets at 128."""


def _crossover(points):
    from brickrl.experiments.engines.crossover import crossover

    return crossover([tuple(p) for p in points])


def _bench(steps=30000):
    from brickrl.experiments.engines.bench import measure

    return measure(steps)


BENCHMARKS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks")


def _benchmark(name):
    """The module ``benchmarks/NAME.py``, imported as the project's own benchmark."""
    sys.path.insert(0, BENCHMARKS)
    try:
        return importlib.import_module(name)
    finally:
        sys.path.pop(0)


MICROPYTHON_VERSION = ("import sys; v = sys.implementation.version; "
                       "print('.'.join(str(n) for n in v[:3]) + (' ' + v[3] if len(v) > 3 and v[3] else ''))")


def _micropython(name, *flags):
    """``benchmarks/NAME.py`` run under the ``micropython`` executable beside this Python
    (as the benchmark's own ``main`` runs it): (its JSON printout, its version), or
    (None, None) without one."""
    import shutil
    import subprocess

    exe = shutil.which("micropython", path=os.path.join(sys.prefix, "bin")) or shutil.which("micropython")
    if exe is None:
        return None, None
    script = os.path.join(BENCHMARKS, name + ".py")
    out = subprocess.run([exe] + list(flags) + [script], capture_output=True, text=True, check=True,
                         cwd=os.path.dirname(BENCHMARKS)).stdout
    version = subprocess.run([exe, "-c", MICROPYTHON_VERSION], capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1]), version.strip()


CORE_SPEED_STEPS = 20000
"""The steps ``benchmarks/core_speed.py`` times per agent (its ``main``, as micropython runs it)."""


def _core_speed():
    """``benchmarks/core_speed.py``: each core agent's act + learn steps per second under
    this CPython and under MicroPython, in the same run, beside its reference loop (rng
    draws); and the packed table sizes at its 1000 states x 8 actions."""
    from brickrl.core import BestActionTable, QTable

    bench = _benchmark("core_speed")
    micro, version = _micropython("core_speed")
    shape = (bench.STATES, bench.ACTIONS)
    cpython = bench.measure(CORE_SPEED_STEPS)
    return {"steps": CORE_SPEED_STEPS, "cpython": cpython, "micropython": micro, "micropython_version": version,
            "order": list(cpython), "reference": "rng draws (reference)", "states": shape[0],
            "actions": shape[1],
            "table_bytes": {"q": QTable(*shape).nbytes(), "best_action": BestActionTable(*shape).nbytes(),
                            "best_action_no_mask": BestActionTable(*shape, track_tried=False).nbytes()}}


def _store_speed():
    """``benchmarks/store_speed.py`` in memory: each strategy's save time under this
    CPython and under MicroPython, in the same run, and the journal's scan for changes."""
    bench = _benchmark("store_speed")
    micro, version = _micropython("store_speed", "-X", "heapsize=16M")
    return {"saves": bench.EPISODES, "states": bench.STATES, "actions": bench.ACTIONS,
            "cpython": _by_table(bench.measure()), "micropython": micro and _by_table(micro),
            "micropython_version": version}


def _by_table(measured):
    """store_speed's figures as {table: {strategy: figures}} and {"scan": {"chunked",
    "per_entry"}} (in ms), names a page's inline values can reach."""
    out = {"scan": {}}
    for name, value in measured.items():
        if name.startswith("scan "):
            out["scan"]["chunked" if "chunked" in name else "per_entry"] = value
        else:
            table, strategy = name.split(" ")
            out.setdefault(table, {})[strategy] = value
    return out


def _table_coverage(seed=0, checkpoints=(300, 3000, 10000)):
    """``benchmarks/soq_table_coverage.py``: which values of the beacon task's tables
    training reaches, and where Q-learning's untried values are."""
    return _benchmark("soq_table_coverage").coverage(seed, checkpoints)


GRID_CHALLENGERS = (
    # (label, SOQ's challenger, training episodes, epsilon)
    ("paper", "one-step", 300, 0.1),
    ("target", "target", 300, 0.1),
    ("target-1000", "target", 1000, 0.1),
    ("target-explore", "target", 300, 0.3),
)
"""The challenger on the toy grid (agents.md, "SOQ as brickrl reads it"): the paper's
one-step rule and the ``target`` variant at 300 episodes and epsilon 0.1, then the
variant with more episodes and with more exploration."""


def _grid_challenger(seeds=20, alpha=0.5, gamma=0.95, max_steps=200):
    """Of ``seeds`` seeds, how many SOQ agents of each ``GRID_CHALLENGERS`` row end their
    training on ``core.toy_tasks.Grid`` with a greedy policy that is a shortest path (a
    greedy test episode as long as ``Grid.shortest_path()``)."""
    from brickrl.core import SOQ, Random, run_episode
    from brickrl.core.toy_tasks import Grid

    grid = Grid()
    out = {"seeds": seeds, "alpha": alpha, "gamma": gamma, "shortest_path": grid.shortest_path(), "rows": {}}
    for label, challenger, episodes, epsilon in GRID_CHALLENGERS:
        shortest = []
        for seed in range(seeds):
            rng = Random(seed)
            agent = SOQ(grid.n_states, grid.n_actions, alpha=alpha, gamma=gamma, epsilon=epsilon, rng=rng,
                        challenger=challenger)
            for _ in range(episodes):
                run_episode(grid, agent, rng, max_steps)
            test = run_episode(grid, agent, rng, max_steps, greedy=True)
            shortest.append(test["steps"] == grid.shortest_path())
        out["rows"][label] = {"challenger": challenger, "episodes": episodes, "epsilon": epsilon,
                              "shortest": sum(shortest), "per_seed": shortest}
    return out


def _sim_facts():
    """The simulator's settings its page states, read from the code: the built-in mats'
    sizes and the vamplew circuit, the robots' slip and light noise, the line follower's
    and the beacon task's commands, rewards and decision periods."""
    import inspect

    from brickrl.core.tasks.beacon import BeaconTask
    from brickrl.sim import LineFollowSim
    from brickrl.sim.mats import make_mat
    from brickrl.sim.robots import TRACKED
    from brickrl.sim.sensors import LightModel

    mats = {}
    for name in ("vamplew", "gradient", "arena"):
        mat = make_mat(name)
        mats[name] = {"width_m": mat.width / 1000.0, "height_m": mat.height / 1000.0}
    sim = LineFollowSim()
    forward, turn = sim.task.commands[0], sim.task.commands[2]
    beacon = dict((k, v.default) for k, v in inspect.signature(BeaconTask.__init__).parameters.items()
                  if k in ("arrival_reward", "step_cost", "crash_cost"))
    return {"mats": mats, "circuit_m": sim.track.length / 1000.0,
            "tracked_slip_percent": 100.0 * TRACKED.slip, "light_noise_percent": LightModel().noise, "line_forward_power": forward[0],
            "line_turn_powers": list(turn), "line_period_ms": sim.task.period_ms, "beacon_rewards": beacon}


def _cost_presets():
    """``core.cost``'s presets: each one's latency per write call and throughput, and
    what one 4 KiB write then costs, as a throughput."""
    from brickrl.core.cost import PRESETS

    return dict((name, {"latency_ms": 1000.0 * m.latency, "throughput_mb_s": m.throughput / 1e6,
                        "write_4k_mb_s": 4096 / m.seconds(4096, 1) / 1e6}) for name, m in PRESETS.items())


FIGURES = {f.name: f for f in (
    Figure("vamplew-line", "vamplew-line", keep=_line_text),
    Figure("vamplew-line-paper", "vamplew-line", {"protocol": "paper"}, keep=_line_paper_variant),
    Figure("vamplew-line-paper-150", "vamplew-line", {"protocol": "paper", "surface_margin": 150},
           keep=_line_paper_variant),
    Figure("vamplew-line-paper-300", "vamplew-line", {"protocol": "paper", "surface_margin": 300},
           keep=_line_paper_variant),
    Figure("vamplew-line-ev3dev", "vamplew-line", {"timing": "ev3dev"},
           keep=lambda result: _line_paper_variant(result, rows=False)),
    Figure("vamplew-line-pybricks", "vamplew-line", {"timing": "pybricks"},
           keep=lambda result: _line_paper_variant(result, rows=False)),
    Figure("vamplew-line-paper-ev3dev", "vamplew-line", {"protocol": "paper", "timing": "ev3dev"},
           keep=lambda result: _line_paper_variant(result, rows=False)),
    Figure("vamplew-line-paper-pybricks", "vamplew-line", {"protocol": "paper", "timing": "pybricks"},
           keep=lambda result: _line_paper_variant(result, rows=False)),
    Figure("vamplew-line-robot", "vamplew-line", {"protocol": "paper", "robot": "vamplew"},
           keep=_line_paper_variant),
    Figure("soq-beacon", "soq-beacon", {"seeds": 12, "episodes": 3000}, keep=_beacon_curves),
    Figure("soq-beacon-1000", "soq-beacon", keep=_beacon_curves),
    Figure("soq-challenger", run=_challenger),
    Figure("vamplew-walk", "vamplew-walk"),
    Figure("vamplew-walk-quiet", run=_walk, kwargs={"light_noise": 0.0}),
    Figure("vamplew-walk-clean", run=_walk, kwargs={"light_noise": 0.0, "height_gain": 0.0}),
    Figure("vamplew-walk-dead-band", run=_walk, kwargs={"dead_band": 2}),
    Figure("demo", run=_demo),
    Figure("sb3-line", run=_sb3, kwargs={"task": "line-follow", "steps": 50000, "eval_every": 10000, "seed": 0},
           needs=SB3),
    Figure("sb3-beacon", run=_sb3, kwargs={"task": "beacon", "steps": 100000, "seed": 0}, needs=SB3),
    Figure("sb3-beacon-crash-1", run=_sb3, kwargs={"task": "beacon", "steps": 100000, "seed": 0, "crash_cost": 1},
           needs=SB3),
    Figure("soq-storage-50", "soq-storage", keep=_storage_summaries),
    Figure("soq-storage", "soq-storage", {"seeds": 3, "episodes": 100}, keep=_storage_summaries),
    Figure("soq-storage-300", "soq-storage", {"seeds": 3, "episodes": 300}, keep=_storage_summaries),
    Figure("soq-storage-3000", "soq-storage", {"seeds": 3, "episodes": 3000}, keep=_storage_summaries),
    Figure("storage-grid", run=_storage_grid, keep=_storage_summaries),
    Figure("line-facts", run=_line_facts),
    Figure("bench", run=_bench, machine_dependent=True),
    Figure("engine-crossover", run=_crossover, kwargs={"points": CROSSOVER_POINTS}, machine_dependent=True),
    Figure("core-speed", run=_core_speed, machine_dependent=True),
    Figure("store-speed", run=_store_speed, machine_dependent=True),
    Figure("soq-table-coverage", run=_table_coverage),
    Figure("grid-challenger", run=_grid_challenger),
    Figure("sim-facts", run=_sim_facts),
    Figure("cost-presets", run=_cost_presets),
)}
"""name -> the figure; the page that quotes it says its size."""


def path_of(name, figures_dir=FIGURES_DIR):
    return os.path.join(figures_dir, name + ".json")


def dumps(doc):
    """A figure file's text: sorted keys, so the same result gives the same bytes."""
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def make_figures(names=None, figures_dir=FIGURES_DIR, say=print):
    """Rerun ``names`` (default: every figure) and write their files; returns the names."""
    names = list(names or FIGURES)
    for name in names:
        missing = [m for m in _figure(name).needs if importlib.util.find_spec(m) is None]
        if missing:
            raise ValueError("figure {} needs {}: {}".format(name, " and ".join(missing), SB3_INSTALL))
    os.makedirs(figures_dir, exist_ok=True)
    for name in names:
        figure = FIGURES[name]
        say("figure {}: running {}".format(name, figure.reproduction or figure.run.__name__.strip("_")))
        result, seconds = figure.compute()
        doc = {"figure": name, "reproduction": figure.reproduction, "kwargs": figure.kwargs,
               "machine_dependent": figure.machine_dependent, "result": result,
               "run": {"seconds": seconds, "python": platform.python_version(), "machine": platform.machine(),
                       "cpus": os.cpu_count(), "load_1min": _load(), "ended_utc": time.strftime(
                           "%Y-%m-%dT%H:%M:%SZ", time.gmtime())}}
        with open(path_of(name, figures_dir), "w") as f:
            f.write(dumps(doc))
        say("figure {}: {:.0f} s, {}".format(name, seconds, path_of(name, figures_dir)))
    return names


def _load():
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def _figure(name):
    if name not in FIGURES:
        from brickrl.experiments.names import unknown_name

        raise unknown_name("figure", name, FIGURES)
    return FIGURES[name]


def load(name, figures_dir=FIGURES_DIR):
    """A figure file, as written by ``make_figures``."""
    _figure(name)
    path = path_of(name, figures_dir)
    if not os.path.exists(path):
        raise ValueError("{} is missing: run make figures".format(path))
    with open(path) as f:
        return json.load(f)


def value_at(doc, path):
    """The value at ``path`` (keys and indices joined by ``/``) of a figure file's result;
    ``@KEY`` is ``KEY`` of how it ran (``seconds``, its wall time; ``load_1min``)."""
    if path.startswith("@"):
        if path[1:] not in doc["run"]:
            raise ValueError("figure {} has no {} (run: {})".format(doc["figure"], path, ", ".join(sorted(doc["run"]))))
        return doc["run"][path[1:]]
    value = doc["result"]
    for key in path.split("/"):
        try:
            value = value[int(key)] if isinstance(value, list) else value[key]
        except (KeyError, IndexError, ValueError, TypeError):
            raise ValueError("figure {} has no {} (at {!r})".format(doc["figure"], path, key))
    return value


def formatted(value, spec):
    """``value`` by a format spec; ``qD`` writes a ``stats.describe`` dict as median
    [quartiles] with D digits, ``cD`` as median [bootstrap 95% CI]; None is "-"."""
    from tools.figure_views import ci, quartiles

    if value is None:
        return "-"
    if re.match(r"[qc]\d$", spec):
        return (quartiles if spec[0] == "q" else ci)(value, int(spec[1:]))
    return format(value, spec) if spec else str(value)


def inline_value(docs, path):
    """The value an inline marker names: ``path`` in the (first) figure file, or, for
    ``=NAME:ARG:...``, ``DERIVED[NAME](args, *results)``."""
    if not path.startswith("="):
        return value_at(docs[0], path)
    from tools.figure_views import DERIVED

    name, *args = path[1:].split(":")
    if name not in DERIVED:
        from brickrl.experiments.names import unknown_name

        raise unknown_name("derived figure", name, DERIVED)
    try:
        return DERIVED[name](args, *[d["result"] for d in docs])
    except (KeyError, IndexError, TypeError, ValueError) as e:
        raise ValueError("derived figure {} of {} failed: {!r}".format(
            path, ",".join(d["figure"] for d in docs), e))


BLOCK = re.compile(r"^([ \t]*)(<!-- figures: ([^ >]+)(?: ([^ >]+))? -->\n)(.*?)(<!-- /figures -->)", re.S | re.M)
"""A generated block; the indentation of its opening marker (a block inside a list item)
is given to every line of its body and to its closing marker."""
INLINE = re.compile(r"(<!-- figure: ([^ >]+) ([^ >]+)(?: ([^ >]+))? -->)(.*?)(<!-- /figure -->)")


def render(text, figures_dir=FIGURES_DIR):
    """``text`` (a page) with every generated block and inline value rewritten from the
    figure files."""
    from tools.figure_views import VIEWS

    cache = {}

    def doc(name):
        if name not in cache:
            cache[name] = load(name, figures_dir)
        return cache[name]

    def block(m):
        indent, names, view = m.group(1), m.group(3).split(","), m.group(4) or "text"
        if view not in VIEWS:
            from brickrl.experiments.names import unknown_name

            raise unknown_name("figure view", view, VIEWS)
        docs = [doc(n) for n in names]
        try:
            body = VIEWS[view](docs if len(docs) > 1 else docs[0])
        except (KeyError, IndexError, TypeError) as e:
            # A reproduction whose output changed, against a file made before: rerun it.
            raise ValueError("figure {} does not fit view {} ({!r}): run make figures NAMES=\"{}\"".format(
                m.group(3), view, e, " ".join(names)))
        lines = [indent + line if line else line for line in body.rstrip("\n").split("\n")]
        return indent + m.group(2) + "\n".join(lines) + "\n" + indent + m.group(6)

    def inline(m):
        docs = [doc(n) for n in m.group(2).split(",")]
        return m.group(1) + formatted(inline_value(docs, m.group(3)), m.group(4) or "") + m.group(6)

    return INLINE.sub(inline, BLOCK.sub(block, text))


def quoted(text):
    """The figure names the text's blocks and inline values use."""
    names = set()
    for m in BLOCK.finditer(text):
        names.update(m.group(3).split(","))
    for m in INLINE.finditer(text):
        names.update(m.group(2).split(","))
    return names


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m tools.figures", description=(
        "Rerun the figures into docs/figures/NAME.json and rewrite the generated parts of the pages "
        "(README.md and docs/**/*.md)."))
    parser.add_argument("names", nargs="*", help="Figures to rerun (default: all); {}.".format(", ".join(FIGURES)))
    parser.add_argument("--render-only", action="store_true", help="Only rewrite the pages from the files.")
    parser.add_argument("--page", action="append", dest="pages",
                        help="A page to rewrite (repeatable; default: README.md and every page of docs/).")
    parser.add_argument("--dir", default=FIGURES_DIR, help="Where the figure files are.")
    args = parser.parse_args(argv)
    try:
        if not args.render_only:
            make_figures(args.names, args.dir)
        rewritten = {}
        for page in args.pages or pages():
            with open(page) as f:
                text = f.read()
            if quoted(text):
                rewritten[page] = (text, render(text, args.dir))
    except (OSError, ValueError) as e:
        print("error: {}".format(e), file=sys.stderr)
        return 2
    # Every page rendered before any is written: a bad marker leaves all of them as they were.
    for page, (text, new) in rewritten.items():
        if new != text:
            with open(page, "w") as f:
                f.write(new)
        print("{}: {}".format(page, "rewritten" if new != text else "unchanged"))
    if not rewritten:
        print("no page quotes a figure")
    return 0


if __name__ == "__main__":
    sys.exit(main())
