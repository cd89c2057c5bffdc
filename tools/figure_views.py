"""How figure files appear in the documentation's pages (``figures.render``).

``VIEWS[name](doc or docs)`` renders a block; ``DERIVED[name](args, *results)`` is an
inline value computed from one or more results (``<!-- figure: A,B =NAME:ARGS SPEC -->``);
``quartiles(stats, digits)`` writes a ``stats.describe`` dict as "median [q1-q3]",
which inline values ask for with the spec ``qD``, and ``ci(stats, digits)`` as "median
[bootstrap 95% CI]", the spec ``cD``.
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
    """The reproduction's own text summary (``reproduce.REPRODUCTIONS``), fenced."""
    from brickrl.experiments.papers.reproduce import REPRODUCTIONS

    if doc["reproduction"] is None:
        raise ValueError("figure {} is not a reproduction: name a view".format(doc["figure"]))
    return "```text\n" + REPRODUCTIONS[doc["reproduction"]][1](doc["result"]) + "\n```"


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
    """``brickrl bench --json`` as the speed page's table: steps/s and bench's own ratio to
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


def ci(stats, digits=0):
    """Median [bootstrap 95% CI of the median], one number when the interval is a point,
    and ``n = k of n`` when some seeds have no figure."""
    if stats["median"] is None:
        return "- (n = 0 of {})".format(stats["n"])
    low, mid, high = (number(stats[k], digits) for k in ("ci_low", "median", "ci_high"))
    text = mid if low == mid == high else "{} [{}-{}]".format(mid, low, high)
    return text + (", n = {} of {}".format(stats["n_value"], stats["n"]) if stats["n_missing"] else "")


def _line_options(result):
    """The line-follow task's options a vamplew-line result ran with (defaults filled)."""
    from brickrl.experiments.tasks import task_spec

    return task_spec("line-follow").resolve(result.get("task_options", {}))


def _before_lap_rows(result):
    """The ``paper`` variant's training episodes before each seed's first training lap,
    all seeds (``figures._line_paper_variant`` keeps only those rows)."""
    return [r for table in result["variants"]["paper"]["table1"] for r in table
            if r["mode"] == "train" and not r["lap"]]


def _cut(rows, result):
    """Of ``rows``, the episodes cut at the task's decision limit (``max_steps``)."""
    limit = _line_options(result)["max_steps"]
    return sum(1 for r in rows if r["decisions"] >= limit)


def line_table1(docs):
    """Table 1 beside vamplew-line's ``paper`` variant under ``--protocol paper`` and
    ``every`` (files: the paper protocol's, then every's): the experience before the
    first laps, medians [bootstrap 95% CI] over seeds, episodes from 0."""
    paper_doc, every_doc = docs
    result = paper_doc["result"]
    table = result["paper"]["table1"]
    t1 = result["paper"]["before_first_lap"]
    runs = [d["result"]["variants"]["paper"]["before_first_lap_stats"] for d in docs]
    t1_train = [r["on_track"] for r in table if r["mode"] == "train" and r["episode"] < t1["train_lap_episode"]]
    ours = [r["on_track"] for r in _before_lap_rows(result)]

    def cells(key, same=True):
        # Training is the same under both protocols (tests do not learn): say so when it is.
        figures = [ci(st[key]) for st in runs]
        return figures[:1] + (["the same"] if same and figures[1] == figures[0] else figures[1:])

    def lap(st):
        return "{}, x{}".format(ci(st["test_lap_decisions"]), ci(st["test_lap_ratio"], 2))

    episodes = [d["result"]["episodes"] for d in docs]
    rows = [
        ["first training lap (episode)", number(t1["train_lap_episode"])] + cells("train_lap_episode"),
        ["on-track decisions before it", "{} ({} per episode)".format(number(t1["on_track_before_train_lap"]),
                                                                      span(t1_train)),
         *["{} ({} per episode, median {})".format(c, span(ours), number(_median(ours))) if i == 0 else c
           for i, c in enumerate(cells("on_track_before_train_lap"))]],
        ["all decisions before it", "not reported"] + cells("decisions_before_train_lap"),
        ["first greedy lap: after training episode", number(t1["test_lap_episode"])] + cells("test_lap_episode",
                                                                                            same=False),
        ["its decisions, x the heuristic", "{}, x{:.2f}".format(number(t1["test_lap_decisions"]), t1["test_lap_ratio"]),
         lap(runs[0]), lap(runs[1])],
        ["greedy tests up to and including it", number(t1["tests_to_test_lap"])] + cells("tests_to_test_lap",
                                                                                          same=False),
        ["greedy tests in the run", "{} in {} episodes".format(t1["tests"], max(r["episode"] for r in table) + 1)]
        + ["{} in {}".format(ci(st["tests"]), n) for st, n in zip(runs, episodes)],
    ]
    return _table(("figure", "Table 1", "brickrl, `--protocol paper`", "brickrl, `--protocol every`"), rows)


def _median(values):
    values = sorted(values)
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2.0


def line_margins(docs):
    """vamplew-line's ``paper`` variant under ``--protocol paper`` at several surface
    margins, one row per file: the experience before the first laps (median [CI])."""
    docs = _listed(docs)
    default = _line_options({})["surface_margin"]
    limit = _line_options(docs[0]["result"])["max_steps"]
    rows = []
    for doc in docs:
        r = doc["result"]
        st = r["variants"]["paper"]["before_first_lap_stats"]
        margin = _line_options(r)["surface_margin"]
        before = _before_lap_rows(r)
        rows.append(["{:g} mm{}".format(margin, " (default)" if margin == default else ""),
                     ci(st["train_lap_episode"]), ci(st["on_track_before_train_lap"]),
                     ci(st["decisions_before_train_lap"]), "{} of {}".format(_cut(before, r), len(before)),
                     "{}, {}".format(ci(st["test_lap_episode"]), ci(st["test_lap_decisions"]))])
    return _table(("margin", "first training lap", "on-track decisions before it", "all decisions before it",
                   "of the episodes before it, cut at {}".format(number(limit)),
                   "first greedy lap: after episode, decisions"), rows)


def _listed(docs):
    """A block's files as a list (a block of one file gives the file)."""
    return docs if isinstance(docs, list) else [docs]


def _timing_label(name):
    """A timing profile as ``sim.timing.TIMINGS`` defines it."""
    from brickrl.sim.timing import TIMINGS

    t = TIMINGS[name]
    parts = []
    if t.read_ms or t.drive_ms:
        parts.append("{:g} ms per sensor read, {:g} per drive command".format(t.read_ms, t.drive_ms))
    if t.ramp_dps2:
        parts.append("speed ramp {} deg/s^2".format(number(t.ramp_dps2)))
    return "`{}`".format(name) + (": " + ", ".join(parts) if parts else "")


def _lap_seconds(result):
    return result["heuristic_lap_steps"] * result["decision_ms"] / 1000.0


def line_timing(docs):
    """vamplew-line under each timing profile, one row per file: a decision's length, the
    heuristic's lap, the ``paper`` variant's first greedy lap (median [CI]) and the floor."""
    rows = []
    for doc in _listed(docs):
        r = doc["result"]
        st, before = r["variants"]["paper"]["stats"], r["variants"]["paper"]["before_first_lap_stats"]
        rows.append([_timing_label(_line_options(r)["timing"]), "{:g} ms".format(r["decision_ms"]),
                     "{} ({:.1f} s)".format(number(r["heuristic_lap_steps"]), _lap_seconds(r)),
                     ci(st["first_test_lap_episode"]),
                     "{}, x{:.2f}".format(ci(before["test_lap_decisions"]), before["test_lap_ratio"]["median"]),
                     number(r["floor_lap_decisions"])])
    return _table(("timing", "decision", "heuristic lap", "first greedy lap (episode, 1-based)",
                   "first greedy lap decisions, x heuristic", "floor"), rows)


def _inside(value, stats):
    """Whether ``value`` lies within the quartiles of ``stats``."""
    return "yes" if stats["median"] is not None and stats["q1"] <= value <= stats["q3"] else "no"


def _pooled(values):
    """Pooled values as "median [quartiles], min-max"."""
    values = sorted(values)

    def at(share):
        return values[min(len(values) - 1, int(round(share * (len(values) - 1))))]

    return "{} [{}-{}], {}".format(number(_median(values)), number(at(0.25)), number(at(0.75)), span(values))


def line_readings(doc):
    """Table 1 under its two readings beside one vamplew-line result (``paper`` variant,
    the figure ``figures._line_paper_variant`` keeps): Table 1's counts read as on-track
    decisions (what its caption says it counts) and as all of an episode's decisions;
    medians [quartiles] over seeds, episodes from 0, and whether Table 1's figure lies
    within the quartiles. The experience up to the first greedy lap (training episodes
    0-17 summed) is the paper's headline."""
    r = doc["result"]
    t1 = r["paper"]["before_first_lap"]
    st = r["variants"]["paper"]["before_first_lap_stats"]
    before = _before_lap_rows(r)
    paper_before = [row["on_track"] for row in r["paper"]["table1"]
                    if row["mode"] == "train" and row["episode"] < t1["train_lap_episode"]]

    def pair(paper_value, on_track, every, text=number):
        row = [text(paper_value), quartiles(st[on_track]), _inside(paper_value, st[on_track])]
        if every is None:
            return row + ["the same", ""]
        return row + [quartiles(st[every]), _inside(paper_value, st[every])]

    lap = ["{}, x{:.2f}".format(number(t1["test_lap_decisions"]), t1["test_lap_ratio"]),
           "{}, x{}".format(quartiles(st["test_lap_decisions"]), quartiles(st["test_lap_ratio"], 2)),
           _inside(t1["test_lap_ratio"], st["test_lap_ratio"]), "the same", ""]
    limit = _line_options(r)["max_steps"]
    rows = [
        ["first training lap (episode)"] + pair(t1["train_lap_episode"], "train_lap_episode", None),
        ["decisions before it"] + pair(t1["on_track_before_train_lap"], "on_track_before_train_lap",
                                       "decisions_before_train_lap"),
        ["per episode before it (all seeds' episodes: median [quartiles], range)", span(paper_before), _pooled([b["on_track"] for b in before]),
         "", _pooled([b["decisions"] for b in before]), ""],
        ["of those episodes, cut at {} decisions".format(number(limit)), "none (ended by hand)", "",
         "", "{} of {}".format(_cut(before, r), len(before)), ""],
        ["first greedy lap (after training episode)"] + pair(t1["test_lap_episode"], "test_lap_episode", None),
        ["**decisions up to it** (training episodes up to and including that one)"]
        + pair(t1["on_track_to_test_lap"], "on_track_to_test_lap", "decisions_to_test_lap"),
        ["its greedy lap's decisions, x the heuristic's"] + lap,
    ]
    return _table(("figure", "Table 1", "read as on-track decisions", "Table 1 in the quartiles?",
                   "read as all decisions", "Table 1 in the quartiles?"), rows)


BEACON_AGENTS = (("q-learning", "Q-learning"), ("q-learning-untried", "Q-learning, untried first"), ("soq", "SOQ"))


def _leader(result, key="arrival_at_equal_time", paper_saves=False):
    """(the agents ahead at equal robot time by their median, whether the leader's
    quartiles overlap another agent's): of soq-beacon's learners."""
    def stats(name):
        a = result["agents"][name]
        return (a["paper_saves"] if paper_saves else a)[key]

    medians = dict((name, stats(name)["median"]) for name, _ in BEACON_AGENTS)
    best = max(medians.values())
    ahead = [name for name, _ in BEACON_AGENTS if medians[name] == best]
    overlap = any(stats(n)["q3"] >= min(stats(a)["q1"] for a in ahead) for n, _ in BEACON_AGENTS if n not in ahead)
    return ahead, overlap


def _leader_text(result, paper_saves=False):
    """Who is ahead at equal robot time, as a clause ("SOQ is ahead", "Q-learning with
    untried-first exploration is ahead", "SOQ and Q-learning are level"), and "though
    the quartiles overlap" when they do."""
    ahead, overlap = _leader(result, paper_saves=paper_saves)
    if ahead == ["soq"]:
        text = "SOQ is ahead"
    elif "soq" in ahead:
        text = "SOQ and Q-learning are level"
    elif len(ahead) == 2:
        text = "both Q-learnings are ahead"
    else:
        text = "Q-learning with {} exploration is ahead".format(
            {"q-learning": "uniform", "q-learning-untried": "untried-first"}[ahead[0]])
    level = "soq" in ahead and len(ahead) > 1
    return text + (", though the quartiles overlap" if overlap and not level else "")


def _beacon_verdict(args, result):
    """``_leader_text`` of a soq-beacon result, under the paper's save times if
    ``args[0]`` is "paper-saves"."""
    return _leader_text(result, paper_saves=bool(args) and args[0] == "paper-saves")


def _beacon_claim(args, *results):
    """Where the paper's claim (SOQ ahead at equal robot time) holds among soq-beacon
    results at several budgets, as a clause; ``args[0]`` "paper-saves" for the paper's
    save times."""
    held = [r for r in results if _leader(r, paper_saves=bool(args) and args[0] == "paper-saves")[0] == ["soq"]]
    if len(held) == len(results):
        return "holds at every budget measured"
    if not held:
        return "holds at no budget measured"
    return "holds at {} only (it depends on the budget)".format(
        " and ".join("{} seeds x {} episodes".format(r["seeds"], number(r["episodes"])) for r in held))


def beacon_budgets(docs):
    """soq-beacon at several budgets, one row per file: each learner's 10-test greedy
    arrival rate at equal robot time (median [quartiles]), under the 20 KB per minute
    saves and under the paper's own save times, and who is ahead by the medians."""
    rows = []
    for doc in _listed(docs):
        r = doc["result"]
        for paper_saves, minutes in ((False, "equal_time_minutes"), (True, "paper_saves_equal_time_minutes")):
            cells = [quartiles((r["agents"][n]["paper_saves"] if paper_saves else r["agents"][n])[
                "arrival_at_equal_time"], 2) for n, _ in BEACON_AGENTS]
            rows.append(["{} x {}".format(r["seeds"], number(r["episodes"])),
                         "the paper's (8 and 1 min)" if paper_saves else "20 KB per min",
                         number(r[minutes])] + cells + [_leader_text(r, paper_saves)])
    return _table(["seeds x episodes", "save time", "equal robot time, min"]
                  + [label for _, label in BEACON_AGENTS] + ["ahead at equal robot time"], rows, right_from=2)


def challenger(doc):
    """The challenger study: each agent's greedy arrival over the last tests, per seed's
    median [quartiles], mean and range."""
    r = doc["result"]
    labels = {"q-learning": "Q-learning", "soq": "SOQ, one-step challenger (the default)",
              "soq-target": 'SOQ, `challenger="target"`'}
    rows = [[labels[name], quartiles(a["stats"], 2), "{:.2f}".format(a["mean"]), span(a["per_seed"], 1)]
            for name, a in r["agents"].items()]
    return _table(("agent", "greedy arrival, last {} tests".format(r["window"]), "mean", "range over seeds"), rows)


WALK_SETTINGS = {"light_noise": "light noise {:g}", "height_gain": "height term {:g}", "dead_band": "dead band {:g}"}


def walk_studies(docs):
    """vamplew-walk under other settings, one row per file: step-count learners ending
    the paper's way, encoder learners' mean speed, and the best heuristic's."""
    rows = []
    for doc in _listed(docs):
        r = doc["result"]
        n = len(r["settings"]["seeds"])
        label = ", ".join(WALK_SETTINGS[k].format(v) for k, v in sorted(doc["kwargs"].items())) or "the default"
        rows.append([label, "{} of {}".format(_walk_count(["paper", "both_on+no_progress"], r), n),
                     "{} of {}".format(_walk_count(["paper", "no_progress"], r), n),
                     "{:.1f}".format(r["paper"]["mean_speed_mm_s"]), "{:.1f}".format(r["encoders"]["mean_speed_mm_s"]),
                     "{} of {}".format(_walk_beat(["encoders"], r), n),
                     "{:.1f} (pause {})".format(r["best_heuristic"]["speed_mm_s"], r["best_heuristic"]["pause"])])
    return _table(("setting", 'step counts: "both on", no progress', "step counts: no progress",
                   "step counts: mean mm/s", "encoders: mean mm/s", "encoders faster than the best heuristic",
                   "best heuristic, mm/s"), rows)


def demo(doc):
    """``brickrl demo``'s printout, from its summary (paths as placeholders)."""
    from brickrl.cli.run import _median_text, plural

    s = doc["result"]
    lines = ["Line following on the vamplew mat, {} x {} (Vamplew's linear Sarsa)".format(
        plural(s["seeds"], "seed"), plural(s["episodes"], "episode"))]
    for label, key, fmt in (("heuristic lap", "heuristic_lap_steps", "{:.0f} steps"),
                            ("first greedy lap", "first_test_lap_episode", "episode {:g}"),
                            ("learned greedy lap", "final_test_lap_steps", "{:.0f} steps"),
                            ("learned / heuristic", "ratio_to_heuristic", "{:.2f}")):
        lines.append("  {:<20} {}".format(label + ":", _median_text(s[key], fmt, s["episodes"])))
    lines += ["Replay (open in a browser): /path/to/brickrl/out/demo/replay.html", "Report: /path/to/brickrl/out/demo"]
    return "```\n" + "\n".join(lines) + "\n```"


def sb3(docs):
    """benchmarks/sb3_check.py's figures, one row per file (PPO at its defaults)."""
    rows = []
    for doc in _listed(docs):
        r, k = doc["result"], doc["kwargs"]
        if r["task"] == "line-follow":
            env, first = "LineFollow-v0", number(r["first_greedy_lap_train_steps"] or 0) + " steps"
            if not r["first_greedy_lap_train_steps"]:
                first = "none"
            after = "{} of 10 greedy laps{}".format(r["greedy_laps_of_10"], ", {} decisions a lap".format(
                number(r["mean_greedy_lap_steps"])) if r["mean_greedy_lap_steps"] else "")
        else:
            env = "BeaconSeek-v0" + (", `crash_cost={:g}`".format(k["crash_cost"]) if "crash_cost" in k else "")
            first = ""
            after = "{} of 10 greedy arrivals, {} crashes".format(r["greedy_arrivals_of_10"], r["greedy_crashes_of_10"])
        rows.append([env, k["seed"], first, number(r["trained_steps"]), after, "{:.0f} s".format(r["train_wall_s"])])
    return _table(("environment", "PPO seed", "first greedy lap", "trained steps", "then", "training time"), rows)


def core_speed(doc):
    """``benchmarks/core_speed.py``'s figures: each agent's steps per second under CPython
    and MicroPython, and each as a multiple of its interpreter's reference loop, in the
    benchmark's order."""
    r = doc["result"]
    ref, micro = r["reference"], r["micropython"] or {}
    rows = []
    for name in r["order"]:
        value, m = r["cpython"][name], micro.get(name)
        rows.append((name, number(value), "-" if m is None else number(m),
                     "{:.2f}".format(value / r["cpython"][ref]), "-" if m is None else "{:.2f}".format(m / micro[ref])))
    return _table(("agent", "CPython steps/s", "MicroPython steps/s", "CPython, x the reference",
                   "MicroPython, x the reference"), rows)


VIEWS = {"text": text, "bench": bench, "beacon": beacon, "walk": walk, "walk-pauses": walk_pauses,
         "storage-grid": storage_grid, "storage-seeds": storage_seeds, "lejos": lejos,
         "crossover": crossover, "crossover-budgets": crossover_budgets,
         "line-table1": line_table1, "line-margins": line_margins, "line-timing": line_timing,
         "line-readings": line_readings, "beacon-budgets": beacon_budgets, "challenger": challenger,
         "walk-studies": walk_studies, "demo": demo, "sb3": sb3,
         "core-speed": core_speed}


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


def _ratio(args, result, other=None):
    """The value at path ``args[0]`` over the value at ``args[1]`` (of a second file, if given)."""
    return _at(result, args[0]) / _at(other or result, args[1])


def _difference(args, result, other=None):
    """The value at path ``args[0]`` minus the value at ``args[1]`` (of a second file, if given)."""
    return _at(result, args[0]) - _at(other or result, args[1])


def _line_lap_seconds(args, result):
    """vamplew-line's heuristic lap in seconds: its decisions x a decision's length."""
    return _lap_seconds(result)


def _line_before_lap(args, result):
    """Of the ``paper`` variant's training episodes before each seed's first training lap
    (all seeds): ``args[0]`` "episodes" (how many), "cut" (how many reached the decision
    limit) or "limit" (the limit)."""
    rows = _before_lap_rows(result)
    return {"episodes": lambda: len(rows), "cut": lambda: _cut(rows, result),
            "limit": lambda: _line_options(result)["max_steps"]}[args[0]]()


def _ci_holds(args, *results):
    """Of the files, how many have the value at path ``args[1]`` inside the bootstrap CI
    of the stats at path ``args[0]``."""
    return sum(1 for r in results if _at(r, args[0])["ci_low"] <= _at(r, args[1]) <= _at(r, args[0])["ci_high"])


def _readings_within(args, result):
    """Under which of Table 1's readings the paper's figure lies within the quartiles of
    brickrl's: ``args`` the figure as on-track decisions, then as all decisions
    (``vamplew_table1.FIGURES``), of a vamplew-line result's ``paper`` variant."""
    paper = result["paper"]["before_first_lap"][args[0]]
    stats = result["variants"]["paper"]["before_first_lap_stats"]
    on_track, every = (_inside(paper, stats[key]) == "yes" for key in args)
    return {(True, True): "both readings", (True, False): "the on-track reading only",
            (False, True): "the all-decisions reading only", (False, False): "neither reading"}[on_track, every]


def _pace(args, result):
    """How a vamplew-line result's ``paper`` variant learned beside Vamplew's robot by the
    figure ``args[0]`` of ``vamplew_table1.FIGURES`` (the experience a lap needed): the
    paper's value above the quartiles is "faster than", below "slower than", within them
    "at the pace of"."""
    paper = result["paper"]["before_first_lap"][args[0]]
    stats = result["variants"]["paper"]["before_first_lap_stats"][args[0]]
    if stats["median"] is None:
        return "without a lap, unlike"
    return "faster than" if paper > stats["q3"] else "slower than" if paper < stats["q1"] else "at the pace of"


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


def _lejos_off(args, *results):
    """The farthest the leJOS text refresh of agent ``args[0]`` (``args[1]``: "minutes" as
    learned or "full_minutes") lies from the paper's minutes, in percent, over every seed
    of every file (soq-storage results)."""
    agent, key = args
    texts = [t for r in results for run in r["runs"] for t in run["lejos_text"] if t["agent"] == agent]
    return max(abs(t[key] / t["paper_minutes"] - 1) for t in texts) * 100


def _coverage_untried(args, result):
    """Where Q-learning's untried values are at checkpoint ``args[0]`` (an index) of a
    soq-table-coverage result, by ``args[1]``: "bins" (how many of the lowest distance
    bins hold every state never acted in but the "not seen" ones), "distance" (the IR
    distance those bins reach), "few" (untried actions of states acted in fewer than 5
    times) or "all" (untried actions of the states acted in)."""
    at = result["untried"][int(args[0])]
    bins = max(int(b) for b in at["never_by_distance"]) + 1
    visits = at["untried_by_visits"]
    return {"bins": lambda: bins, "distance": lambda: bins * 100.0 / result["distance_bins"],
            "few": lambda: visits.get("1", 0) + visits.get("2-4", 0),
            "all": lambda: sum(visits.values())}[args[1]]()


DERIVED = {"ratio": _ratio, "difference": _difference, "line-lap-seconds": _line_lap_seconds,
           "line-before-lap": _line_before_lap, "ci-holds": _ci_holds, "curve-block": _curve_block,
           "journal-ratio": _journal_ratio, "floor-ratio": _floor_ratio, "walk-count": _walk_count,
           "walk-beat": _walk_beat, "walk-fastest": _walk_fastest, "storage-span": _storage_span,
           "lejos-span": _lejos_span, "readings-within": _readings_within, "pace": _pace,
           "beacon-verdict": _beacon_verdict, "beacon-claim": _beacon_claim, "lejos-off": _lejos_off,
           "coverage-untried": _coverage_untried}
