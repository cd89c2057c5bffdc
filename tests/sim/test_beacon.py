import pytest

from brickrl.core import Random
from brickrl.core.tasks.beacon import BACKWARD, FORWARD
from brickrl.sim import BeaconSim


def test_about_a_thousand_states_and_eight_actions():
    sim = BeaconSim()
    assert 900 <= sim.n_states <= 1100 and sim.n_actions == 8


def test_heuristic_always_reaches_the_beacon():
    sim = BeaconSim(seed=2)
    rng = Random(2)
    for _ in range(20):
        state = sim.reset(rng)
        for steps in range(1, 500):
            state, reward, done = sim.step(sim.heuristic(state))
            if done:
                break
        assert sim.info()["arrived"] and reward == 10.0


def test_start_poses_are_random_and_clear_of_the_walls():
    sim = BeaconSim()
    rng = Random(3)
    poses = set()
    for _ in range(30):
        sim.reset(rng)
        info = sim.info()
        assert not info["crashed"] and not info["arrived"]
        poses.add((round(info["x"]), round(info["y"])))
    assert len(poses) == 30


def test_driving_into_a_wall_ends_the_episode_with_a_penalty():
    sim = BeaconSim()
    sim.reset(Random(0))
    sim.world.set_pose(400, 800, 3.14159)  # facing the left wall
    for _ in range(200):
        _, reward, done = sim.step(FORWARD)
        if done:
            break
    assert done and sim.info()["crashed"] and reward == -1.0


def test_unseen_beacon_has_its_own_states():
    sim = BeaconSim()
    sim.reset(Random(0))
    sim.world.set_pose(1000, 800, 3.14159)  # back to the beacon
    state, _, _ = sim.step(BACKWARD)
    assert state >= sim.n_states - 2 and sim.task.heading_of(state) is None


def test_bad_beacon_or_robot():
    with pytest.raises(ValueError, match="not on the arena"):
        BeaconSim(beacon=(5000, 0))
    with pytest.raises(ValueError, match="infrared"):
        BeaconSim(robot="roverbot")
