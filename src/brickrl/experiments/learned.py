"""What a run's agent learned, as a grid a student can read: the best action per state.

``policy_grid(run)`` (of a run from ``trainer.load_trained``) lays the line follower's two
light readings out as rows (left) and columns (right): for a tabular agent each cell
is one state of its table and holds the stored best action (None if never updated);
for a linear agent the cells sample the readings and hold its greedy action there.
"""

from . import registry

LINEAR_CELLS = 11
"""Cells per side when sampling a linear agent's greedy policy."""


def _best(table, state):
    if hasattr(table, "best_action"):
        return table.best_action(state)
    row = table.row(state)
    return None if max(row) == min(row) else row.index(max(row))


def policy_grid(run):
    """{"title", "cells" (rows of action or None), "n"} for an agent of a task whose spec
    has ``policy_grid`` (two readings in -0.5..0.5), or None otherwise."""
    config = run.config
    if not run.spec.policy_grid or config.agent == registry.HEURISTIC:
        return None
    tabular = config.agent in registry.TABULAR
    n = run.options["bins"] if tabular else LINEAR_CELLS
    centre = [-0.5 + (i + 0.5) / n for i in range(n)]
    agent = run.agent
    agent.greedy = True
    cells = []
    for left in centre:
        row = []
        for right in centre:
            obs = run.view.encode([left, right])
            row.append(_best(agent.table, obs) if tabular else agent.act(obs))
        cells.append(row)
    title = ("learned table at the end of the run: best action per state" if tabular
             else "greedy action of the linear agent at the end of the run, sampled over the readings")
    return {"title": title, "cells": cells, "n": n}


def cell_of(obs, n):
    """(row, col) of the grid cell of a line-follow observation [left, right]."""
    return [min(n - 1, max(0, int((v + 0.5) * n))) for v in obs]
