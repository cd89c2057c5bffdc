"""What the fast engines cover, by exact type: deny by default.

A fused loop (``fused.py``, ``fused_walker.py``) or a batch engine replaces the
layered objects of a run (task, world, mat, track, robot, motors, sensors, brick,
agent, its table, policy, step size, generator, features) by its own arithmetic. It
may do so only for objects whose type it was written for: a subclass may override any
method (a brighter ``light()``, another skid), so it is not covered, and the layered
loop (``core.run_episode``) plays it. So does physics the fast loops do not model (a
light drift). Each function here returns the first object
that is not exactly a covered type, as a reason, or None when every one is.
"""

import random

from brickrl.core.encoding import encoder
from brickrl.core.features import Calibration, StateIndex, TileCoder
from brickrl.core.linear import LinearApproximator
from brickrl.core.linear_sarsa import LinearSarsa
from brickrl.core.policies import EpsilonGreedy, Greedy, UntriedFirst
from brickrl.core.qlearning import QLearning
from brickrl.core.rng import Random
from brickrl.core.soq import SOQ
from brickrl.core.step_sizes import Constant, Decaying, InverseVisits
from brickrl.core.tables import BestActionTable, QTable
from brickrl.core.tasks.beacon import BeaconTask
from brickrl.core.tasks.line_follow import LineFollowTask
from brickrl.core.tasks.walker import WalkerTask
from brickrl.sim.beacon import BeaconSim
from brickrl.sim.brick import SimBrick
from brickrl.sim.line_follow import LineFollowSim
from brickrl.sim.mats import Mat
from brickrl.sim.motors import MotorModel
from brickrl.sim.robots import RobotSpec
from brickrl.sim.sensors import InfraredModel
from brickrl.sim.timing import Timing
from brickrl.sim.track import Track
from brickrl.sim.walker import WalkerSim
from brickrl.sim.walker_world import WalkerBrick, WalkerSpec, WalkerWorld
from brickrl.sim.world import World

from ..taskview import TaskView

STEP_SIZES = (Constant, Decaying, InverseVisits)


def odd_one(parts):
    """The first of ``parts`` ((name, object, types)) whose object's type is not exactly
    one of its types, as a reason ("a world of its own: Bright"), or None."""
    for name, obj, types in parts:
        if type(obj) not in types:
            return "a {} of its own ({})".format(name, type(obj).__name__)
    return None


def _world_parts(sim, world_types=(World,), brick_types=(SimBrick,)):
    world = sim.world
    robot = world.robot
    parts = [("world", world, world_types), ("mat", world.mat, (Mat,)), ("robot", robot, (RobotSpec,)),
             ("timing", world.timing, (Timing,)), ("world generator", world.rng, (random.Random,)),
             ("brick", sim.brick, brick_types)]
    if robot.motors is not None:
        parts.append(("motor model", robot.motors, (MotorModel,)))
    return parts


def line_follow(view):
    """Why the line-follow engines do not cover this task view, or None."""
    sim = view.task
    why = odd_one([("task view", view, (TaskView,)), ("task", sim, (LineFollowSim,))])
    if why:
        return why
    if sim.track is None:
        return "a mat without a track"
    if sim.world.light_drift is not None:
        return "a drifting light reading"
    return odd_one(_world_parts(sim) + [
        ("track", sim.track, (Track,)), ("core task", sim.task, (LineFollowTask,)),
        ("calibration", sim.task.calibration, (Calibration,))]) or _wired(sim)


def beacon(view):
    """Why the beacon engines do not cover this task view, or None."""
    sim = view.task
    return odd_one([("task view", view, (TaskView,)), ("task", sim, (BeaconSim,))]) or odd_one(
        _world_parts(sim) + [("infrared model", sim.world.infrared, (InfraredModel,)),
                             ("core task", sim.task, (BeaconTask,)),
                             ("state index", sim.task.index, (StateIndex,))]) or _wired(sim)


def walker(view):
    """Why the walker engines do not cover this task view, or None."""
    return odd_one([("task view", view, (TaskView,))]) or walker_sim(view.task)


def walker_sim(sim):
    """Why the walker engines do not cover this simulator, or None."""
    why = odd_one([("task", sim, (WalkerSim,))])
    if why:
        return why
    if sim.world.light_drift is not None:
        return "a drifting light reading"
    parts = _world_parts(sim, (WalkerWorld,), (WalkerBrick,))
    parts += [("legs", sim.world.legs, (WalkerSpec,)), ("core task", sim.task, (WalkerTask,))]
    return odd_one(parts) or _wired(sim)


def _wired(sim):
    """The task's brick over the task's world (a swapped brick or world is not covered)."""
    if sim.task.brick is not sim.brick or sim.brick.world is not sim.world:
        return "a brick that is not over the task's world"
    return None


def linear_sarsa(agent, view=None, policies=(EpsilonGreedy, Greedy)):
    """Why the engines' linear Sarsa does not cover this agent (and the view's features,
    when given), or None."""
    why = odd_one([("agent", agent, (LinearSarsa,))]) or odd_one([
                   ("approximator", agent.table, (LinearApproximator,)), ("policy", agent.policy, policies), ("step size", agent.step_size, STEP_SIZES),
                   ("agent generator", agent.rng, (Random,))])
    if why or view is None:
        return why
    if view.spec.get("kind") not in ("raw", "tiles"):
        return "features of kind {!r}".format(view.spec.get("kind"))
    return features(view)


def features(view):
    """Why the engines do not cover the view's encoder (the one ``core.encoding.encoder``
    builds from its spec), or None."""
    kind, encode = view.spec.get("kind"), view.encode
    if kind == "raw":
        exact = encode is list
    elif kind == "tiles":
        exact = getattr(encode, "__func__", None) is TileCoder.features and type(encode.__self__) is TileCoder
    elif kind == "identity":
        exact = getattr(encode, "__code__", None) is encoder({"kind": "identity"}).__code__
    else:
        return "features of kind {!r}".format(kind)
    return None if exact else "an encoder of its own"


def tabular(agent, view):
    """Why the engines' Q-learning or SOQ does not cover this agent, or None."""
    why = features(view)
    if why is None and view.spec.get("kind") != "identity":
        why = "states of kind {!r}".format(view.spec.get("kind"))
    if why:
        return why
    if type(agent) is QLearning:
        return odd_one([("table", agent.table, (QTable,)), ("policy", agent.policy, (EpsilonGreedy, Greedy)),
                        ("step size", agent.step_size, STEP_SIZES), ("agent generator", agent.rng, (Random,))])
    if type(agent) is SOQ:
        return odd_one([("table", agent.table, (BestActionTable,)), ("policy", agent.policy, (UntriedFirst,)),
                        ("step size", agent.step_size, STEP_SIZES), ("agent generator", agent.rng, (Random,))])
    return "an agent of its own ({})".format(type(agent).__name__)
