"""The SOQ paper's beacon search in the simulator: the core task plus the arena.

``BeaconSim`` runs ``core.tasks.beacon.BeaconTask`` for the tracked robot on the
walled ``arena`` mat. Each episode starts from a random pose (position and heading)
clear of the walls and outside the IR sensor's near range. The robot has arrived
when the step's own IR reading says so (``core.tasks.beacon.arrived_by_reading``,
the test the real robot uses); it has crashed when its body touches a wall.
"""

import math
import random

from brickrl.core.tasks.beacon import ARRIVE_DISTANCE, ARRIVE_HEADING, BeaconTask, arrived_by_reading

from .brick import SimBrick
from .mats import make_mat
from .sensors import InfraredModel
from .world import World

START_CLEAR_MM = 500.0
"""Starts are at least this far from the beacon: beyond the IR sensor's unreliable
near range (35 cm, ev3dev-lang-python #520) and its arrival distance (about 36 cm)."""


class BeaconSim:
    """The beacon task in a walled arena.

    Args:
        mat: a mat name or ``Mat`` whose edges are walls.
        robot: a robot name or spec with an IR sensor.
        beacon: (x, y) of the beacon in mm; default: 300 mm in from the arena's right
            wall, half way up.
        seed: seeds the world's sensor noise and track slip.
        infrared: the ``InfraredModel`` (quirks are options there).
        period_ms: the decision period.
        arrive_distance, arrive_heading: IR units for ``arrived_by_reading``.
        timing, radius_skid: see ``world.World``.
        task_options: passed to ``BeaconTask`` (bins, rewards).
    """

    def __init__(self, mat="arena", robot="tracked", beacon=None, seed=0, infrared=InfraredModel(),
                 period_ms=100, arrive_distance=ARRIVE_DISTANCE,
                 arrive_heading=ARRIVE_HEADING, substep_ms=25, timing="ideal", radius_skid=False,
                 **task_options):
        self.mat = make_mat(mat) if isinstance(mat, str) else mat
        if beacon is None:
            beacon = (self.mat.width - 300.0, self.mat.height / 2.0)
        if not self.mat.contains(beacon[0], beacon[1]):
            raise ValueError("beacon {} is not on the {} mat".format(beacon, self.mat.name))
        self.world = World(self.mat, robot, random.Random(seed), infrared=infrared,
                           substep_ms=substep_ms, beacon=beacon, timing=timing, radius_skid=radius_skid)
        if self.world.robot.ir_sensor is None:
            raise ValueError("the beacon task needs a robot with an infrared sensor")
        self.brick = SimBrick(self.world)
        self.arrive_distance = arrive_distance
        self.arrive_heading = arrive_heading
        self.task = BeaconTask(self.brick, self.episode_over, self.arrived, self.world.crashed,
                               period_ms=period_ms, **task_options)
        self.n_states = self.task.n_states
        self.n_actions = self.task.n_actions
        self.heuristic = self.task.heuristic

    def _bearing(self):
        """The truth: (distance in mm, bearing in degrees) from the IR sensor to the beacon."""
        w = self.world
        sx, sy = w.point(*w.robot.ir_sensor)
        bx, by = w.beacon_at
        angle = math.degrees(math.atan2(by - sy, bx - sx) - w.theta)
        return math.hypot(bx - sx, by - sy), (angle + 180.0) % 360.0 - 180.0

    def arrived(self):
        """The beacon close and straight ahead in the step's IR reading."""
        return arrived_by_reading(self.task.reading, self.arrive_distance, self.arrive_heading)

    def episode_over(self):
        return self.arrived() or self.world.crashed()

    def reseed(self, seed):
        """Reseed the world's noise and slip: an episode's own randomness (the trainer's
        per-episode seed), apart from the start pose drawn in ``reset``."""
        self.world.rng = random.Random(seed)

    def reset(self, rng):
        """A random pose clear of the walls and START_CLEAR_MM from the beacon, then the first state."""
        w, margin = self.world, self.world.robot.body_radius_mm + 50.0
        while True:
            x = margin + rng.random() * (self.mat.width - 2 * margin)
            y = margin + rng.random() * (self.mat.height - 2 * margin)
            w.set_pose(x, y, (rng.random() - 0.5) * 2 * math.pi)
            if self._bearing()[0] >= START_CLEAR_MM:
                break
        return self.task.reset(rng)

    def step(self, action):
        return self.task.step(action)

    def info(self):
        distance, bearing = self._bearing()
        return {"arrived": self.arrived(), "crashed": self.world.crashed(),
                "beacon_mm": distance, "bearing_deg": bearing,
                "x": self.world.x, "y": self.world.y, "theta": self.world.theta}
