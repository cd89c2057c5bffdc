"""The classroom tasks in the simulator: the heuristics do the task, the truth sees the
edge follower's hack (the other edge, backwards) and the wall follower's bumps, and
adversarial policies earn no progress."""

import math
import random

import pytest

from brickrl.core.tasks import edge_follow, wall_follow
from brickrl.sim.edge_follow import EdgeFollowSim
from brickrl.sim.gyro import GyroModel
from brickrl.sim.room import Room
from brickrl.sim.ultrasonic import UltrasonicModel
from brickrl.sim.wall_follow import WallFollowSim


def play(sim, policy, steps, seed=0):
    sim.reseed(seed)
    obs = sim.reset(random.Random(seed))
    total, n, done = 0.0, 0, False
    while not done and n < steps:
        obs, r, done = sim.step(policy(obs))
        total += r
        n += 1
    return total, n, sim.info()


@pytest.mark.parametrize("edge", ["left", "right"])
def test_the_proportional_edge_follower_laps_on_its_edge(edge):
    sim = EdgeFollowSim(edge=edge)
    _, steps, info = play(sim, sim.heuristic, 3000)
    assert info["lap"] and 1600 < steps < 2000
    assert info["wrong_edge_decisions"] == 0 and info["bends"] == 10


def test_following_the_other_edge_backwards_is_paid_by_the_sensor_and_seen_by_the_truth():
    sim = EdgeFollowSim()
    sim.reset(random.Random(0))
    # Turn the robot round on the line's right edge: the left-edge follower now follows it backwards.
    track, w = sim.track, sim.world
    x, y, th = sim.centre_pose()
    forward = w.robot.light_sensors["front"][0]
    sx, sy = x + forward * math.cos(th), y + forward * math.sin(th)
    sx, sy = sx + math.sin(th) * track.width / 2, sy - math.cos(th) * track.width / 2
    back = th + math.pi
    w.set_pose(sx - forward * math.cos(back), sy - forward * math.sin(back), back)
    sim.reset_truth()
    obs = sim.task.reset(random.Random(0))
    paid = 0.0
    for _ in range(1500):
        obs, r, done = sim.step(sim.heuristic(obs))
        paid += r
        if done:
            break
    info = sim.info()
    assert info["progress"] < -0.5
    assert info["wrong_edge_decisions"] > 1000 and info["edge"] == "right" and info["wrong_edge"]
    fresh = EdgeFollowSim()
    right_way, _, _ = play(fresh, fresh.heuristic, 1500)
    assert paid > 0.8 * right_way > 0  # forward-on-edge pays the hack about as well as the task


def test_the_progress_reward_is_the_truth_in_cm():
    sim = EdgeFollowSim(reward="progress")
    total, _, info = play(sim, sim.heuristic, 3000)
    assert info["lap"] and total == pytest.approx(info["progress"] * sim.track.length / 10.0, rel=1e-6)


def test_the_progress_reward_pays_the_task_s_edge_only():
    # The task's edge is the left; a right-edge follower started on the right edge laps
    # forward, and every cm of it costs: the mirror image of the task is not the task.
    import gymnasium as gym

    import brickrl  # noqa: F401  (registers the environments)

    env = gym.make("brickrl/EdgeFollow-v0")
    sim = env.unwrapped.sim
    x, y, th = sim.centre_pose()
    side = -sim.track.width / 2.0
    obs, _ = env.reset(seed=0, options={"pose": (x - math.sin(th) * side, y + math.cos(th) * side, th)})
    paid, info = 0.0, {}
    for _ in range(1000):
        obs, r, terminated, _, info = env.step(edge_follow.proportional(obs, "right"))
        paid += r
        assert not terminated
    assert info["progress"] > 0.4 and info["wrong_edge_decisions"] > 950
    assert paid < -0.9 * info["progress"]
    # The simulator's own progress reward (cm) is the same rule.
    sim = EdgeFollowSim(reward="progress")
    sim.reset(random.Random(0))
    sim.world.set_pose(x - math.sin(th) * side, y + math.cos(th) * side, th)
    sim.reset_truth()
    obs, total = sim.task.reset(random.Random(0)), 0.0
    for _ in range(1000):
        obs, r, _ = sim.step(edge_follow.proportional(obs, "right"))
        total += r
    assert sim.info()["progress"] > 0.4 and total < -0.9 * sim.info()["progress"] * sim.track.length / 10.0


def test_the_env_starts_anywhere_along_the_circuit_and_the_follower_laps_from_there():
    import gymnasium as gym

    import brickrl  # noqa: F401  (registers the environments)

    env = gym.make("brickrl/EdgeFollow-v0")
    sim = env.unwrapped.sim
    starts = []
    for seed in (3, 4):
        obs, info = env.reset(seed=seed)
        starts.append(sim.track.locate(*sim.truth_point())[0])
        assert sim.sensor_edge() == "left" and info["progress"] == 0.0
        for steps in range(1, 2500):
            obs, _, terminated, truncated, info = env.step(env.unwrapped.heuristic(obs))
            if terminated or truncated:
                break
        assert info["lap"] and info["bends"] == 10 and 1600 < steps < 2000 and info["wrong_edge_decisions"] == 0
    assert abs(starts[0] - starts[1]) > 300
    env.reset(seed=3)
    assert sim.track.locate(*sim.truth_point())[0] == pytest.approx(starts[0])  # the seed draws the start
    # brickrl train's simulator starts half way along the first straight, as before.
    fixed = EdgeFollowSim()
    assert fixed.start == "straight" and fixed.start_pose() == EdgeFollowSim().start_pose()
    fixed.reset(random.Random(5))
    assert fixed.track.locate(*fixed.truth_point())[0] < 200.0
    with pytest.raises(ValueError, match="start must be one of straight, anywhere"):
        EdgeFollowSim(start="middle")


def test_circling_on_the_paper_earns_no_progress():
    sim = EdgeFollowSim(reward="progress")
    total, steps, info = play(sim, lambda obs: edge_follow.SHARP_RIGHT, 1500)
    assert steps == 1500 and abs(info["progress"]) < 0.02 and abs(total) < 10.0


def test_edge_follow_needs_a_mat_with_a_line_and_a_front_sensor():
    with pytest.raises(ValueError, match="line"):
        EdgeFollowSim(mat="arena")
    with pytest.raises(ValueError, match="front"):
        EdgeFollowSim(robot="roverbot")


def test_the_proportional_wall_follower_goes_round_the_room_keeping_its_distance():
    sim = WallFollowSim()
    _, steps, info = play(sim, sim.heuristic, 1500)
    assert info["round"] and not info["bumped"] and 500 < steps < 650
    assert 200 < info["mean_wall_mm"] < 300 and info["wall_spread_mm"] < 40


def test_driving_straight_bumps_at_the_first_corner_with_a_cost():
    sim = WallFollowSim()
    total, steps, info = play(sim, lambda obs: wall_follow.FORWARD, 1500)
    assert info["bumped"] and not info["round"] and steps < 200
    assert 0.05 < info["rounds"] < 0.3
    assert total < steps - 10.0 + 1e-9  # at most 1 a step, less the bump's 10


def test_circling_in_the_middle_of_the_room_earns_no_rounds():
    sim = WallFollowSim(reward="progress")
    sim.reset(random.Random(0))
    sim.world.set_pose(1000.0, 800.0, 0.0)
    sim.reset_truth()
    obs = sim.task.reset(random.Random(0))
    for _ in range(1000):
        obs, r, done = sim.step(wall_follow.SHARP_LEFT)
        assert not done
    assert sim.info()["rounds"] == 0.0


def test_an_ultrasonic_that_never_hears_anything_reads_far_and_the_robot_circles():
    # Echoes only at a perfect right angle: as good as "nothing in range" for ever. The
    # observation says "far" (0.5) and the follower turns toward the wall for good: it
    # circles, earns nothing and gets nowhere, without an error.
    deaf = UltrasonicModel(max_incidence_deg=0.0)
    sim = WallFollowSim(ultrasonic=deaf, reward="progress")
    total, steps, info = play(sim, sim.heuristic, 500)
    assert steps == 500 and abs(info["rounds"]) < 0.05
    assert sim.task.obs[0] == 0.5


def test_with_the_gyro_the_heading_joins_the_observation_and_a_drifting_gyro_moves_it():
    sim = WallFollowSim(gyro=True, gyro_model=GyroModel(drift_dps=3.0))
    obs = sim.reset(random.Random(0))
    assert len(obs) == 3 and sim.n_features == 3
    sim.brick.stop()
    sim.world.advance(5000)  # five seconds standing still
    assert sim.task.read()[2] == pytest.approx(obs[2] + 15.0 / 90.0, abs=1.5 / 90.0)


def test_the_quirks_switch_off_and_the_follower_still_goes_round():
    exact = UltrasonicModel(noise_cm=0.0, max_incidence_deg=90.0, update_ms=0.0)
    sim = WallFollowSim(ultrasonic=exact)
    _, _, info = play(sim, sim.heuristic, 1500)
    assert info["round"]


def test_the_room_s_truth():
    room = Room(2000.0, 1600.0)
    assert room.wall_distance(100.0, 800.0) == 100.0
    assert room.around(500.0, 10.0) == 500.0
    assert room.around(1990.0, 300.0) == 2300.0
    assert room.around(500.0, 1590.0) == 2000.0 + 1600.0 + 1500.0
    assert room.around(5.0, 1000.0) == 2 * 2000.0 + 1600.0 + 600.0
    with pytest.raises(ValueError):
        Room.of_mat(EdgeFollowSim().mat)


def test_one_sensor_on_the_edge_reads_half_way_between_line_and_paper():
    sim = EdgeFollowSim()
    sim.reset(random.Random(0))
    x, y, th = sim.start_pose()
    sim.world.set_pose(x, y, th)
    reads = [sim.world.light("front") for _ in range(200)]
    mean = sum(reads) / len(reads)
    assert abs(mean - (sim.calibration.light + sim.calibration.dark) / 2) < 8
