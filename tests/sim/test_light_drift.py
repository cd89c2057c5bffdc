"""The light readings' common drift (sim.light_drift), a light model's option the world applies."""

import dataclasses
import random

import numpy as np
import pytest

from brickrl.sim import LightModel, LineFollowSim
from brickrl.sim.light_drift import LightDrift
from brickrl.sim.robots import ROVERBOT


def _drifting_robot(drift):
    return dataclasses.replace(ROVERBOT, light=LightModel(drift=drift))


def _reads(drift, seed=0, n=3000, period=30):
    sim = LineFollowSim(robot=_drifting_robot(drift), seed=seed)
    world = sim.world
    world.set_pose(world.mat.width / 2, world.mat.height / 2, 0.0)  # over white paper
    out = []
    for _ in range(n):
        world.advance(period)
        out.append(world.light("left"))
    return np.array(out, dtype=float)


def _lag1(x):
    x = x - x.mean()
    return float((x[1:] * x[:-1]).mean() / x.var())


def test_drift_makes_readings_a_decision_apart_correlated_and_is_seeded():
    plain, drifted = _reads(None), _reads(LightDrift(sigma=0.3, tau_ms=1500))
    assert abs(_lag1(plain)) < 0.1 < 0.5 < _lag1(drifted)
    assert drifted.std() > 2 * plain.std()
    assert (drifted == _reads(LightDrift(sigma=0.3, tau_ms=1500))).all()
    assert not (drifted == _reads(LightDrift(sigma=0.3, tau_ms=1500), seed=1)).all()


def test_the_gain_is_one_when_placed_and_moves_once_per_step():
    sim = LineFollowSim(robot=_drifting_robot(LightDrift(sigma=0.3)), seed=0)
    world = sim.world
    sim.reset(random.Random(0))
    assert world.drift_gain == 0.0
    world.advance(30)
    world.light("left")
    first = world.drift_gain
    world.light("right")
    assert first != 0.0 and world.drift_gain == first  # both sensors share one gain
    world.advance(30)
    world.light("left")
    assert world.drift_gain != first
    sim.reset(random.Random(1))
    assert world.drift_gain == 0.0


def test_calibration_at_rest_does_not_see_the_drift():
    plain = LineFollowSim(seed=4).calibration
    drifted = LineFollowSim(robot=_drifting_robot(LightDrift(sigma=0.5)), seed=4).calibration
    assert (drifted.light, drifted.dark) == (plain.light, plain.dark)


def test_a_darker_gain_dims_the_white_paper():
    world = LineFollowSim(robot=_drifting_robot(LightDrift(sigma=0.3)), seed=0).world
    world.set_pose(world.mat.width / 2, world.mat.height / 2, 0.0)
    world.light_noise = 0.0
    bright = world.light("left")
    world.advance(30)
    world._drift_ms, world.drift_gain = world.time_ms, -0.5
    assert abs(world.light("left") - bright * 0.5) <= 1


@pytest.mark.parametrize("bad", [dict(sigma=-0.1), dict(tau_ms=0.0)])
def test_impossible_drifts_are_refused(bad):
    with pytest.raises(ValueError, match="light drift needs"):
        LightDrift(**bad)
