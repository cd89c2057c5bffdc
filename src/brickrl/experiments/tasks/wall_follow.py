"""The wall follower's spec: round the walled arena at a set distance from the wall.

The Education set's driving base with its ultrasonic sensor, a touch bumper and,
optionally, the gyro (``sim.wall_follow``). Its figures come from the simulator's
truth: rounds of the room, whether it bumped, and the distance it kept from the
wall; the simulator only, until the robot paths read these sensors.
"""

from brickrl.core.tasks.wall_follow import RECORD

from ..taskspec import MAX_STEPS, Option, TaskSpec, flag, mean

OPTIONS = (
    Option("period_ms", 100, "decision period, ms", low=1, high=1000),
    Option("max_steps", 1500, "decisions before an episode is cut short (the heuristic goes round in about 560)",
           low=1, high=MAX_STEPS),
    Option("features", "raw", "a linear agent's input: the readings, or tile-coded", choices=("raw", "tiles"),
           only="linear"),
    Option("bins", 7, "bins per reading for a tabular agent's state", low=2, high=64, only="tabular"),
    Option("previous_bins", 1, "bins of the previous reading in a tabular agent's state (1: the state is the reading "
           "alone, and the heading with the gyro; docs/classroom.md says why)", low=1, high=64, only="tabular"),
    Option("tiles", 4, "tiles per reading per tiling (features=tiles)", low=2, high=64, only="linear"),
    Option("tilings", 4, "offset tilings (features=tiles)", low=1, high=32, only="linear"),
    Option("target_cm", 25.0, "the ultrasonic reading to keep, cm (the sensor looks 45 degrees ahead of the wall)",
           low=5.0, high=100.0),
    Option("gyro", False, "add the gyro's heading from the wall to the observation"),
    Option("power", 20.0, "the drive's power, % (the steering block's outer wheel)", low=1.0, high=100.0),
    Option("gain", 200.0, "the proportional heuristic's gain, steering per scaled unit (5 per cm)",
           low=0.0, high=2000.0),
    Option("bump_cost", 10.0, "what a bump costs (it ends the episode)", low=0.0, high=1000.0),
    Option("max_incidence_deg", 40.0, "the simulated ultrasonic sensor hears no echo from a wall met farther "
           "than this from its normal (90: every wall echoes; docs/ev3-facts.md)", low=0.0, high=90.0, only="sim"),
    Option("gyro_drift_dps", 0.02, "the simulated gyro's drift when still, deg/s (docs/ev3-facts.md)",
           low=-50.0, high=50.0, only="sim"),
    Option("timing", "ideal", "the simulated brick's I/O time and motor ramp (sim.timing)",
           choices=("ideal", "ev3dev", "pybricks"), only="sim"),
)


def state_bins(options, n_features):
    """A tabular state's bins: ``bins`` for the reading (and the heading), ``previous_bins``
    for the reading before it. One decision moves the robot about 1 cm, less than a bin's
    5.7 cm, so the previous reading mostly falls in the reading's own bin: binned, it
    multiplies the states by 7 and tells little, and what it does tell comes from rare
    jumps (the beam passing from one wall to the next at a corner), whose states are
    visited too seldom to be learned (measured: benchmarks/classroom_learning.py)."""
    bins = [options["bins"]] * n_features
    bins[1] = options["previous_bins"]
    return bins


def make_sim(options, seed, reward):
    from brickrl.sim.gyro import GyroModel
    from brickrl.sim.ultrasonic import UltrasonicModel
    from brickrl.sim.wall_follow import WallFollowSim

    return WallFollowSim(reward=reward or SPEC.default_reward, target_cm=options["target_cm"], gyro=options["gyro"],
                         period_ms=options["period_ms"], power=options["power"], gain=options["gain"],
                         bump_cost=options["bump_cost"], seed=seed, timing=options["timing"],
                         ultrasonic=UltrasonicModel(max_incidence_deg=options["max_incidence_deg"]),
                         gyro_model=GyroModel(drift_dps=options["gyro_drift_dps"]))


def metrics(info):
    return {"rounds": info["rounds"], "round": flag(info["round"]), "bumped": flag(info["bumped"]),
            "crashed": flag(info["crashed"]), "mean_wall_mm": info["mean_wall_mm"],
            "wall_spread_mm": info["wall_spread_mm"]}


def summarize(train, test):
    """The first greedy round (1-based episode), the last test's rounds and kept distance, bumps in training."""
    first = next((r for r in test if r.metrics["round"]), None)
    last = test[-1] if test else None
    return {
        "first_test_round_episode": first.episode + 1 if first else None,
        "final_test_rounds": last.metrics["rounds"] if last else None,
        "final_test_mean_wall_mm": last.metrics["mean_wall_mm"] if last else None,
        "final_test_wall_spread_mm": last.metrics["wall_spread_mm"] if last else None,
        "train_bumps": sum(1 for r in train if r.metrics["bumped"]) if train else None,
    }


def evaluate(rows):
    rounds = [r.steps for r in rows if r.metrics["round"]]
    return {"round_rate": len(rounds) / len(rows) if rows else None, "mean_round_steps": mean(rounds),
            "bump_rate": sum(1 for r in rows if r.metrics["bumped"]) / len(rows) if rows else None}


def test_figure(row):
    """Rounds of the greedy episode, capped at one; below 0 when it went the wrong way round."""
    return min(1.0, row["rounds"])


def outcome(last):
    end = "round completed" if last.get("round") else ("bumped" if last.get("bumped") else
                                                       ("scraped a wall" if last.get("crashed") else "no round"))
    return "{}, {:.2f} rounds, {:.0f} mm from the wall on average".format(end, last["rounds"], last["mean_wall_mm"])


SPEC = TaskSpec.of(
    RECORD, options=OPTIONS, make_sim=make_sim, metrics=metrics, summarize=summarize, evaluate=evaluate,
    test_figure=test_figure, success="round", test_label="rounds", reward_files=False, outcome=outcome,
    obs_names=("distance", "previous"), truth_charts=("rounds", "wall_mm"), state_bins=state_bins)
