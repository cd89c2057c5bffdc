"""The core tasks over a real robot, where only a person knows when an episode is over.

Vamplew ended each episode by hand; here a press of the centre button does, or, for
the beacon, arrival as the robot itself sees it: the beacon close and straight ahead.
A real robot gives no truth (no progress along a track, no position), so ``info()``
reports the figures the simulator would, as None where unknown. Python 3.5 syntax:
the on-brick program and the PC's remote training both use it.
"""

from ..core.tasks.beacon import ARRIVE_DISTANCE, ARRIVE_HEADING, BeaconTask, arrived_by_reading
from ..core.tasks.line_follow import LineFollowTask
from .ui import wait_press


class RobotTask:
    """A line-follow or beacon task over ``brick``; episodes end on a centre press.

    Args:
        name: "line-follow" or "beacon".
        brick: a Brick.
        options: the task's options (``period_ms``, bins, ...).
        calibration: the light sensors' ``Calibration`` (line-follow).
        reward: a line-follow reward name or callable.
        wait_for_start: ``reset`` stops the motors and waits for a centre press, so
            that a person can put the robot back first (the PC's trainer runs
            episodes back to back; the brick program has its own idle loop).
    """

    def __init__(self, name, brick, options, calibration=None, reward=None, arrive_distance=ARRIVE_DISTANCE,
                 arrive_heading=ARRIVE_HEADING, wait_for_start=False):
        self.name = name
        self.wait_for_start = wait_for_start
        self.brick = brick
        self.stopped = False
        self.arrive_distance = arrive_distance
        self.arrive_heading = arrive_heading
        self._arrived = False
        if name == "line-follow":
            if calibration is None:
                raise ValueError("line following on a robot needs a calibration of its light sensors")
            self.task = LineFollowTask(brick, calibration, self.episode_over, reward or "forward-on-track",
                                       options["period_ms"])
            self.n_features = self.task.n_features
        elif name == "beacon":
            self.task = BeaconTask(brick, self.episode_over, self.arrived, self.crashed,
                                   options["heading_bins"], options["distance_bins"], options["period_ms"])
            self.n_states = self.task.n_states
        else:
            raise ValueError("task must be 'line-follow' or 'beacon', got {!r}".format(name))
        self.n_actions = self.task.n_actions
        self.heuristic = self.task.heuristic

    def arrived(self):
        """The beacon close and nearly straight ahead, in the step's own IR reading."""
        self._arrived = arrived_by_reading(self.task.reading, self.arrive_distance, self.arrive_heading)
        return self._arrived

    def crashed(self):
        return False

    def episode_over(self):
        if "center" in self.brick.buttons():
            self.stopped = True
        return self.stopped or self._arrived

    def reset(self, rng):
        if self.wait_for_start:
            self.brick.stop()
            wait_press(self.brick, ("center",))
        self.stopped = False
        self._arrived = False
        return self.task.reset(rng)

    def step(self, action):
        obs, reward, done = self.task.step(action)
        if done:
            self.brick.stop()
        return obs, reward, done

    def info(self):
        """What is known at the episode's end; None where only a simulator would know."""
        if self.name == "line-follow":
            return {"progress": None, "best_progress": None, "bends": None, "lap": None,
                    "stopped": self.stopped}
        return {"arrived": self._arrived, "crashed": None, "stopped": self.stopped}
