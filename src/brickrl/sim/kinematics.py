"""A tracked or wheeled robot's motion over one sub-step: the one copy of its formulas.

``World.advance`` moves the robot by these functions, and the fast engines call them
(``experiments.engines.fused``) or vectorise them (``experiments.engines.batch_*``) and
are checked against them. Each side travels ``sl`` and ``sr`` mm; the heading turns by
the travel difference over the axle, less what skidding takes (``turn_efficiency``, or
with ``radius_skid`` a loss that grows as the turn tightens, see ``world.World``), and
the centre moves along the exact arc: the chord of the turn, at the mean heading.

A sub-step is ``arc`` (the turn, from the travels alone) then ``along`` (the pose it
moves): a loop without slip, whose travels are fixed per action, takes each action's
``arc`` once per run.
"""

import math
from math import cos, sin

STRAIGHT = 1e-9
"""Below this turn (radians) a sub-step is taken as straight (the chord's formula
divides by the turn)."""


def arc(sl, sr, axle_mm, turn_efficiency, radius_skid):
    """The turn of sides' travels ``sl``, ``sr`` (mm): (dth, half, chord), the heading's
    change, the mean heading's offset from the start and the distance the centre moves
    along it (for a straight sub-step, half 0.0 and the mean travel)."""
    if radius_skid and sr != sl:
        loss = (1.0 - turn_efficiency) * abs(sr - sl) / (abs(sr - sl) + abs(sl + sr))
        dth = (sr - sl) / axle_mm * (1.0 - loss)
    else:
        dth = (sr - sl) / axle_mm * turn_efficiency
    if -STRAIGHT < dth < STRAIGHT:  # abs(dth) < STRAIGHT, without the call
        return dth, 0.0, (sl + sr) / 2.0
    # The chord 2 ds / dth sin(dth / 2), with 2 ds as sl + sr: halving and doubling are
    # exact for any travel above 2**-1021 mm, so the same float.
    half = dth / 2.0
    return dth, half, (sl + sr) / dth * sin(half)


def along(x, y, th, turn):
    """The pose (x, y, th) after the sub-step ``turn`` (``arc``'s (dth, half, chord)); the
    heading is not wrapped (``wrapped``)."""
    dth, half, chord = turn
    half += th
    return x + chord * cos(half), y + chord * sin(half), th + dth


def drive(x, y, th, sl, sr, n_sub, slip, rand, axle_mm, turn_efficiency, radius_skid):
    """The pose (x, y, th) after ``n_sub`` sub-steps of sides' travel ``sl``, ``sr`` (mm)
    each: each side first loses a fraction ``slip * rand()`` of its travel (left, then
    right; none when ``slip`` is 0), then ``arc`` and ``along``. The heading is not
    wrapped (``wrapped``)."""
    if not slip:
        turn = arc(sl, sr, axle_mm, turn_efficiency, radius_skid)
        for _ in range(n_sub):
            x, y, th = along(x, y, th, turn)
        return x, y, th
    for _ in range(n_sub):
        a = sl * (1.0 - slip * rand())
        x, y, th = along(x, y, th, arc(a, sr * (1.0 - slip * rand()), axle_mm, turn_efficiency, radius_skid))
    return x, y, th


def wrapped(th):
    """A heading in radians, into -pi..pi."""
    return (th + math.pi) % (2 * math.pi) - math.pi

