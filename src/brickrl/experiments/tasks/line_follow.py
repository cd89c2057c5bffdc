"""The line follower's spec: Vamplew's two-sensor robot on the vamplew mat (Section 5.2).

Its figures come from the simulator's truth (progress along the track, bends, laps);
over a real robot they are None, and every figure built from them is None too.

The surface (``surface_margin``): Vamplew ended an episode "whenever the robot left the
surface prepared for the task" (Section 4) and gives no size for it. The default sheet
reaches 220 mm beyond the box around the circuit's centreline (1.36 x 1.51 m, the
sheet the simulator has always drawn), and the robot has left it when its centre
(the drive axle's middle) is past the edge. Assumed, from the Roverbot's size (body
reaching 130 mm from its axle, light sensors 100 mm ahead of it): the sheet holds the
whole robot while it follows the line (its centre stays within the box: the heuristic's
does, on every seed tried, since the axle trails the sensors inside each bend), which
needs at least 130 mm plus half the 40 mm line, 150 mm; the rest leaves a robot that
drives straight out from the line about 95 decisions (220 mm at 2.31 mm per
decision, 15% power) before it has left. 50 mm is the least accepted (the dark beyond
the sheet then borders the line), 500 mm the most (the mat's image and truth maps
grow with it). Beyond the sheet nothing reflects, as off any mat.
"""

from brickrl.core.tasks.line_follow import RECORD

from ..taskspec import MAX_STEPS, Option, TaskSpec, flag, mean

LINE_ROBOTS = ("roverbot", "vamplew", "rcx")
"""The built-in robots (``sim.robots``) with the two light sensors the task reads."""

OPTIONS = (
    Option("period_ms", 30, "decision period, ms (the papers' delay loop)", low=1, high=1000),
    Option("max_steps", 4000, "decisions before an episode is cut short", low=1, high=MAX_STEPS),
    Option("features", "raw", "a linear agent's input: the two readings, or tile-coded", choices=("raw", "tiles"),
           only="linear"),
    Option("bins", 5, "bins per reading for a tabular agent's state", low=2, high=64, only="tabular"),
    Option("tiles", 4, "tiles per reading per tiling (features=tiles)", low=2, high=64, only="linear"),
    Option("tilings", 4, "offset tilings (features=tiles)", low=1, high=32, only="linear"),
    Option("mat", "vamplew", "the mat with the circuit", choices=("vamplew",), only="sim"),
    Option("surface_margin", 220.0, "the prepared sheet's margin beyond the box around the circuit, mm: an "
           "episode ends when the robot's centre leaves it (220: a Roverbot on the line stays wholly on the "
           "sheet, with room to wander; experiments/tasks/line_follow.py says why)",
           low=50.0, high=500.0, only="sim"),
    Option("robot", "roverbot", "the simulated robot (brickrl tasks lists what each is for; "
           "docs/papers-robots.md)", choices=LINE_ROBOTS, only="sim"),
    Option("timing", "ideal", "the simulated brick's I/O time and motor ramp (sim.timing)",
           choices=("ideal", "ev3dev", "pybricks"), only="sim"),
    Option("calibration", None, "a real robot's light calibration (brickrl calibrate --out FILE)", nullable=True,
           kind=str, only="robot"),
)


def make_sim(options, seed, reward):
    from brickrl.sim import LineFollowSim

    return LineFollowSim(mat=options["mat"], robot=options["robot"], reward=reward or SPEC.default_reward,
                         period_ms=options["period_ms"], seed=seed, timing=options["timing"],
                         surface_margin=options["surface_margin"])


def metrics(info):
    return {"progress": info["progress"], "best_progress": info["best_progress"], "bends": info["bends"],
            "lap": flag(info["lap"]), "on_track_decisions": info.get("on_track_decisions")}


def _lapped(row):
    return bool(row.metrics["lap"])


def summarize(train, test):
    """First laps (1-based episodes, as reports count), the last test's lap and progress,
    and training progress; None where the truth is unknown (a real robot)."""
    first_train = next((r for r in train if _lapped(r)), None)
    first_test = next((r for r in test if _lapped(r)), None)
    last = test[-1] if test else None
    progress = [r.metrics["progress"] for r in train if r.metrics["progress"] is not None]
    return {
        "first_train_lap_episode": first_train.episode + 1 if first_train else None,
        "first_test_lap_episode": first_test.episode + 1 if first_test else None,
        "first_test_lap_steps": first_test.steps if first_test else None,
        "final_test_lap_steps": last.steps if last and _lapped(last) else None,
        "final_test_progress": last.metrics["progress"] if last else None,
        "mean_train_progress": mean(progress),
        "train_episodes_backwards": sum(1 for p in progress if p < 0) if progress else None,
    }


def improved(metrics, best):
    """Signs of improved performance in a training episode (Vamplew tested only after
    those, Section 5.2): it lapped, or it stayed on the track for more decisions, or
    negotiated more bends, than every earlier training episode (the first has none to
    beat). ``best``: the earlier episodes' record (None before the first); returns
    (the sign, the record with this episode), so that a run's schedule costs O(1) per
    episode. Over Table 1's training rows this tests after episodes 1, 3, 4, 6, 8, 12
    and 17: each of the paper's four tests (1, 4, 12, 17) and three more (3, 6 and 8
    each stayed on the track longer than any before, by 4-56%)."""
    figures = (metrics["on_track_decisions"], metrics["bends"])
    if best is None:
        return bool(metrics["lap"]), figures
    sign = bool(metrics["lap"]) or figures[0] > best[0] or figures[1] > best[1]
    return sign, (max(figures[0], best[0]), max(figures[1], best[1]))


def evaluate(rows):
    known = [r for r in rows if r.metrics["lap"] is not None]
    laps = [r.steps for r in known if _lapped(r)]
    return {"lap_rate": len(laps) / len(known) if known else None, "mean_lap_steps": mean(laps)}


def test_figure(row):
    """Progress of the greedy episode in laps, capped at one lap; below 0 when it went
    backwards (a hack the curves must show, not hide at 0)."""
    return float("nan") if row["progress"] is None else min(1.0, row["progress"])


def outcome(last):
    """How a recorded episode ended, from its last step's truth (the replay's subtitle)."""
    if last.get("progress") is None:  # a real robot's episode: no truth
        return "on a robot, {}".format("stopped by the centre button" if last.get("stopped") else "at the step limit")
    return "{}, progress {:.2f} laps, {} bends".format("lap completed" if last.get("lap") else "no lap",
                                                         last["progress"], last["bends"])


SPEC = TaskSpec.of(
    RECORD, options=OPTIONS, make_sim=make_sim, metrics=metrics, summarize=summarize, evaluate=evaluate,
    test_figure=test_figure, success="lap", test_label="lap progress", reward_files=True, outcome=outcome,
    obs_names=("left", "right"), truth_charts=("progress",), policy_grid=True, improved=improved,
    obs_doc="[left, right], the two light readings calibrated to -0.5 (the dark line) .. 0.5 (white paper)")
