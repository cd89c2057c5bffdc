"""Connecting the PC's trainer to a real robot: ``--robot remote:HOST:PORT``.

The token comes from BRICKRL_TOKEN; the line follower's light scaling from a file
``brickrl calibrate`` wrote, given as ``--param task.calibration=FILE``.
"""

import json

from brickrl.core.features import Calibration

from .remote import RemoteBrick, SensingBrick, parse_robot
from .server import read_token


def load_calibration(path):
    try:
        with open(path) as f:
            return Calibration.from_dict(json.load(f))
    except OSError as e:
        raise ValueError("cannot read the calibration {}: {}".format(path, e.strerror)) from None
    except ValueError as e:
        raise ValueError("{} is not a brickrl calibration: {}".format(path, e)) from None


def connect(robot, readings=()):
    """The Brick of a ``remote:HOST:PORT`` spec. With ``readings`` (what a task reads
    each step, as ``RemoteBrick.sense`` takes them) a decision costs two round trips:
    see ``SensingBrick``."""
    host, port = parse_robot(robot)
    remote = RemoteBrick(host, port, read_token())
    return SensingBrick(remote, readings) if readings else remote
