"""Whether a learned line follower reverses by alternating turns (Vamplew, Section 5.2).

Under the ``on-track`` reward Vamplew's learner "discovered that alternating turning left
and right allowed the robot to reverse slowly in a straight line". ``greedy_steps``
plays a trained agent's greedy policy for one episode on the scalar simulator, and
``reverses`` says whether that episode is this behaviour, from the truth the robot
cannot sense: the robot ended behind its start, it kept facing along the line (it did
not turn around, the other hack), and it chose a turn on most steps, switching between
them often.
"""

import dataclasses

from brickrl.core.tasks.line_follow import LEFT, RIGHT
from ..report.exploits import FACING, alignment
from ..runs.run import Run

BEHIND_MM = 50.0
"""Reversed: the episode ends at least this far behind its start along the line."""
TURNS = 0.8
"""Alternating turns: at least this share of steps is a turn..."""
SWITCHES = 0.4
"""...and at least this share of steps changes action."""
FACING_SHARE = 0.9
"""Not turned around: on this share of the steps on which the heading along the line is
clear, the robot faces forward along it."""


def greedy_steps(config, agent, world=None, episode=None):
    """One greedy episode of ``agent`` (trained under ``config``, a line-follow
    ``RunConfig``) as the reward lab reads episodes: dicts of ``action``, ``reward``,
    ``progress``, ``x``, ``y``, ``theta``; and the run's track. ``world``: attributes
    of the world set before the episode, e.g. another ``light_drift`` or ``light_noise``
    than its robot's. ``episode`` numbers the test
    (its generator), by default the one after the last training episode."""
    run = Run(dataclasses.replace(config, engine="scalar"))
    for name, value in (world or {}).items():
        setattr(run.task.world, name, value)
    run.agent = run.engine.agent = agent
    _, trace = run.engine.play(config.episodes if episode is None else episode, "test", record=True)
    steps = [dict(info, action=action, reward=reward) for _obs, action, reward, info in trace]
    return steps, run.task.track


def reverses(steps, track):
    """Whether the episode's ``steps`` back down the line by alternating turns."""
    acted = steps[1:]
    if not acted or steps[-1]["progress"] * track.length > -BEHIND_MM:
        return False
    turns = sum(1 for s in acted if s["action"] in (LEFT, RIGHT))
    switches = sum(1 for a, b in zip(steps[1:], steps[2:]) if a["action"] != b["action"])
    signs = [a for a in (alignment(s, track) for s in acted) if a is not None and abs(a) >= FACING]
    forward = sum(1 for a in signs if a > 0)
    return (turns >= TURNS * len(acted) and switches >= SWITCHES * len(acted)
            and bool(signs) and forward >= FACING_SHARE * len(signs))
