import random
import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

import brickrl.sim  # noqa: F401  (registers the environments)
from brickrl.core import Random
from brickrl.core.brick import Brick
from brickrl.core.tasks.walker import BOTH, LEFT_ONLY, PauseGait
from brickrl.sim import LightModel, WalkerSim, WalkerSpec, WalkerWorld, make_mat

QUIET = LightModel(noise=0.0, height_gain=0.0)


def _world(legs=WalkerSpec(speed_jitter=0.0), **options):
    world = WalkerWorld(make_mat("gradient"), random.Random(0), legs, QUIET, **options)
    world.set_pose(300.0, 300.0, 0.0)
    return world


def _walk(world, left, right, periods, ms=150):
    world.drive(left, right)
    for _ in range(periods):
        world.advance(ms)
    return world.distance_mm


def test_in_phase_makes_no_progress_and_out_of_phase_walks():
    assert _walk(_world(), 100, 100, 100) == 0.0  # the symmetric start, both motors on
    world = _world()
    world.cranks = [180.0, 0.0]
    assert _walk(world, 100, 100, 100) > 300.0
    assert abs(world.phase_difference()) == pytest.approx(180.0)


def test_nearly_in_phase_sides_lock_together():
    # Section 3.1: with both motors on, the legs stay put and the body rotates.
    world = _world()
    world.cranks = [20.0, 0.0]
    _walk(world, 100, 100, 20)
    assert abs(world.phase_difference()) < 1e-6
    assert _walk(world, 100, 100, 50) < 1.0 + world.distance_mm


def test_an_unpowered_crank_slips_back_to_rest_and_braking_slows_it():
    coast, brake = _world(), _world(stop_action="brake")
    for world in (coast, brake):
        world.cranks = [90.0, 0.0]
        _walk(world, 0, 0, 4)  # 0.6 s
    assert coast.cranks[0] == pytest.approx(90.0 - 60.0 * 0.6)
    assert brake.cranks[0] == pytest.approx(90.0 - 60.0 * 0.4 * 0.6)
    _walk(coast, 0, 0, 20)
    assert coast.cranks[0] == pytest.approx(0.0, abs=1e-9) and coast.touch("left")


def test_encoders_count_slippage_and_touch_marks_the_highest_legs():
    world = _world()
    assert world.touch("left") and world.touch("right")
    _walk(world, 100, 0, 2)  # 2 x 150 ms x 210 deg/s = 63 crank degrees
    assert world.angle("left") == 315 and not world.touch("left")
    _walk(world, 0, 0, 1)
    assert world.angle("left") == 315 - 45  # slipped 9 crank degrees, 45 motor degrees
    with pytest.raises(ValueError, match="touch sensors"):
        world.touch("front")


def test_walker_brick_implements_the_brick_interface():
    sim = WalkerSim()
    for name in ("drive", "stop", "light", "touch", "angle", "wait", "millis"):
        assert getattr(type(sim.brick), name) is not getattr(Brick, name), name
    with pytest.raises(ValueError, match="light sensor"):
        sim.brick.light("left")


def test_bad_powers_and_legs_are_refused():
    world = _world()
    with pytest.raises(ValueError, match="power"):
        world.drive(float("nan"), 0)
    with pytest.raises(ValueError, match="slip_dps"):
        _world(WalkerSpec(slip_dps=-1.0))
    with pytest.raises(ValueError, match="crank_mm"):
        _world(WalkerSpec(crank_mm=float("nan")))
    with pytest.raises(ValueError, match="stop_action"):
        _world(stop_action="hold")


def test_the_light_reading_rises_as_the_robot_walks_up_the_gradient():
    sim = WalkerSim(seed=1, light=QUIET)
    sim.reset(Random(1))
    start = sim.brick.light("front")
    sim.world.cranks = [180.0, 0.0]
    for _ in range(100):
        sim.step(BOTH)
    assert sim.info()["distance_mm"] > 300.0 and sim.brick.light("front") > start + 8


def test_heuristic_pause_lengths_give_differing_gaits():
    # Section 3.1; pause 0 is "both motors on" from the symmetric start.
    speeds = {}
    for pause in (0, 2, 5):
        sim = WalkerSim(seed=0)
        gait = PauseGait(pause)
        sim.reset(Random(0))
        for _ in range(200):
            sim.step(gait.act(sim.brick))
        speeds[pause] = sim.info()["speed_mm_s"]
    assert speeds[0] == 0.0 and 0.0 < speeds[2] < speeds[5]


def test_walking_off_the_mat_ends_the_episode():
    sim = WalkerSim(light=QUIET)
    sim.reset(Random(0))
    sim.world.set_pose(sim.mat.width - 120.0, sim.mat.height / 2, 0.0)
    sim.world.cranks = [180.0, 0.0]
    done = False
    for _ in range(50):
        _, _, done = sim.step(BOTH)
        if done:
            break
    assert done and sim.info()["off_mat"]


@pytest.mark.parametrize("encoders", [False, True])
def test_check_env_passes_without_warnings(encoders):
    env = gym.make("brickrl/Walker-v0", render_mode="rgb_array", encoders=encoders)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)


def test_seeded_rollout_repeats_and_seeds_differ():
    def rollout(seed):
        env = gym.make("brickrl/Walker-v0", encoders=True)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs.tolist()]
        for _ in range(150):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            out.append((obs.tolist(), r, term, info["distance_mm"]))
        return out

    assert rollout(7) == rollout(7)
    assert rollout(7) != rollout(8)


def test_info_reports_true_distance_not_the_light():
    env = gym.make("brickrl/Walker-v0")
    obs, info = env.reset(seed=0)
    assert info["distance_mm"] == 0.0 and info["touch"] == [True, True]
    assert obs.tolist() == [-0.5, -0.5, 0.0]
    for _ in range(100):
        _, _, _, _, info = env.step(LEFT_ONLY)
    assert info["steps"] == 100 and info["time_ms"] == 15000
    assert info["speed_mm_s"] == pytest.approx(info["distance_mm"] / 15.0)
