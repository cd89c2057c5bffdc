"""Comparing what two engines left behind, bit for bit."""

import math


def same(a, b):
    """Equal and of the same types, through dicts, lists and tuples; NaN equals NaN
    (``float("nan") != itself``)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b and type(a) is type(b)
