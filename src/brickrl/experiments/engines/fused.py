"""Fused episode loops: ``core.run_episode`` over a simulated task, without the layers.

The trainer's episodes go through five layers per step (the loop, ``TaskView``, the
core task, ``SimBrick``, ``World``), and every layer checks its arguments; on the
PC's simulator those checks and calls cost about as much as the physics and the
learning together. Here a fused loop is a course (the task's steps, a generator: sent
an action, it yields the observation, the reward and whether the episode ended) and an
agent's loop over it (``fused_agents``). Both are written as calls of the layers' own
functions, in the same order and with the same draws from the same generators: the
motion (``sim.kinematics.turn``, ``along``, ``mover``, ``wrapped``), the light and IR
readings (``sim.sensors.light_reader``, ``InfraredModel.reader``), the calibration
(``Calibration.scale``, tabulated over the 101 readings), the truth and the lap
(``sim.line_follow.looker``, ``sim.track.nearest``), the mat's edges (``mats.inside``),
the built-in rewards; and compiled with those functions' bodies in place of the calls
(``inline``). What a layer recomputes every step from constants (a command's wheel
speeds, travels and turn without slip, the IR model's settings) a course takes once per
episode.

The arguments are checked once, at the episode boundary, by choosing the loop (each
task's finder, ``line_follow_loop``, ``beacon_loop``; ``fused_loop`` tries them all):
only objects exactly of the types a loop covers (``covers``), in an ideal world;
anything else (a subclass, motor ramps, I/O time, height terms, other agents or
policies, a real robot, recording a trace) is played by ``core.run_episode``.

Covered: the simulated line follower with ``LinearSarsa`` (TD(0) or traces, raw or
tile-coded readings), the simulated beacon search with ``QLearning`` or ``SOQ``, the
walker with ``LinearSarsa`` (``fused_walker.py``); a user's reward callable is called as
the task calls it. The reset (start pose, first readings) is the task's own code; only
steps are fused; the heuristic and a robot are not.
"""

import contextlib
import functools
import math
from functools import reduce
from itertools import chain
from operator import add

from brickrl.core import checks
from brickrl.core.features import TileCoder
from brickrl.core.soq import SOQ
from brickrl.core.tasks.beacon import COMMANDS, arrived_by_reading
from brickrl.core.tasks.line_follow import ON_TRACK_THRESHOLD, forward_on_track, on_track
from brickrl.sim.kinematics import along, mover, turn, wrapped
from brickrl.sim.line_follow import looker
from brickrl.sim.mats import inside
from brickrl.sim.sensors import InfraredModel, light_reader
from brickrl.sim.track import nearest

from . import covers, fused_agents, inline
from .fused_walker import walker_loop

_BEACON_POWERS = tuple((float(left), float(right)) for left, right in COMMANDS)


def _ideal_world(world):
    """Whether the world's steps are what the loops fuse: no I/O time, no ramp, no height."""
    t = world.timing
    return not (t.read_ms or t.drive_ms or t.ramp_dps2) and not world.height_gain


def fused_loop(view, agent):
    """The fused loop for this task view and agent, or None when there is none: only
    for objects exactly of the types a loop covers (``covers``), and ideal worlds."""
    return line_follow_loop(view, agent) or beacon_loop(view, agent) or walker_loop(view, agent)


def line_follow_loop(view, agent):
    """``fused_loop`` of the line follower (its record's finder)."""
    if covers.line_follow(view) is None and _ideal_world(view.task.world) and not view.task.world.robot.slip \
            and covers.linear_sarsa(agent, view) is None:
        return _line_follow_sarsa
    return None


def beacon_loop(view, agent):
    """``fused_loop`` of the beacon search (its record's finder)."""
    if covers.beacon(view) is None and _ideal_world(view.task.world) and covers.tabular(agent, view) is None:
        return _beacon_tabular
    return None


def play_fused(loop, view, agent, rng, max_steps, greedy_mode):
    """``core.run_episode(view, agent, rng, max_steps, greedy_mode)`` by ``loop``; the
    same result dict, and the task, world and agent left in the same state."""
    max_steps = checks.count("max_steps", max_steps)
    agent.greedy = greedy_mode
    agent.reset_episode()
    obs = view.reset(rng)
    # Only ``Learner`` uses NumPy: a loop without it runs without importing NumPy.
    numpy_used = loop is _line_follow_sarsa and not _on_lists(view, agent)
    try:
        with _numpy_quiet() if numpy_used else contextlib.nullcontext():
            total, steps, terminated = loop(view, agent, obs, max_steps, greedy_mode)
    finally:
        agent.greedy = False
    return {"return": total, "steps": steps, "terminated": terminated}


def _numpy_quiet():
    """NumPy's overflow warnings off: Python floats overflow quietly too."""
    import numpy as np

    return np.errstate(over="ignore", invalid="ignore")


def _on_lists(view, agent):
    """Whether ``_line_follow_sarsa`` plays the agent on the plain lists (raw readings,
    3 actions, a constant step size), with no ``Learner``."""
    return view.spec["kind"] == "raw" and not agent.step_size.counts and agent.table.n_features == 2 \
        and agent.n_actions == 3


def _line_follow_sarsa(view, agent, obs, max_steps, greedy_mode):
    """The line follower's episode with linear Sarsa; ``play_fused`` quiets ``Learner``'s
    NumPy overflows, as Python's floats are quiet."""
    course = _line_follow_course(view)
    readings = next(course)
    try:
        if _on_lists(view, agent):
            return fused_agents.linear_sarsa3(course, agent, list(obs), max_steps, greedy_mode)
        coder = TileCoder.from_dict(view.spec["coder"]) if view.spec["kind"] != "raw" else None
        learner = fused_agents.Learner(agent, coder)
        return fused_agents.learner_sarsa(course, agent, learner, readings, max_steps, greedy_mode)
    finally:
        course.close()


@functools.lru_cache(maxsize=16)
def _moves(motors, commands, period, n_sub, mm_per_deg):
    """What ``World.drive`` then ``World.advance(period)`` take from each command: (target
    speeds, per sub-step (wheel angles dl, dr and travels before slip dl_mm, dr_mm))."""
    targets = tuple(motors.speeds(left, right) for left, right in commands)
    dt = period / 1000.0 / n_sub
    return targets, tuple((t[0] * dt, t[1] * dt, t[0] * dt * mm_per_deg, t[1] * dt * mm_per_deg) for t in targets)


def _line_follow_course(view):
    """The line follower's steps (``LineFollowTask.step`` over ``SimBrick`` and ``World``,
    ``LineFollowSim``'s truth) as a course; first yields the task's calibrated readings."""
    sim = view.task
    task, world, look = sim.task, sim.world, looker(sim.track)
    r, period = world.robot, task.period_ms
    targets, sub = _moves(r.motors, tuple(task.commands), period, 1, world.mm_per_deg)
    moves = [(dl, dr) + turn(sl, sr, r.axle_mm, r.turn_efficiency, world.radius_skid)  # no slip: the same
             for dl, dr, sl, sr in sub]                                                   # turn every step
    left, right = (light_reader(world.light_rows, world.n_rows, world.n_cols, world.px_per_mm,
                                *world.light_spots[role], world.light_noise) for role in ("left", "right"))
    scaled = [task.calibration.scale(v) for v in range(101)]  # a reading is a whole 0..100
    (f1, l1), (f2, l2) = r.light_sensors["left"], r.light_sensors["right"]
    tf, tl = (f1 + f2) / 2.0, (l1 + l2) / 2.0  # the truth point between the sensors
    cos, sin, wrand, width, height = math.cos, math.sin, world.rng.random, world.mat.width, world.mat.height
    reward_fn = task.reward
    paid = 1 if reward_fn is forward_on_track else (2 if reward_fn is on_track else 0)  # 0: a user's
    x, y, th, c, s, time_ms = world.x, world.y, world.theta, world.cos_theta, world.sin_theta, world.time_ms
    (a0, a1), prev = world.angles, task.obs
    progress, best, lap, on_count = sim.progress, sim.best_progress, sim.lap, sim.on_track_decisions
    at_s, (at_x, at_y), on_line = sim.truth_s, sim.truth_at, sim.on_track
    last, action = None, (yield prev)
    try:
        while True:
            last = action
            dl, dr, dth, chord, half = moves[action]
            a0 += dl
            a1 += dr
            x, y, th = along(x, y, th, dth, chord, half)
            th = wrapped(th)
            c, s = cos(th), sin(th)
            time_ms += period
            seen_left = left(x, y, c, s, None, wrand())
            seen_right = right(x, y, c, s, None, wrand())
            readings = [scaled[seen_left], scaled[seen_right]]
            on_count += readings[0] + readings[1] < ON_TRACK_THRESHOLD  # LineFollowSim.step's count
            if paid == 1:
                reward = forward_on_track(prev, action, readings)
            elif paid == 2:
                reward = on_track(prev, action, readings)
            else:
                reward = checks.number("reward", reward_fn(prev, action, readings))
            prev = readings
            tx, ty = x + c * tf - s * tl, y + s * tf + c * tl
            on_line, located, arc_s, progress, now_lap = look(tx, ty, at_s, at_x, at_y, progress)
            if located:
                at_s, at_x, at_y, lap = arc_s, tx, ty, now_lap
                best = progress if progress > best else best
            on_mat = inside(x, y, 0.0, width, 0.0, height)
            action = yield readings, reward, not on_mat or lap
    finally:
        if last is not None:  # leave the world, task and truth as the layered loop would
            world.x, world.y, world.theta, world.cos_theta, world.sin_theta = x, y, th, c, s
            world.angles[0], world.angles[1] = a0, a1
            world.time_ms, world.powers = time_ms, (float(task.commands[last][0]), float(task.commands[last][1]))
            world.target_dps = world.dps = targets[last]
            task.obs = view.raw_obs = prev
            sim.progress, sim.best_progress, sim.on_track, sim.lap = progress, best, on_line, lap
            sim.on_track_decisions, sim.looked_ms = on_count, time_ms
            sim.truth_s, sim.truth_at = at_s, (at_x, at_y)


_line_follow_course = inline.inlined(_line_follow_course, along=along, wrapped=wrapped, left=light_reader,
                                     right=light_reader, look=looker, nearest=nearest, inside=inside,
                                     forward_on_track=forward_on_track, on_track=on_track)

_CELLS = {}


def reading_cells(index, arrive_distance, arrive_heading):
    """For every IR reading a step can give (distance 0..100, heading -25..25), at
    ``distance * 51 + heading + 25``: (state, arrived, last side), by the task's own
    ``StateIndex.index`` and ``arrived_by_reading``; built once per discretization."""
    h, d = index.parts
    key = (h.low, h.high, h.bins, h.missing, d.low, d.high, d.bins, d.missing, arrive_distance, arrive_heading)
    cells = _CELLS.get(key)
    if cells is None:
        cells = _CELLS[key] = [(index.index([heading, distance]),
                                arrived_by_reading((distance, heading), arrive_distance, arrive_heading),
                                0 if heading < 0 else 1)
                               for distance in range(101) for heading in range(-25, 26)]
    return cells


def _turned(angle, runs, taken):
    """An encoder's angle after the steps ``taken`` (actions), each adding its sub-steps'
    ``runs[action]`` in turn: the same additions in the same order as ``World.advance``,
    done at C speed."""
    return reduce(add, chain.from_iterable(map(runs.__getitem__, taken)), angle)


def _beacon_tabular(view, agent, state, max_steps, greedy_mode):
    """The beacon search's episode with Q-learning or SOQ."""
    course = _beacon_course(view)
    next(course)
    try:
        play = fused_agents.soq if type(agent) is SOQ else fused_agents.q_learning
        return play(course, agent, state, max_steps, greedy_mode)
    finally:
        course.close()


def _beacon_course(view):
    """The beacon search's steps (``BeaconTask.step`` over ``SimBrick`` and ``World``: the
    slipping tracks' sub-steps, one IR reading, the arrival and crash tests) as a course
    of states."""
    sim = view.task
    task, world = sim.task, sim.world
    r, period = world.robot, task.period_ms
    n_sub = max(1, int(math.ceil(period / world.substep_ms))) if r.slip else 1
    targets, sub = _moves(r.motors, COMMANDS, period, n_sub, world.mm_per_deg)
    # World.advance's encoders (angles += dl, dr each sub-step), added after the steps
    # (``_turned``): nothing reads them during the steps.
    taken = []
    took = taken.append
    travels, wrand = [(dl_mm, dr_mm) for _, _, dl_mm, dr_mm in sub], world.rng.random
    move = mover(n_sub, r.slip, wrand, r.axle_mm, r.turn_efficiency, world.radius_skid)
    cos, sin = math.cos, math.sin
    (ir_f, ir_l), (bx, by) = r.ir_sensor, world.beacon_at
    read = world.infrared.reader(wrand)
    cells = reading_cells(task.index, sim.arrive_distance, sim.arrive_heading)
    n_seen, walls, body = task.index.n_states, world.mat.walls, r.body_radius_mm
    high_x, high_y = world.mat.width - body, world.mat.height - body  # Mat.contains's bounds
    arrival, step_reward, crash_reward = task.arrival_reward, -task.step_cost, -task.crash_cost
    x, y, th, c, s, time_ms = world.x, world.y, world.theta, world.cos_theta, world.sin_theta, world.time_ms
    last_side, (distance, heading) = task.last_side, task.reading
    steps, action = 0, (yield)
    try:
        while True:
            last = action
            took(action)
            sl, sr = travels[action]
            x, y, th = move(x, y, th, sl, sr)
            th = wrapped(th)
            c, s = cos(th), sin(th)
            time_ms += period
            # BeaconTask.observe: one IR reading, into a state.
            dx, dy = bx - (x + c * ir_f - s * ir_l), by - (y + s * ir_f + c * ir_l)
            distance, heading = read(dx, dy, th, time_ms)
            if distance is None:
                state, arrived = n_seen + last_side, False
            else:
                state, arrived, last_side = cells[distance * 51 + heading + 25]
            steps += 1
            if arrived:
                action = yield state, arrival, True
                continue
            if walls:
                on_mat = inside(x, y, body, high_x, body, high_y)
                if not on_mat:
                    action = yield state, crash_reward, True
                    continue
            action = yield state, step_reward, False
    finally:
        world.angles[0] = _turned(world.angles[0], [(dl,) * n_sub for dl, _, _, _ in sub], taken)
        world.angles[1] = _turned(world.angles[1], [(dr,) * n_sub for _, dr, _, _ in sub], taken)
        if steps:  # leave the world and task as the layered loop would
            world.x, world.y, world.theta, world.cos_theta, world.sin_theta = x, y, th, c, s
            world.time_ms, world.powers = time_ms, _BEACON_POWERS[last]
            world.target_dps = world.dps = targets[last]
            task.reading, task.last_side = (distance, heading), last_side
            view.raw_obs = state


_beacon_course = inline.inlined(_beacon_course, move=mover, turn=turn, along=along, wrapped=wrapped,
                                read=InfraredModel.reader, inside=inside)
