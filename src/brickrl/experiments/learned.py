"""What a run's agent learned, as a grid a student can read: the best action per state.

``load_agent(run_dir)`` rebuilds the run's agent as ``trainer.Run`` does and loads
what it learned from its store. ``policy_grid(run)`` lays the line follower's two
light readings out as rows (left) and columns (right): for a tabular agent each cell
is one state of its table and holds the stored best action (None if never updated);
for a linear agent the cells sample the readings and hold its greedy action there.
"""

import os

from brickrl.core.store import Store

from . import registry
from .trainer import Run, load_run

LINEAR_CELLS = 11
"""Cells per side when sampling a linear agent's greedy policy."""


def load_agent(run_dir):
    """The run (``trainer.Run``) with its agent loaded from the run's store."""
    config, _, _ = load_run(run_dir)
    run = Run(config)
    if config.agent != registry.HEURISTIC:
        path = os.path.join(run_dir, "agent.store")
        if not os.path.exists(path) and not os.path.exists(path + ".1"):
            raise ValueError("{} has no learned agent (agent.store is missing)".format(run_dir))
        Store(path, run.agent, run.rng, strategy=config.store).open()
    return run


def _best(table, state):
    if hasattr(table, "best_action"):
        return table.best_action(state)
    row = table.row(state)
    return None if max(row) == min(row) else row.index(max(row))


def policy_grid(run):
    """{"title", "cells" (rows of action or None), "n"} for a line-follow agent, or None otherwise."""
    config = run.config
    if config.task != "line-follow" or config.agent == registry.HEURISTIC:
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
