"""Deny by default: an object of a subclass, whatever it overrides, takes the layered loop
(``core.run_episode``) and no batch engine; where the subclass behaves differently, its
episodes are its own, not the fast engines' copy of the base class."""

import dataclasses

import pytest
from exact import same

from brickrl.experiments.engines import batch_line_follow as batch
from brickrl.experiments.engines import batch_beacon
from brickrl.experiments.engines import batch_walker
from brickrl.experiments.engines.fused import fused_loop
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.config import RunConfig


# Objects shared between runs (cached mats, robot specs, models): replaced by a copy.
SHARED = ("mat", "track", "robot", "motors", "timing", "infrared", "legs")


def _own(owner, name, methods):
    """Make ``owner.name`` of a subclass of its class, overriding ``methods``: the object
    itself, or a copy of a shared one."""
    obj = getattr(owner, name)
    cls = type("Own" + type(obj).__name__, (type(obj),), methods)
    if name in SHARED:
        own = object.__new__(cls)
        own.__dict__.update(obj.__dict__)
        object.__setattr__(owner, name, own)  # frozen dataclasses too
    else:
        obj.__class__ = cls


def _fresh(owner, name):
    """``owner.name`` replaced by a copy of its own (it is shared between runs)."""
    setattr(owner, name, dataclasses.replace(getattr(owner, name)))
    return getattr(owner, name)


def _brighter_light(self, sensor):
    return min(100, int(type(self).__mro__[1].light(self, sensor) * 1.5) + 3)


def _inverted_light(self, sensor):
    return 100 - type(self).__mro__[1].light(self, sensor)


def _half(method_name):
    def half(self, *args):
        return getattr(type(self).__mro__[1], method_name)(self, *args) * 0.5
    return half


# (what is replaced, how to reach it from a run, overrides: {} only subclasses it)
LINE_FOLLOW = [
    ("task", lambda r: r, "task", {}),
    ("world", lambda r: r.task, "world", {"light": _brighter_light}),
    ("mat", lambda r: r.task.world, "mat", {"contains": lambda self, x, y, margin=0.0: False}),
    ("track", lambda r: r.task, "track", {"locate": lambda self, x, y: (0.0, 0.0)}),
    ("robot", lambda r: r.task.world, "robot", {}),
    ("motor model", lambda r: _fresh(r.task.world, "robot"), "motors",
     {"speeds": lambda self, left, right: tuple(0.8 * v for v in type(self).__mro__[1].speeds(self, left, right))}),
    ("timing", lambda r: r.task.world, "timing", {}),
    ("world generator", lambda r: r.task.world, "rng", {}),  # reseeded each episode
    ("brick", lambda r: r.task, "brick", {"light": _brighter_light}),
    ("core task", lambda r: r.task, "task", {}),
    ("calibration", lambda r: r.task.task, "calibration", {"scale": _half("scale")}),
    ("task view", lambda r: r, "view", {}),
    ("agent", lambda r: r, "agent", {"update": lambda self, *a: None}),
    ("approximator", lambda r: r.agent, "table", {"values": lambda self, f: [0.0, 1.0, 0.0]}),
    ("policy", lambda r: r.agent, "policy", {"select": lambda self, values, eps, rng: 2}),
    ("step size", lambda r: r.agent, "step_size", {"__call__": lambda self, n: 0.5}),
    ("agent generator", lambda r: r.agent, "rng", {}),
]

BEACON = [
    ("task", lambda r: r, "task", {}),
    ("world", lambda r: r.task, "world", {"crashed": lambda self: True}),
    ("infrared model", lambda r: r.task.world, "infrared", {"read": lambda self, *a: (None, None)}),
    ("core task", lambda r: r.task, "task", {}),
    ("state index", lambda r: r.task.task, "index", {}),
    ("agent", lambda r: r, "agent", {"update": lambda self, *a: None}),
    ("table", lambda r: r.agent, "table", {}),
    ("policy", lambda r: r.agent, "policy", {}),
    ("step size", lambda r: r.agent, "step_size", {"__call__": lambda self, n: -0.5}),
]

WALKER = [
    ("task", lambda r: r, "task", {}),
    ("world", lambda r: r.task, "world", {"light": _inverted_light}),
    ("legs", lambda r: r.task.world, "legs", {}),
    ("brick", lambda r: r.task, "brick", {"light": _inverted_light}),
    ("core task", lambda r: r.task, "task", {}),
    ("agent", lambda r: r, "agent", {"update": lambda self, *a: None}),
    ("policy", lambda r: r.agent, "policy", {"select": lambda self, values, eps, rng: 0}),
]

SETUPS = {
    "line-follow": ("linear-sarsa", {"max_steps": 300}, {"epsilon": 0.2}, batch._why_not),
    "beacon": ("q-learning", {"max_steps": 150}, {}, batch_beacon.why_not),
    "walker": ("linear-sarsa", {}, {}, batch_walker.why_not),
}


def _run(task, replace=None):
    agent, task_params, params, _ = SETUPS[task]
    run = Run(RunConfig(task=task, agent=agent, seed=3, params=params, task_params=task_params))
    if replace is not None:
        _, reach, name, methods = replace
        _own(reach(run), name, methods)
    return run


def _rows(run):
    return [run.episode(e, mode)[0] for e in range(2) for mode in ("train", "test")]


@pytest.mark.parametrize("task, replace", [("line-follow", c) for c in LINE_FOLLOW] + [("beacon", c) for c in BEACON]
                         + [("walker", c) for c in WALKER], ids=lambda v: v[0] if isinstance(v, tuple) else v)
def test_a_subclass_takes_the_layered_loop(task, replace):
    base = _run(task)
    assert fused_loop(base.view, base.agent) is not None and SETUPS[task][3](base) is None
    run = _run(task, replace)
    assert fused_loop(run.view, run.agent) is None
    assert SETUPS[task][3](run) is not None
    if replace[3]:
        # The subclass's own behaviour shows: the layered loop played it.
        assert not same(_rows(run), _rows(base))


def test_a_brighter_world_gives_its_own_episodes():
    """The case that once went silently wrong: a fast loop copying the base world's
    light would return the plain world's steps."""
    runs = []
    for fused in (True, False):
        run = _run("line-follow", LINE_FOLLOW[1])
        if not fused:
            run.engine.fused = None
        runs.append(run)
    assert same(_rows(runs[0]), _rows(runs[1]))


def test_an_encoder_of_its_own_takes_the_layered_loop():
    run = _run("line-follow")
    run.view.encode = lambda obs: [float(v) for v in obs]
    assert fused_loop(run.view, run.agent) is None and "encoder" in batch._why_not(run)


def test_a_drifting_light_reading_takes_the_layered_loop_and_gives_its_own_episodes():
    from brickrl.sim.light_drift import LightDrift

    base, run = _run("line-follow"), _run("line-follow")
    run.task.world.light_drift = LightDrift(sigma=0.3, tau_ms=2300)
    assert fused_loop(run.view, run.agent) is None and batch._why_not(run) == "a drifting light reading"
    assert not same(_rows(run), _rows(base))


def test_a_drifting_walker_light_takes_the_layered_loop():
    from brickrl.sim.light_drift import LightDrift

    run = _run("walker")
    run.task.world.light_drift = LightDrift(sigma=0.3, tau_ms=2300)
    assert fused_loop(run.view, run.agent) is None and batch_walker.why_not(run) == "a drifting light reading"
