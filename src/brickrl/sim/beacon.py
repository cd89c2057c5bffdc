"""The SOQ paper's beacon search in the simulator: the core task plus the arena.

``BeaconSim`` runs ``core.tasks.beacon.BeaconTask`` for the tracked robot on the
walled ``arena`` mat. Each episode starts from a random pose (position and heading)
clear of the walls. The robot has arrived when its IR sensor is within
``arrive_mm`` of the beacon with the beacon within ``arrive_deg`` of straight ahead;
it has crashed when its body touches a wall.
"""

import math
import random

from brickrl.core.tasks.beacon import BeaconTask

from .brick import SimBrick
from .mats import make_mat
from .sensors import InfraredModel
from .world import World


class BeaconSim:
    """The beacon task in a walled arena.

    Args:
        mat: a mat name or ``Mat`` whose edges are walls.
        robot: a robot name or spec with an IR sensor.
        beacon: (x, y) of the beacon in mm; default: 300 mm in from the arena's right
            wall, half way up.
        seed: seeds the world's sensor noise and track slip.
        infrared: the ``InfraredModel`` (quirks are options there).
        period_ms, arrive_mm, arrive_deg: see the module docstring.
        task_options: passed to ``BeaconTask`` (bins, rewards).
    """

    def __init__(self, mat="arena", robot="tracked", beacon=None, seed=0, infrared=InfraredModel(),
                 period_ms=100, arrive_mm=150.0, arrive_deg=20.0, substep_ms=25, **task_options):
        self.mat = make_mat(mat) if isinstance(mat, str) else mat
        if beacon is None:
            beacon = (self.mat.width - 300.0, self.mat.height / 2.0)
        if not self.mat.contains(beacon[0], beacon[1]):
            raise ValueError("beacon {} is not on the {} mat".format(beacon, self.mat.name))
        self.world = World(self.mat, robot, random.Random(seed), infrared=infrared,
                           substep_ms=substep_ms, beacon=beacon)
        if self.world.robot.ir_sensor is None:
            raise ValueError("the beacon task needs a robot with an infrared sensor")
        self.brick = SimBrick(self.world)
        self._bearing_at = (None, None, None)
        self.arrive_mm = arrive_mm
        self.arrive_deg = arrive_deg
        self.task = BeaconTask(self.brick, self.episode_over, self.arrived, self.world.crashed,
                               period_ms=period_ms, **task_options)
        self.n_states = self.task.n_states
        self.n_actions = self.task.n_actions
        self.heuristic = self.task.heuristic

    def _bearing(self):
        """(distance in mm, bearing in degrees) from the IR sensor to the beacon, once
        per moment of simulated time (the task and the episode end both ask)."""
        w = self.world
        if self._bearing_at[0] == w.time_ms and self._bearing_at[1] == (w.x, w.y, w.theta):
            return self._bearing_at[2]
        sx, sy = w.point(*w.robot.ir_sensor)
        bx, by = w.beacon_at
        angle = math.degrees(math.atan2(by - sy, bx - sx) - w.theta)
        result = math.hypot(bx - sx, by - sy), (angle + 180.0) % 360.0 - 180.0
        self._bearing_at = (w.time_ms, (w.x, w.y, w.theta), result)
        return result

    def arrived(self):
        """Close to the beacon and facing it."""
        distance, bearing = self._bearing()
        return distance <= self.arrive_mm and abs(bearing) <= self.arrive_deg

    def episode_over(self):
        return self.arrived() or self.world.crashed()

    def reseed(self, seed):
        """Reseed the world's noise and slip: an episode's own randomness (the trainer's
        per-episode seed), apart from the start pose drawn in ``reset``."""
        self.world.rng = random.Random(seed)

    def reset(self, rng):
        """A random pose clear of the walls and not already arrived, then the first state."""
        w, margin = self.world, self.world.robot.body_radius_mm + 50.0
        while True:
            x = margin + rng.random() * (self.mat.width - 2 * margin)
            y = margin + rng.random() * (self.mat.height - 2 * margin)
            w.set_pose(x, y, (rng.random() - 0.5) * 2 * math.pi)
            if self._bearing()[0] > 2 * self.arrive_mm:
                break
        return self.task.reset(rng)

    def step(self, action):
        return self.task.step(action)

    def info(self):
        distance, bearing = self._bearing()
        return {"arrived": self.arrived(), "crashed": self.world.crashed(),
                "beacon_mm": distance, "bearing_deg": bearing,
                "x": self.world.x, "y": self.world.y, "theta": self.world.theta}
