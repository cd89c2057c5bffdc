"""A task over a real robot for the PC's trainer: ``--robot remote:HOST:PORT``, or a
stock-firmware EV3 by direct commands: ``ev3:usb``, ``ev3:bt:MAC``, ``ev3:wifi:HOST``.

A remote robot's token comes from BRICKRL_TOKEN; the line follower's light scaling from a file
``brickrl calibrate`` wrote, given as ``--param task.calibration=FILE``.
"""

import json

from brickrl.core.features import Calibration

from .remote import RemoteBrick, parse_robot
from .robot_task import RobotTask
from .server import read_token

ROBOT_OPTIONS = ("calibration",)


def load_calibration(path):
    try:
        with open(path) as f:
            return Calibration.from_dict(json.load(f))
    except OSError as e:
        raise ValueError("cannot read the calibration {}: {}".format(path, e.strerror)) from None
    except ValueError as e:
        raise ValueError("{} is not a brickrl calibration: {}".format(path, e)) from None


def connect(robot):
    """The Brick of a ``remote:HOST:PORT`` or ``ev3:...`` spec."""
    if isinstance(robot, str) and robot.startswith("ev3:"):
        from .ev3dc import open_ev3

        return open_ev3(robot)
    if not (isinstance(robot, str) and robot.startswith("remote:")):
        raise ValueError("robot must be remote:HOST:PORT, ev3:usb, ev3:bt:MAC or ev3:wifi:HOST[:PORT], "
                         "got {!r}".format(robot))
    host, port = parse_robot(robot)
    return RemoteBrick(host, port, read_token())


def robot_task(name, robot, options, reward=None, calibration=None):
    """The ``RobotTask`` ``name`` over ``robot``."""
    brick = connect(robot)
    cal = None
    if name == "line-follow":
        if calibration is None:
            raise ValueError("line following on a robot needs --param task.calibration=FILE; "
                             "write one with: brickrl calibrate --robot {}".format(robot))
        cal = load_calibration(calibration)
    return RobotTask(name, brick, options, cal, reward, wait_for_start=True)
