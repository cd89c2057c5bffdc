"""How figure files appear in the README (``figures.render``).

``VIEWS[name](doc or docs)`` renders a block; ``DERIVED[name](args, *results)`` is an
inline value computed from one or more results (``<!-- figure: A,B =NAME:ARGS SPEC -->``);
``quartiles(stats, digits)`` writes a ``stats.describe`` dict as "median [q1-q3]",
which inline values ask for with the spec ``qD``.
"""


def number(value, digits=0):
    return "{:,.{d}f}".format(value, d=digits)


def quartiles(stats, digits=0):
    """Median [quartiles] with thousands separators, and ``n = k of n`` when some seeds
    have no figure."""
    if stats["median"] is None:
        return "- (n = 0 of {})".format(stats["n"])
    text = "{} [{}-{}]".format(number(stats["median"], digits), number(stats["q1"], digits),
                               number(stats["q3"], digits))
    return text + (", n = {} of {}".format(stats["n_value"], stats["n"]) if stats["n_missing"] else "")


def span(values, digits=0, fmt=None):
    """``a`` or ``a-b`` (min-max) of ``values``, as numbers with ``digits`` or by ``fmt``;
    "-" if a value is missing."""
    if None in values:
        return "-"
    write = fmt or (lambda v: number(v, digits))
    low, high = write(min(values)), write(max(values))
    return low if low == high else "{}-{}".format(low, high)


def text(doc):
    """The reproduction's own text summary, fenced."""
    from .figures import FIGURES

    return "```text\n" + FIGURES[doc["figure"]].text(doc["result"]) + "\n```"


def _table(head, rows, right_from=1):
    lines = ["| " + " | ".join(str(c) for c in head) + " |",
             "| " + " | ".join("---" if i < right_from else "---:" for i in range(len(head))) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


BENCH_ROWS = (
    # (label, steps/s key, ratio key as bench.measure names it)
    ("CartPole-v1, random policy (reference)", "cartpole_random_steps_per_s", None),
    ("line-follow, linear Sarsa learning (scalar engine)", "line_follow_linear_sarsa_steps_per_s",
     "line_follow_vs_cartpole"),
    ("beacon, SOQ learning (scalar engine)", "beacon_soq_steps_per_s", "beacon_vs_cartpole"),
    ("line-follow, batch of {n} seeds (`--engine batch`)", "batch_line_follow_steps_per_s",
     "batch_line_follow_vs_cartpole"),
    ("beacon, batch of {n} seeds (`--engine batch`)", "batch_beacon_steps_per_s", "batch_beacon_vs_cartpole"),
    ("walker, linear Sarsa learning (scalar engine)", "walker_linear_sarsa_steps_per_s", "walker_vs_cartpole"),
    ("walker, batch of {n} seeds (`--engine batch`)", "batch_walker_steps_per_s", "batch_walker_vs_cartpole"),
    ("a default `brickrl train line-follow --agent linear-sarsa`, end to end", "train_line_follow_steps_per_s",
     "train_line_follow_vs_cartpole"),
)


def bench(doc):
    """``brickrl bench --json`` as the README's table: steps/s and bench's own ratio to
    CartPole (the end-to-end train is against the larger of two references around it)."""
    r = doc["result"]
    rows = [(label.format(n=r.get("batch_n")), number(r[key]), "{:.2f}".format(r[ratio] if ratio else 1.0))
            for label, key, ratio in BENCH_ROWS if key in r]
    return _table(("workload", "steps/s", "x CartPole"), rows)


def beacon(doc):
    """soq-beacon's agents: arrival, steps, table, the robot's clock and the thresholds."""
    r = doc["result"]
    keys = ["{:g}".format(t) for t in r["thresholds"]]
    head = ["agent", "greedy arrival rate", "greedy steps to the beacon", "table bytes", "flash min per episode",
            "robot min per episode"] + ["to {}: episodes / robot min".format(k) for k in keys]
    names = {"q-learning": "q-learning, uniform exploration", "q-learning-untried": "q-learning, untried first"}
    rows = []
    for name, a in r["agents"].items():
        row = [names.get(name, name), quartiles(a["greedy_arrival_rate"], 2), quartiles(a["greedy_steps_to_beacon"])]
        if "reach" in a:
            row += [number(a["table_bytes"]), "{:.2f}".format(a["flash_minutes_per_episode"]),
                    "{:.2f}".format(a["robot_minutes_per_episode"]["median"])]
            row += ["{} / {}".format(quartiles(a["reach"][k]["episodes"]), quartiles(a["reach"][k]["robot_minutes"]))
                    for k in keys]
        else:
            row += ["-"] * (3 + len(keys))
        rows.append(row)
    return _table(head, rows)


def walk(doc):
    """vamplew-walk's two observations: the paper's failure, convergence, progress, speed."""
    r = doc["result"]
    p, e = r["paper"], r["encoders"]
    pct = "{:.0%}".format
    speed = "{:.1f} ({:.1f})".format
    rows = [
        ('greedy test "both on" (>= {:.0%} of steps) and < {:g} mm ahead'.format(
            r["settings"]["both_on_share"], r["settings"]["no_progress_mm"]),
         pct(p["both_on_no_progress_fraction"]), pct(e["both_on_no_progress_fraction"])),
        ('greedy test converged to "both on"', pct(p["both_on_fraction"]), pct(e["both_on_fraction"])),
        ("greedy test ended >= {:g} mm ahead".format(r["settings"]["no_progress_mm"]),
         pct(p["forward_fraction"]), pct(e["forward_fraction"])),
        ("mean (median) test speed, mm/s", speed(p["mean_speed_mm_s"], p["median_speed_mm_s"]),
         speed(e["mean_speed_mm_s"], e["median_speed_mm_s"])),
    ]
    return _table(("", "paper's observation", "with encoder angles"), rows)


def walk_pauses(doc):
    """vamplew-walk's heuristic pause sweep: mean speed and range over seeds, the best in bold."""
    r = doc["result"]
    best = r["best_heuristic"]["pause"]
    bold = lambda h, t: "**{}**".format(t) if h["pause"] == best else t
    head = ["pause (steps)"] + [bold(h, h["pause"]) for h in r["heuristic"]]
    rows = [["speed"] + [bold(h, "{:.1f}".format(h["mean_speed_mm_s"])) for h in r["heuristic"]],
            ["range"] + ["{:.1f}-{:.1f}".format(h["min_speed_mm_s"], h["max_speed_mm_s"]) for h in r["heuristic"]]]
    return _table(head, rows)


def _storage_summaries(result):
    """{(agent, strategy): summary} of one storage_experiment result."""
    return dict(((run["summary"]["agent"], run["summary"]["strategy"]), run["summary"]) for run in result["runs"])


def storage_grid(doc):
    """The storage experiment of one seed: bytes per episode and simulated seconds per save."""
    rows = []
    for (agent, strategy), s in _storage_summaries(doc["result"]).items():
        rows.append((agent, strategy, number(s["bytes_per_episode"]), number(s["bytes_per_episode_after_first"]),
                     "{:.4f}".format(s["seconds_per_episode"]["ev3dev-sd"]),
                     "{:.2f}".format(s["seconds_per_episode"]["lejos-paper"])))
    return _table(("agent", "strategy", "bytes/episode", "after the first", "ev3dev-sd s/episode",
                   "lejos-paper s/episode"), rows, right_from=2)


def storage_seeds(doc):
    """``reproduce soq-storage`` over its seeds: each figure's range over seeds."""
    runs = [_storage_summaries(r) for r in doc["result"]["runs"]]
    rows = []
    for key in runs[0]:
        ss = [run[key] for run in runs]
        rows.append(key + (span([s["bytes_per_episode"] for s in ss]),
                           span([s["seconds_per_episode"]["lejos-paper"] for s in ss], 1),
                           span([s["seconds_per_episode"]["ev3dev-sd"] for s in ss], 4)))
    return _table(("agent", "strategy", "bytes/episode", "lejos-paper s/episode", "ev3dev-sd s/episode"), rows,
                  right_from=2)


def lejos(docs):
    """The two baselines as leJOS text, one row per figure (size): as learned, and with
    every value learned, beside the paper's minutes."""
    rows = []
    for doc in docs:
        r = doc["result"]
        seeds = [run["seed"] for run in r["runs"]]
        texts = [dict((t["agent"], t) for t in run["lejos_text"]) for run in r["runs"]]
        row = ["{} ({})".format(number(r["episodes"]), "seed 0" if seeds == [0] else "seeds {}-{}".format(
            seeds[0], seeds[-1]))]
        for agent in ("q-learning", "soq"):
            ts = [t[agent] for t in texts]
            row += ["{} KB, {} learned".format(span([t["bytes"] / 1024.0 for t in ts], 1),
                                               span([t["learned"] for t in ts], fmt="{:.0%}".format)),
                    span([t["minutes"] for t in ts], 2), span([t["full_minutes"] for t in ts], 2)]
        rows.append(row)
    return _table(("episodes (seeds)", "Q-learning table", "min per refresh (paper: 8)", "every value learned",
                   "SOQ table", "min per refresh (paper: 1)", "every value learned"), rows)


CROSSOVER_LABELS = {"line": "line-follow, paper settings", "soq": "beacon SOQ", "q-learning": "beacon Q-learning"}


def crossover(doc):
    """``experiments.crossover``'s points as scalar time over batch time (above 1 the batch
    wins): one row per seed count, one column per workload and budget."""
    points = doc["result"]["points"]
    columns = []
    for p in points:
        key = (p["workload"], p["episodes"])
        if key not in columns and sum(1 for q in points if (q["workload"], q["episodes"]) == key) > 1:
            columns.append(key)
    seeds = sorted({p["seeds"] for p in points if (p["workload"], p["episodes"]) in columns})
    at = {(p["workload"], p["episodes"], p["seeds"]): p["batch_vs_scalar"] for p in points}
    rows = [[n] + ["{:.2f}".format(at[w, e, n]) if (w, e, n) in at else "" for w, e in columns] for n in seeds]
    return _table(["seeds"] + ["{}, {} episodes".format(CROSSOVER_LABELS[w], e) for w, e in columns], rows)


def crossover_budgets(doc):
    """The points at 128 seeds, every budget: scalar time over batch time."""
    points = [p for p in doc["result"]["points"] if p["seeds"] == 128]
    rows = [(CROSSOVER_LABELS[p["workload"]], p["episodes"], "{:.2f}".format(p["batch_vs_scalar"]))
            for p in sorted(points, key=lambda p: (p["workload"], p["episodes"]))]
    return _table(("workload, 128 seeds", "episodes", "scalar time / batch time"), rows)


VIEWS = {"text": text, "bench": bench, "beacon": beacon, "walk": walk, "walk-pauses": walk_pauses,
         "storage-grid": storage_grid, "storage-seeds": storage_seeds, "lejos": lejos,
         "crossover": crossover, "crossover-budgets": crossover_budgets}


def _journal_ratio(args, result):
    """1/N: the journal's bytes per episode over the whole rewrite's, for agent
    ``args[0]`` over ``args[1]`` ("all_episodes" or "after_first"), as a range over seeds."""
    agent, which = args
    results = result["runs"] if "seeds" in result else [result]  # reproduce's seeds, or one experiment
    return span([1 / r["ratios"][agent][which] for r in results], fmt="1/{:.0f}".format)


def _floor_ratio(args, facts, line):
    """The physical floor of a lap over the heuristic's lap."""
    return facts["floor_decisions"] / line["heuristic_lap_steps"]


def _walk_count(args, walk):
    """How many seeds of ``args[0]`` (paper or encoders) have ``args[1]`` true."""
    return sum(1 for s in walk[args[0]]["per_seed"] if all(s[k] for k in args[1].split("+")))


def _walk_beat(args, walk):
    """Seeds of ``args[0]`` faster than the best heuristic."""
    best = walk["best_heuristic"]["speed_mm_s"]
    return sum(1 for s in walk[args[0]]["per_seed"] if s["speed_mm_s"] > best)


def _walk_fastest(args, walk):
    return max(s["speed_mm_s"] for s in walk[args[0]]["per_seed"])


def _storage_span(args, result):
    """The range over seeds of a summary figure at path ``args[2]`` of (agent, strategy),
    with ``args[3]`` digits (default 0)."""
    agent, strategy, key = args[:3]
    digits = int(args[3]) if len(args) > 3 else 0
    values = []
    for r in result["runs"]:
        s = _storage_summaries(r)[(agent, strategy)]
        values.append(_at(s, key))
    return span(values, digits)


def _lejos_span(args, result):
    """The range over seeds of a leJOS text figure ``args[1]`` of agent ``args[0]``."""
    agent, key = args[:2]
    digits = int(args[2]) if len(args) > 2 else 2
    values = [t[key] for r in result["runs"] for t in r["lejos_text"] if t["agent"] == agent]
    scale = 100.0 if key == "learned" else 1.0
    return span([v * scale for v in values], digits)


def _at(result, path):
    for key in path.split("/"):
        result = result[int(key)] if isinstance(result, list) else result[key]
    return result


def _ratio(args, result):
    """The value at path ``args[0]`` over the value at ``args[1]``."""
    return _at(result, args[0]) / _at(result, args[1])


def _curve_block(args, result):
    """The mean of agent ``args[0]``'s greedy-arrival curve (median over seeds) over its
    tests in the ``args[2]`` ("first" or "last") block of ``args[1]`` training episodes."""
    agent, size, which = args[0], int(args[1]), args[2]
    curve = result["agents"][agent]["curve"]
    blocks = {}
    for episode, median in zip(curve["episodes"], curve["median"]):
        blocks.setdefault((episode - 1) // size, []).append(median)
    block = blocks[min(blocks) if which == "first" else max(blocks)]
    return sum(block) / len(block)


DERIVED = {"ratio": _ratio, "curve-block": _curve_block, "journal-ratio": _journal_ratio, "floor-ratio": _floor_ratio, "walk-count": _walk_count,
           "walk-beat": _walk_beat, "walk-fastest": _walk_fastest, "storage-span": _storage_span,
           "lejos-span": _lejos_span}
