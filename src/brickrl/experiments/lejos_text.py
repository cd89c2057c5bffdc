"""A Q table written as text, as a leJOS (Java) program writes it, and its size.

The SOQ paper's robot wrote 20 KB a minute and took about 8 minutes to refresh its
dense Q table and about 1 for SOQ's best-action table: about 160 KB and 20 KB, some
20 bytes per value for ~1000 states x 8 actions, so text, not float32. The model here:
one line per state, values by Java's ``Double.toString`` separated by spaces (SOQ: the
action, then its value), from tables kept in doubles as a Java program keeps them.
``java_double`` reproduces ``Double.toString`` (shortest round-trip digits; plain
notation for 1e-3 <= |d| < 1e7, else ``d.dddE-n``); its sizes match OpenJDK 17 and 25
on learned beacon tables byte for byte.
"""

import random
from decimal import Decimal

from brickrl.core import Random, run_episode

LEJOS_BYTES_PER_MINUTE = 20 * 1024
"""The SOQ paper: about 1 minute to write a 20 KB file."""
BASELINES = (("q-learning", "full", 8), ("soq", "best-action", 1))
"""(agent, the store strategy it stands for, the paper's minutes per refresh)."""


def java_double(d):
    """``Double.toString(d)`` of Java."""
    if d != d:
        return "NaN"
    if d in (float("inf"), float("-inf")):
        return "Infinity" if d > 0 else "-Infinity"
    if d == 0:
        return "-0.0" if str(d).startswith("-") else "0.0"
    sign, digits, exponent = Decimal(repr(d)).as_tuple()
    point = exponent + len(digits) - 1  # the exponent of scientific notation
    digits = "".join(map(str, digits)).rstrip("0") or "0"
    minus = "-" if sign else ""
    if 1e-3 <= abs(d) < 1e7:
        if point >= 0:
            whole = digits[:point + 1].ljust(point + 1, "0")
            return minus + whole + "." + (digits[point + 1:] or "0")
        return minus + "0." + "0" * (-point - 1) + digits
    return minus + digits[0] + "." + (digits[1:] or "0") + "E" + str(point)


def text_bytes(table):
    """Bytes of ``table`` (a ``QTable`` or ``BestActionTable``) written as leJOS text."""
    if hasattr(table, "actions"):  # best-action: "action value\n" per state
        return sum(len(str(a)) + len(java_double(v)) + 2 for a, v in zip(table.actions, table.values))
    return sum(len(java_double(v)) + 1 for v in table.values)


def learned_fraction(table):
    """The fraction of the table's values that learning has changed (the rest print as
    short initial values, so a young table's text is smaller than a trained one's)."""
    return sum(1 for v in table.values if v != table.initial) / float(len(table.values))


def refresh_minutes(nbytes):
    """Minutes leJOS takes to write ``nbytes`` at the paper's 20 KB a minute."""
    return nbytes / float(LEJOS_BYTES_PER_MINUTE)


def text_refresh(make_agent, task, episodes, seed, max_steps):
    """The paper's two baselines trained as its program kept them, in doubles (brickrl's
    store rounds a table to float32 when it saves, and a rounded double prints longer),
    seeded as ``storage._run``; per baseline the text size after the last episode.

    Returns:
        [{"agent", "strategy", "bytes", "minutes", "learned", "paper_minutes"}].
    """
    out = []
    for name, strategy, paper in BASELINES:
        if hasattr(task, "world"):
            task.world.rng = random.Random(seed)
        starts = Random(seed + 1)
        agent = make_agent(name, Random(seed))
        for _ in range(episodes):
            run_episode(task, agent, starts, max_steps)
        nbytes = text_bytes(agent.table)
        out.append({"agent": name, "strategy": strategy, "bytes": nbytes, "minutes": refresh_minutes(nbytes),
                    "learned": learned_fraction(agent.table), "paper_minutes": paper})
    return out
