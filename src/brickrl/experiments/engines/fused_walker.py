"""The walker's fused episode loop: ``core.run_episode`` over ``sim.walker.WalkerSim``
with linear Sarsa, the glue left out (see ``fused.py`` for the idea and its guarantees).

A course does what ``TaskView``, ``WalkerTask.step``, ``WalkerBrick`` and
``WalkerWorld.advance`` do, by their functions (``walker_world.walk``, ``rise``,
``pressed``, ``sensors.light_reader``, ``core.tasks.walker.observation``, ``mats.inside``,
compiled inline: ``inline``): the same draws from the world's generator (two motor
jitters and one light noise per decision), the same world and task; the agent is
``fused_agents.linear_sarsa3``. Covered: both observations (3 step-count features, or 9
with ``encoders``), TD(0) or traces, any step size, ``EpsilonGreedy`` or ``Greedy``, the
built-in ``BrightnessChange`` and a user's reward callable called as the task calls it.
Anything else (I/O time, the heuristic, recorded episodes) is played by
``core.run_episode``.
"""

import math

from brickrl.core import checks
from brickrl.core.tasks.walker import FULL, MOTORS_ON, BrightnessChange, crank_angle, observation
from brickrl.sim.sensors import light_reader
from brickrl.sim.mats import inside
from brickrl.sim.walker_world import extension_at, mechanics, pressed, rise, walk, wrapped_degrees

from . import covers, fused_agents, inline


def walker_loop(view, agent):
    """The fused loop for this walker task view and agent, or None when there is none
    (only for objects exactly of the types it covers, ``covers``)."""
    if covers.walker(view) is not None or covers.linear_sarsa(agent, view) is not None:
        return None
    task, world = view.task.task, view.task.world
    if view.spec.get("kind") != "raw" or task.light_sensor != "front":
        return None
    t = world.timing
    if t.read_ms or t.drive_ms or t.ramp_dps2:
        return None
    if agent.n_features in (3, 9):
        return _walker_sarsa
    return None


def _walker_sarsa(view, agent, obs, max_steps, greedy_mode):
    """The walker's episode with linear Sarsa; returns (return, steps, terminated)."""
    course = _walker_course(view)
    next(course)
    try:
        return fused_agents.linear_sarsa3(course, agent, obs, max_steps, greedy_mode)
    finally:
        course.close()


def _walker_course(view):
    """The walker's steps (drive, wait the period, count, touch, read, observe; then
    ``WalkerSim.episode_over``) as a course of feature lists."""
    sim = view.task
    task, world = sim.task, sim.world
    legs, mat, period = world.legs, world.mat, task.period_ms
    n_sub = max(1, int(math.ceil(period / world.substep_ms)))
    dt = period / 1000.0 / n_sub
    jitter, wrand = legs.speed_jitter, world.rng.random
    full = FULL / 100.0 * legs.max_speed_dps / legs.gear_ratio  # a powered crank's rate, deg/s
    mech = mechanics(legs, world.stop_action, dt)
    light = world.front_light()
    read = light_reader(light.rows, len(light.rows), len(light.rows[0]), light.px, light.forward_px, light.left_px,
                        light.noise)
    (c, s), (pf, pl) = world.heading(), world.robot.light_sensors["front"]
    cpf, spl, spf, cpl = c * pf, s * pl, s * pf, c * pl  # World.point's terms
    width, height_mm = mat.width, mat.height  # Mat.contains's bounds
    crank_mm, contact, height_gain = legs.crank_mm, legs.contact_deg, light.height_gain
    encoders, max_count, (zero0, zero1), gear = task.encoders, task.max_count, task.zero, task.gear_ratio
    reward_fn = task.reward
    dead_band = reward_fn.dead_band if type(reward_fn) is BrightnessChange else None
    x, y, (k0, k1), (a0, a1) = world.x, world.y, world.cranks, world.angles
    distance, time_ms, height = world.distance_mm, world.time_ms, world.height_mm
    (c0, c1), bright = task.counts, task.brightness
    steps, action = 0, (yield)
    try:
        while True:
            last = action
            on0, on1 = MOTORS_ON[action]
            m0 = (full if on0 else 0.0) * (1.0 + jitter * (2.0 * wrand() - 1.0) if jitter else 1.0) * dt
            m1 = (full if on1 else 0.0) * (1.0 + jitter * (2.0 * wrand() - 1.0) if jitter else 1.0) * dt
            k0, k1, a0, a1, x, y, distance = walk(k0, k1, a0, a1, x, y, distance, m0, m1, on0, on1, c, s, n_sub, mech)
            height = rise(k0, k1, crank_mm)
            time_ms += period
            c0 = _counted(c0, on0, k0, contact)
            c1 = _counted(c1, on1, k1, contact)
            dim = max(0.0, 1.0 - height_gain * height) if height_gain else None
            value = read(x, y, c, s, dim, wrand())
            reward = checks.number("reward", reward_fn(bright, value)) if dead_band is None \
                else (1.0 if value - bright > dead_band else (-1.0 if value - bright < -dead_band else 0.0))
            bright = value
            feats = _features(c0, c1, a0, a1, encoders, max_count, zero0, zero1, gear)
            steps += 1
            on_mat = inside(x, y, 0.0, width, 0.0, height_mm)
            if on_mat:
                on_mat = inside(x + cpf - spl, y + spf + cpl, 0.0, width, 0.0, height_mm)
            action = yield feats, reward, not on_mat
    finally:
        if steps:  # leave the world, task and simulator as the layered loop would
            world.drive(*[FULL if on else 0 for on in MOTORS_ON[last]])
            world.x, world.y, world.cranks = x, y, [k0, k1]
            world.angles[0], world.angles[1] = a0, a1
            world.distance_mm, world.time_ms, world.height_mm = distance, time_ms, height
            task.counts, task.brightness = [c0, c1], bright
            sim.steps += steps
            view.raw_obs = feats


def _counted(count, on, crank, contact):
    """A side's step count after a decision (``WalkerTask.step``): one more when its motor
    ran, 0 when its contact sensor is pressed (``WalkerWorld.touch``)."""
    touching = pressed(crank, contact)
    return 0 if touching else count + 1 if on else count


def _features(c0, c1, a0, a1, encoders, max_count, zero0, zero1, gear):
    """``WalkerTask.observe`` of the counts and, with ``encoders``, the motors' readings
    (whole degrees)."""
    angles = None
    if encoders:
        z0 = crank_angle(int(round(a0)), zero0, gear)
        z1 = crank_angle(int(round(a1)), zero1, gear)
        angles = z0, z1
    obs = observation((c0, c1), max_count, angles)
    return obs


_walker_course = inline.inlined(_walker_course, walk=walk, wrapped_degrees=wrapped_degrees, rise=rise,
                                extension_at=extension_at, _counted=_counted, pressed=pressed, read=light_reader,
                                _features=_features, crank_angle=crank_angle, observation=observation, inside=inside)
