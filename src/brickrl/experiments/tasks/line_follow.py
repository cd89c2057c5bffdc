"""The line follower's spec: Vamplew's two-sensor robot on the vamplew mat (Section 5.2).

Its figures come from the simulator's truth (progress along the track, bends, laps);
over a real robot they are None, and every figure built from them is None too.
"""

from brickrl.core.tasks.line_follow import ACTION_NAMES, DEFAULT_REWARD, REWARDS

from ..taskspec import Option, TaskSpec, flag, mean, register

OPTIONS = (
    Option("period_ms", 30, "decision period, ms (the papers' delay loop)", low=1, high=1000),
    Option("max_steps", 4000, "decisions before an episode is cut short", low=1),
    Option("features", "raw", "a linear agent's input: the two readings, or tile-coded", choices=("raw", "tiles"),
           only="linear"),
    Option("bins", 5, "bins per reading for a tabular agent's state", low=2, high=64, only="tabular"),
    Option("tiles", 4, "tiles per reading per tiling (features=tiles)", low=2, high=64, only="linear"),
    Option("tilings", 4, "offset tilings (features=tiles)", low=1, high=32, only="linear"),
    Option("mat", "vamplew", "the mat with the circuit", choices=("vamplew",), only="sim"),
    Option("robot", "roverbot", "the simulated robot: the EV3 Roverbot, or rcx (the paper's RCX motors, a "
           "hypothesis: sim.motors)", choices=("roverbot", "rcx"), only="sim"),
    Option("timing", "ideal", "the simulated brick's I/O time and motor ramp (sim.timing)",
           choices=("ideal", "ev3dev", "pybricks"), only="sim"),
    Option("calibration", None, "a real robot's light calibration (brickrl calibrate --out FILE)", nullable=True,
           kind=str, only="robot"),
)


def make_sim(options, seed, reward):
    from brickrl.sim import LineFollowSim

    return LineFollowSim(mat=options["mat"], robot=options["robot"], reward=reward or SPEC.default_reward,
                         period_ms=options["period_ms"], seed=seed, timing=options["timing"])


READINGS = (("light", "left"), ("light", "right"), ("buttons",))
"""All the task reads in one step (its observation, then the centre button that ends an
episode): over a remote link they come in one ``sense`` round trip."""


def make_robot(robot, options, reward):
    from brickrl.hardware.robot import connect, load_calibration
    from brickrl.hardware.robot_task import line_follow

    brick = connect(robot, READINGS)
    if options["calibration"] is None:
        brick.close()
        raise ValueError("line following on a robot needs --param task.calibration=FILE; write one with: "
                         "brickrl calibrate --robot {} --out cal.json".format(robot))
    try:
        calibration = load_calibration(options["calibration"])
    except ValueError:
        brick.close()
        raise
    return line_follow(brick, options, calibration, reward, wait_for_start=True)


def metrics(info):
    return {"progress": info["progress"], "best_progress": info["best_progress"], "bends": info["bends"],
            "lap": flag(info["lap"])}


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


def evaluate(rows):
    known = [r for r in rows if r.metrics["lap"] is not None]
    laps = [r.steps for r in known if _lapped(r)]
    return {"lap_rate": len(laps) / len(known) if known else None, "mean_lap_steps": mean(laps)}


def test_figure(row):
    """Progress of the greedy episode, capped at one lap."""
    return float("nan") if row["progress"] is None else min(1.0, max(0.0, row["progress"]))


def outcome(last):
    """How a recorded episode ended, from its last step's truth (the replay's subtitle)."""
    if last.get("progress") is None:  # a real robot's episode: no truth
        return "on a robot, {}".format("stopped by the centre button" if last.get("stopped") else "at the step limit")
    return "{}, progress {:.2f} laps, {} bends".format("lap completed" if last.get("lap") else "no lap",
                                                         last["progress"], last["bends"])


def _ports():
    from brickrl.hardware import DEFAULT_PORTS

    return DEFAULT_PORTS["line-follow"]


SPEC = register(TaskSpec(
    name="line-follow", doc="Vamplew's two-sensor line follower on the vamplew mat (3 actions)",
    options=OPTIONS, rewards=(DEFAULT_REWARD,) + tuple(r for r in sorted(REWARDS) if r != DEFAULT_REWARD),
    action_names=ACTION_NAMES, make_sim=make_sim, metrics=metrics, summarize=summarize, evaluate=evaluate,
    test_figure=test_figure, success="lap", test_label="lap progress", reward_files=True, ports=_ports(),
    make_robot=make_robot, outcome=outcome, obs_names=("left", "right"), truth_charts=("progress",),
    policy_grid=True, gym_id="brickrl/LineFollow-v0"))
