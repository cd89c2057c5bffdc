import pytest

from brickrl.core.brick import Brick
from brickrl.sim import BeaconSim, LineFollowSim


def test_sim_brick_implements_every_brick_method():
    line, beacon = LineFollowSim(), BeaconSim()
    for name in ("drive", "stop", "light", "beacon", "touch", "angle", "wait", "millis", "buttons"):
        assert getattr(type(line.brick), name) is not getattr(Brick, name), name
    brick = line.brick
    brick.drive(30, 30)
    brick.wait(100)
    assert brick.millis() == 100 and brick.angle("left") == 32 and brick.buttons() == []
    assert 0 <= brick.light("left") <= 100
    brick.stop()
    brick.wait(100)
    assert brick.angle("left") == 32
    distance, heading = beacon.brick.beacon()
    assert (distance is None) == (heading is None)
    with pytest.raises(ValueError, match="touch"):
        brick.touch("front")
