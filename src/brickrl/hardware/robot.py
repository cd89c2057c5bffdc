"""Connecting the PC's trainer to a real robot: ``--robot remote:HOST:PORT``.

The token comes from BRICKRL_TOKEN; the line follower's light scaling from a file
``brickrl calibrate`` wrote, given as ``--param task.calibration=FILE``.
"""

import json

from brickrl.core.features import Calibration

from .remote import RemoteBrick, parse_robot
from .server import read_token


def load_calibration(path):
    try:
        with open(path) as f:
            return Calibration.from_dict(json.load(f))
    except OSError as e:
        raise ValueError("cannot read the calibration {}: {}".format(path, e.strerror)) from None
    except ValueError as e:
        raise ValueError("{} is not a brickrl calibration: {}".format(path, e)) from None


def connect(robot):
    """The RemoteBrick of a ``remote:HOST:PORT`` spec."""
    host, port = parse_robot(robot)
    return RemoteBrick(host, port, read_token())
