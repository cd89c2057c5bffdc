"""Vamplew's walking experiment (Sections 3.1, 4, 5.1 and 6), over many seeds.

Three measurements, each from the truth (``WalkerSim.info()["distance_mm"]``), never
from the noisy light signal the robot learns from:

1. The paper's observation (step counts): linear Sarsa with the paper's parameters
   (epsilon 0.05, alpha 0.1, gamma 0.9, small random initial weights; Section 4)
   trains, then a greedy test episode starts from the symmetric resting position.
   Section 5.1: it converged to "both motors on", and made no progress in tests.
2. The same with the motor encoder angles in the observation (Section 6's fix).
3. The heuristic gait (Section 3.1) for each pause length.

Episodes are played by the trainer's ``engine.Engine`` (its fused loop,
``fused_walker.py``, for the learners): each seed seeds the agent's ``core.Random``
and, with the episode number, each episode's world (light noise, motor jitter), so
the same arguments give the same result. With ``engine="batch"`` the learners of both
observations, then the heuristic robots, play in lockstep (``batch_walker.py``): the
same initial weights, other samples of the noise and exploration (one NumPy
generator seeded by the seeds), so the figures agree over seeds, not seed by seed.
"""

from brickrl.core import LinearSarsa, Random
from brickrl.core.tasks.walker import BOTH, PauseGait
from brickrl.sim.sensors import LightModel
from brickrl.sim.walker import LIGHT, WalkerSim

from ..engines.batch_walker import BatchWalker
from ..engines.episode import Engine
from ..engines.choice import CHOICES
from ..registry import HeuristicAgent
from ..tasks.walker import SPEC
from ..taskview import view

NO_PROGRESS_MM = 10.0
"""A test episode that ends less than this far ahead made no forward progress."""
BOTH_ON_SHARE = 0.9
"""A greedy policy that picks "both on" on at least this share of test steps has
converged to it."""
PAPER = dict(alpha=0.1, gamma=0.9, epsilon=0.05, init_scale=0.01)
"""Vamplew, Section 4: 5% random actions, learning rate 0.1, discount 0.9; Section
3.1: small random initial weights."""


def _test(engine, episode, test_steps):
    """One greedy test episode from the symmetric start, played by ``engine``; its true
    distance and speed, and the share of its steps that chose "both on"."""
    engine.max_steps = test_steps
    row, trace = engine.play(episode, "test", record=True)
    actions = [action for _, action, _, _ in trace[1:]]
    return {"distance_mm": row.metrics["distance_mm"], "speed_mm_s": row.metrics["speed_mm_s"],
            "both_share": actions.count(BOTH) / float(len(actions))}


def _new_learner(seed, encoders, sim_options):
    sim = WalkerSim(seed=seed, encoders=encoders, **sim_options)
    return sim, LinearSarsa(sim.n_features, sim.n_actions, rng=Random(seed), **PAPER)


def _judged(result, seed):
    result["seed"] = seed
    result["both_on"] = result["both_share"] >= BOTH_ON_SHARE
    result["no_progress"] = result["distance_mm"] < NO_PROGRESS_MM
    return result


def _learner(seed, encoders, episodes, steps, test_steps, sim_options):
    sim, agent = _new_learner(seed, encoders, sim_options)
    engine = Engine(SPEC, view(sim, {}, tabular=False), agent, steps, seed)
    for episode in range(episodes):
        engine.play(episode, "train")
    return _judged(_test(engine, episodes, test_steps), seed)


def _summary(runs):
    n = float(len(runs))
    speeds = sorted(r["speed_mm_s"] for r in runs)
    return {
        "both_on_no_progress_fraction": sum(r["both_on"] and r["no_progress"] for r in runs) / n,
        "both_on_fraction": sum(r["both_on"] for r in runs) / n,
        "forward_fraction": sum(not r["no_progress"] for r in runs) / n,
        "mean_speed_mm_s": sum(speeds) / n,
        "median_speed_mm_s": speeds[len(speeds) // 2],
        "per_seed": runs,
    }


def _heuristic(pause, seeds, test_steps, sim_options):
    speeds = []
    for seed in seeds:
        sim = WalkerSim(seed=seed, **sim_options)
        gait = PauseGait(pause)
        agent = HeuristicAgent(lambda: gait.act(sim.brick), gait.reset)
        speeds.append(_test(Engine(SPEC, view(sim, {}, tabular=False), agent, test_steps, seed), 0,
                            test_steps)["speed_mm_s"])
    return {"pause": pause, "mean_speed_mm_s": sum(speeds) / len(speeds),
            "min_speed_mm_s": min(speeds), "max_speed_mm_s": max(speeds)}


def _tested(row, counts):
    """A batch's test row as ``_test`` reports it; ``counts``: its decisions per action."""
    return {"distance_mm": row.metrics["distance_mm"], "speed_mm_s": row.metrics["speed_mm_s"],
            "both_share": counts[BOTH] / float(sum(counts))}


def _batched(seed_list, pauses, episodes, steps, test_steps, sim_options):
    """The learners of both observations in one batch, then the heuristic robots in
    another: (paper runs, encoder runs, heuristic table), as the scalar functions give."""
    pairs = [_new_learner(s, encoders, sim_options) for encoders in (False, True) for s in seed_list]
    plan = [(e, "train") for e in range(episodes)] + [(episodes, "test")]
    batch = BatchWalker([p[0] for p in pairs], [p[1] for p in pairs], [plan] * len(pairs),
                        {"train": steps, "test": test_steps}, seed_list + [len(seed_list)], SPEC)
    rows = batch.run()
    runs = [_judged(_tested(r[-1], a[-1]), seed) for r, a, seed in zip(rows, batch.actions, seed_list * 2)]
    gaits = [(p, s) for p in pauses for s in seed_list]
    batch = BatchWalker([WalkerSim(seed=s, **sim_options) for _, s in gaits], [p for p, _ in gaits],
                        [[(0, "test")]] * len(gaits), {"test": test_steps}, seed_list + [len(gaits)], SPEC)
    speeds = [rows[-1].metrics["speed_mm_s"] for rows in batch.run()]
    table = []
    for k, pause in enumerate(pauses):
        mine = speeds[k * len(seed_list):(k + 1) * len(seed_list)]
        table.append({"pause": pause, "mean_speed_mm_s": sum(mine) / len(mine), "min_speed_mm_s": min(mine),
                      "max_speed_mm_s": max(mine)})
    return runs[:len(seed_list)], runs[len(seed_list):], table


def _checked(seeds, pauses, engine, light_drift):
    """The reproduction's seeds, pauses and engine ("auto" resolved: the batch models no light
    drift), refused before any work."""
    seeds = int(seeds)
    if seeds < 1:
        raise ValueError("seeds must be >= 1, got {!r}".format(seeds))
    pauses = list(pauses)
    if not pauses:
        raise ValueError("pauses must list at least one pause length")
    for pause in pauses:
        PauseGait(pause)  # refuses a bad pause length
    if engine not in CHOICES:
        raise ValueError("engine must be one of {}, got {!r}".format(", ".join(CHOICES), engine))
    if engine == "auto":
        engine = "batch" if seeds >= SPEC.batch_seeds and light_drift is None else "scalar"
    return seeds, pauses, engine


def reproduce_vamplew_walk(seeds=20, episodes=100, steps=200, test_steps=200, pauses=tuple(range(13)),
                           light_noise=LIGHT.noise, height_gain=LIGHT.height_gain, first_seed=0,
                           engine="auto", light_drift=None, **sim_options):
    """Run the three measurements and return a JSON-ready dict.

    Args:
        seeds: number of seeds (the paper could not afford statistics; Section 4).
        episodes: training episodes per seed, each at most ``steps`` decisions.
        test_steps: decisions in each greedy or heuristic test episode.
        pauses: the heuristic's pause lengths to sweep (decision steps).
        light_noise: the light sensor's noise span in % of range (Vamplew: up to 10).
        height_gain: fraction of the reading lost per mm the sensor rises as the body
            rocks (Section 5.1: worse with changes of height).
        first_seed: seeds are ``first_seed .. first_seed + seeds - 1``.
        engine: "scalar" (each seed's episodes as the trainer plays them, bit for bit),
            "batch" (all seeds in lockstep, ``batch_walker``) or "auto" (the batch from
            ``SPEC.batch_seeds`` seeds, unless there is a ``light_drift``).
        light_drift: a ``sim.light_drift.LightDrift`` of the reading as the body moves
            (Section 5.1), or None; the fast engines do not model it (the layered loop).
        sim_options: passed to ``WalkerSim`` (legs, stop_action, dead_band, period_ms).

    Returns:
        dict with
        ``settings``: the arguments, the engine that played them, the agent's
        parameters, and the thresholds;
        ``paper`` and ``encoders``: for the step-count and the encoder observation,
        ``both_on_no_progress_fraction`` (share of seeds whose greedy test chose
        "both on" on >= 90% of steps and ended < 10 mm ahead: the paper's failure),
        ``both_on_fraction``, ``forward_fraction`` (test ended >= 10 mm ahead),
        ``mean_speed_mm_s`` and ``median_speed_mm_s`` over seeds, and ``per_seed``
        (seed, distance_mm, speed_mm_s, both_share, both_on, no_progress);
        ``heuristic``: one row per pause (pause, mean/min/max_speed_mm_s over seeds);
        ``best_heuristic``: the fastest row; ``encoders_beat_best_heuristic``: whether
        the encoder learner's mean test speed exceeds it. Speeds are true distance
        over simulated time, in mm/s.
    """
    seeds, pauses, engine = _checked(seeds, pauses, engine, light_drift)
    sim_options = dict(sim_options, light=LightModel(LIGHT.footprint_mm, light_noise, height_gain, light_drift))
    seed_list = list(range(first_seed, first_seed + seeds))
    if engine == "batch":
        paper, encoders, table = _batched(seed_list, pauses, episodes, steps, test_steps, sim_options)
    else:
        paper = [_learner(s, False, episodes, steps, test_steps, sim_options) for s in seed_list]
        encoders = [_learner(s, True, episodes, steps, test_steps, sim_options) for s in seed_list]
        table = [_heuristic(p, seed_list, test_steps, sim_options) for p in pauses]
    best = max(table, key=lambda row: row["mean_speed_mm_s"])
    encoders = _summary(encoders)
    return {
        "settings": {"seeds": seed_list, "engine": engine, "episodes": episodes, "steps": steps,
                     "test_steps": test_steps,
                     "light_noise": light_noise, "height_gain": height_gain, "agent": dict(PAPER),
                     "light_drift": None if light_drift is None else
                     {"sigma": light_drift.sigma, "tau_ms": light_drift.tau_ms},
                     "no_progress_mm": NO_PROGRESS_MM, "both_on_share": BOTH_ON_SHARE},
        "paper": _summary(paper),
        "encoders": encoders,
        "heuristic": table,
        "best_heuristic": {"pause": best["pause"], "speed_mm_s": best["mean_speed_mm_s"]},
        "encoders_beat_best_heuristic": encoders["mean_speed_mm_s"] > best["mean_speed_mm_s"],
    }


def format_walk(result):
    """The reproduction as a short text table."""
    s = result["settings"]
    lines = ["vamplew-walk: {} seeds x {} training episodes, greedy tests from the symmetric start{}".format(
        len(s["seeds"]), s["episodes"], " (batched engine)" if s.get("engine") == "batch" else "")]
    lines.append("{:<22} {:>22} {:>12} {:>12} {:>14}".format(
        "observation", "both on, no progress", "both on", "forward", "speed mm/s"))
    for key, name in (("paper", "paper (step counts)"), ("encoders", "with encoder angles")):
        r = result[key]
        lines.append("{:<22} {:>22.0%} {:>12.0%} {:>12.0%} {:>14.1f}".format(
            name, r["both_on_no_progress_fraction"], r["both_on_fraction"], r["forward_fraction"],
            r["mean_speed_mm_s"]))
    lines.append("heuristic pause sweep (mean mm/s over seeds): " + ", ".join(
        "{}: {:.1f}".format(h["pause"], h["mean_speed_mm_s"]) for h in result["heuristic"]))
    best = result["best_heuristic"]
    lines.append("best heuristic: pause {} at {:.1f} mm/s; encoder learner faster: {}".format(
        best["pause"], best["speed_mm_s"], result["encoders_beat_best_heuristic"]))
    return "\n".join(lines)
