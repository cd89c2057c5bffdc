"""A tracked or wheeled robot's motion over one sub-step: the one copy of its formulas.

``World.advance`` moves the robot by these functions, and the fast engines call them
(``experiments.engines.fused``: ``mover``, the same function with the robot's constants
bound once) or vectorise them (``experiments.engines.batch_*``) and are checked against
them. Each side travels ``sl`` and ``sr`` mm; the heading turns by the travel
difference over the axle, less what skidding takes (``turn_efficiency``, or with
``radius_skid`` a loss that grows as the turn tightens, see ``world.World``), and the
centre moves along the exact arc: the chord of the turn, at the mean heading.
"""

import math
from math import cos, sin

STRAIGHT = 1e-9
"""Below this turn (radians) a sub-step is taken as straight (the chord's formula
divides by the turn)."""
_PI, _TWO_PI = math.pi, 2 * math.pi


def drive(x, y, th, sl, sr, n_sub, slip, rand, axle_mm, turn_efficiency, radius_skid):
    """The pose (x, y, th) after ``n_sub`` sub-steps of sides' travel ``sl``, ``sr`` (mm)
    each: each side first loses a fraction ``slip * rand()`` of its travel (left, then
    right; none when ``slip`` is 0), then the heading turns by the travel difference
    over the axle less the skid, and the centre moves along the exact arc (its chord,
    at the mean heading). The heading is not wrapped (``wrapped``). ``mover``'s function."""
    return mover(n_sub, slip, rand, axle_mm, turn_efficiency, radius_skid)(x, y, th, sl, sr)


def mover(n_sub, slip, rand, axle_mm, turn_efficiency, radius_skid):
    """``drive`` for one robot, with its constants bound once: a function (x, y, th, sl,
    sr), for loops that move every step."""
    subs = range(n_sub)

    def move(x, y, th, sl, sr):
        for _ in subs:
            if slip:
                a = sl * (1.0 - slip * rand())
                b = sr * (1.0 - slip * rand())
            else:
                a, b = sl, sr
            dth, chord, half = turn(a, b, axle_mm, turn_efficiency, radius_skid)
            x, y, th = along(x, y, th, dth, chord, half)
        return x, y, th

    return move


def turn(a, b, axle_mm, turn_efficiency, radius_skid):
    """A sub-step's turn of sides travelling ``a`` and ``b`` mm: (dth, chord, half), the
    heading's change, the centre's travel (the chord) and half the turn (0.0 for a
    straight move, whose chord is the mean travel)."""
    if radius_skid and b != a:
        loss = (1.0 - turn_efficiency) * abs(b - a) / (abs(b - a) + abs(a + b))
        dth = (b - a) / axle_mm * (1.0 - loss)
    else:
        dth = (b - a) / axle_mm * turn_efficiency
    if -STRAIGHT < dth < STRAIGHT:  # abs(dth) < STRAIGHT, without the call
        chord, half = (a + b) / 2.0, 0.0
    else:
        # The chord 2 ds / dth sin(dth / 2), with 2 ds as a + b: halving and doubling are
        # exact for any travel above 2**-1021 mm, so the same float.
        half = dth / 2.0
        chord = (a + b) / dth * sin(half)
    return dth, chord, half


def along(x, y, th, dth, chord, half):
    """The pose (x, y, th) after a ``turn``: the chord at the mean heading, ``half`` + th
    (th itself, to the float, for a straight move)."""
    mean = half + th
    x += chord * cos(mean)
    y += chord * sin(mean)
    return x, y, th + dth


def wrapped(th):
    """A heading in radians, into -pi..pi."""
    return (th + _PI) % _TWO_PI - _PI
