"""Motor models: the EV3's linear speed, and the RCX hypothesis under which alternating turns reverse."""

import pytest

from brickrl.core import Random
from brickrl.core.tasks.line_follow import LEFT, RIGHT
from brickrl.sim import LineFollowSim
from brickrl.sim.motors import EV3_LINEAR, RCX_HYPOTHESIS, MotorModel


def test_the_ev3_motor_is_linear_up_to_1050_deg_per_s():
    assert EV3_LINEAR.speeds(15, -6) == (157.5, -63.0)
    assert EV3_LINEAR.speeds(100, -100) == (1050.0, -1050.0)
    assert EV3_LINEAR.speeds(0, 0) == (0.0, 0.0)


def test_gains_are_per_motor_and_per_direction():
    m = MotorModel(gains=((1.0, 2.0), (0.5, 1.0)))
    assert m.speeds(10, 10) == (105.0, 52.5)
    assert m.speeds(-10, -10) == (-210.0, -105.0)


def test_under_the_rcx_hypothesis_the_slow_backward_wheel_outruns_the_fast_one():
    left, right = RCX_HYPOTHESIS.speeds(-6, 15)
    assert -left > right > 0
    # Straight driving keeps the Roverbot's pace at 15%.
    assert RCX_HYPOTHESIS.speeds(15, 15) == EV3_LINEAR.speeds(15, 15)


@pytest.mark.parametrize("curve, gains", [(((50.0, 10.0),), ((1, 1), (1, 1))),
                                          (((50.0, 10.0), (100.0, 5.0)), ((1, 1), (1, 1))),
                                          (((100.0, 10.0),), ((1, 0), (1, 1)))])
def test_bad_motor_models_are_refused(curve, gains):
    with pytest.raises(ValueError, match="motor"):
        MotorModel(curve=curve, gains=gains)


@pytest.mark.parametrize("robot, direction", [("roverbot", 1), ("rcx", -1)])
def test_alternating_turns_creep_forward_on_the_ev3_and_reverse_on_the_rcx(robot, direction):
    # Vamplew, Section 5.2: alternating left and right turns reversed the RCX robot
    # slowly in a straight line, on the line and paid by on-track all the way.
    sim = LineFollowSim(robot=robot, reward="on-track")
    sim.reset(Random(0))
    paid = sum(sim.step(LEFT if n % 2 else RIGHT)[1] for n in range(250))
    info = sim.info()
    assert paid == 250 and info["on_track"]
    assert direction * info["progress"] > 0.004
