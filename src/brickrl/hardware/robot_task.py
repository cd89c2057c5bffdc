"""The core tasks over a real robot, where only a person knows when an episode is over.

Vamplew ended each episode by hand; here a press of the centre button does, or, for
the beacon, arrival as the robot itself sees it: the beacon close and straight ahead
(``core.tasks.beacon.arrived_by_reading``). A real robot gives no truth (no progress
along a track, no position), so ``info()`` reports the figures the simulator would, as
None where unknown. ``line_follow`` and ``beacon`` build the two tasks a robot runs;
``ROBOT_TASKS`` is how the brick program finds one by its name. Python 3.5 syntax: the
on-brick program and the PC's remote training both use it.
"""

from ..core.tasks.beacon import BeaconTask, arrived_by_reading
from ..core.tasks.line_follow import DEFAULT_REWARD, LineFollowTask
from .ui import wait_press


class RobotTask:
    """A core task over ``brick``; episodes end on a centre press (or on ``ending``).

    Args:
        brick: a Brick.
        build: ``build(episode_over)`` -> the core task, which calls ``episode_over()``
            after each step.
        figures: ``figures()`` -> what ``info()`` reports beside ``stopped``: the
            simulator's figures, None where a robot cannot know them.
        ending: an object whose call tells whether the step just taken also ended the
            episode (arrival), with ``reset()`` for a new episode; or None.
        wait_for_start: ``reset`` stops the motors and waits for a centre press, so
            that a person can put the robot back first (the PC's trainer runs
            episodes back to back; the brick program has its own idle loop).
    """

    def __init__(self, brick, build, figures, ending=None, wait_for_start=False):
        self.brick = brick
        self.figures = figures
        self.ending = ending
        self.wait_for_start = wait_for_start
        self.stopped = False
        self.task = build(self.episode_over)
        self.n_actions = self.task.n_actions
        self.heuristic = self.task.heuristic
        for size in ("n_states", "n_features"):
            if hasattr(self.task, size):
                setattr(self, size, getattr(self.task, size))

    def episode_over(self):
        if "center" in self.brick.buttons():
            self.stopped = True
        return self.stopped or bool(self.ending and self.ending.seen)

    def reset(self, rng):
        if self.wait_for_start:
            self.brick.stop()
            wait_press(self.brick, ("center",))
        self.stopped = False
        if self.ending:
            self.ending.reset()
        return self.task.reset(rng)

    def step(self, action):
        obs, reward, done = self.task.step(action)
        if done:
            self.brick.stop()
        return obs, reward, done

    def info(self):
        """What is known at the episode's end; None where only a simulator would know."""
        info = self.figures()
        info["stopped"] = self.stopped
        return info


def line_follow(brick, options, calibration, reward=None, wait_for_start=False):
    """Vamplew's line follower over ``brick``, its light sensors scaled by ``calibration``."""
    if calibration is None:
        raise ValueError("line following on a robot needs a calibration of its light sensors")

    def build(episode_over):
        return LineFollowTask(brick, calibration, episode_over, reward or DEFAULT_REWARD, options["period_ms"])

    return RobotTask(brick, build, lambda: {"progress": None, "best_progress": None, "bends": None, "lap": None},
                     wait_for_start=wait_for_start)


class Arrival:
    """The beacon task's arrival, from the step's own IR reading (the core task asks
    after each step); ``seen`` remembers it for the episode's end."""

    def __init__(self):
        self.task = None
        self.seen = False

    def __call__(self):
        self.seen = arrived_by_reading(self.task.reading)
        return self.seen

    def reset(self):
        self.seen = False


def beacon(brick, options, calibration=None, reward=None, wait_for_start=False):
    """The SOQ paper's beacon seeker over ``brick``; an episode also ends on arrival.
    A robot knows no crashes (``calibration`` and ``reward`` are not used: the reward is fixed)."""
    arrival = Arrival()

    def build(episode_over):
        arrival.task = BeaconTask(brick, episode_over, arrival, lambda: False, options["heading_bins"],
                                  options["distance_bins"], options["period_ms"])
        return arrival.task

    return RobotTask(brick, build, lambda: {"arrived": arrival.seen, "crashed": None}, ending=arrival,
                     wait_for_start=wait_for_start)


ROBOT_TASKS = {"line-follow": (line_follow, True), "beacon": (beacon, False)}
"""Task name -> (its constructor over a robot, whether it needs a light calibration): how
the brick program, which has no task specs, finds its task."""
