"""The robot profiles: each says what it is for, and brings its own light sensors where it has them."""

import pytest

from brickrl.sim import LightModel, LineFollowSim
from brickrl.sim.robots import ROBOTS, VAMPLEW, robot_spec


def test_every_profile_says_what_it_is_for():
    for name, robot in ROBOTS.items():
        assert robot.name == name and len(robot.doc) > 20


def test_a_profiles_light_model_reaches_its_world_unless_one_is_given():
    assert LineFollowSim(robot="vamplew").world.light_noise == VAMPLEW.light.noise == 7.5
    assert LineFollowSim(robot=VAMPLEW).world.light_drift == VAMPLEW.light.drift is not None
    assert LineFollowSim(robot="roverbot").world.light_noise == LightModel().noise
    assert LineFollowSim(robot="vamplew", light=LightModel(noise=2.0)).world.light_noise == 2.0


def test_the_paper_profile_backs_away_when_its_turns_alternate():
    left, right = VAMPLEW.motors.speeds(-6, 15)
    assert abs(left) > abs(right)  # the slow wheel backward is effectively the faster one


def test_unknown_robot_names_are_refused():
    with pytest.raises(ValueError, match="unknown robot 'vamplw'"):
        robot_spec("vamplw")
