"""Two tiny tasks for tests, benchmarks and first experiments; no robot needed.

``Chain``: a corridor of ``n`` cells, start at the left end, goal at the right end;
action 0 steps left, 1 steps right. ``Grid``: a walled ``width`` x ``height`` floor
with interior walls, start at the bottom-left, goal at the top-right; actions are
north, east, south, west. Both pay -1 per step, so the optimal greedy policy is the
shortest path, and ``shortest_path()`` gives its length to compare against.

``features(state)`` gives each a feature vector for linear agents: a one-hot code,
with which a linear approximator is exactly a table.
"""

from . import checks

__all__ = ["Chain", "Grid"]


class _Task:
    def reseed(self, seed):
        """Nothing to reseed: the toy tasks have no noise (their start comes from ``reset``'s rng)."""

    def features(self, state):
        x = [0.0] * self.n_states
        x[state] = 1.0
        return x


class Chain(_Task):
    """A corridor of ``n`` cells (n >= 2)."""

    n_actions = 2

    def __init__(self, n=8):
        self.n_states = checks.count("n", n, minimum=2)
        self.state = 0

    def reset(self, rng):
        self.state = 0
        return self.state

    def step(self, action):
        checks.index("action", action, 2)
        self.state = max(0, min(self.n_states - 1, self.state + (1 if action else -1)))
        return self.state, -1.0, self.state == self.n_states - 1

    def shortest_path(self):
        return self.n_states - 1


MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0))


class Grid(_Task):
    """A ``width`` x ``height`` floor; ``walls`` is a list of blocked (x, y) cells.

    The default walls force a detour, so a policy that only heads for the goal's
    corner is not optimal.
    """

    n_actions = 4

    def __init__(self, width=5, height=4, walls=((1, 0), (1, 1), (3, 2), (3, 3))):
        width = checks.count("width", width, minimum=2)
        height = checks.count("height", height, minimum=2)
        self.width = width
        self.height = height
        self.walls = set(tuple(w) for w in walls)
        self.n_states = width * height
        self.goal = (width - 1, height - 1)
        if (0, 0) in self.walls or self.goal in self.walls:
            raise ValueError("walls must leave the start (0, 0) and the goal {} free".format(self.goal))
        self.pos = (0, 0)

    def reset(self, rng):
        self.pos = (0, 0)
        return 0

    def step(self, action):
        checks.index("action", action, 4)
        dx, dy = MOVES[action]
        x, y = self.pos[0] + dx, self.pos[1] + dy
        if 0 <= x < self.width and 0 <= y < self.height and (x, y) not in self.walls:
            self.pos = (x, y)
        return self.pos[1] * self.width + self.pos[0], -1.0, self.pos == self.goal

    def shortest_path(self):
        """Steps on the shortest path from start to goal (breadth-first search)."""
        frontier = [(0, 0)]
        seen = {(0, 0): 0}
        while frontier:
            nxt = []
            for x, y in frontier:
                for dx, dy in MOVES:
                    p = (x + dx, y + dy)
                    if (0 <= p[0] < self.width and 0 <= p[1] < self.height
                            and p not in self.walls and p not in seen):
                        seen[p] = seen[(x, y)] + 1
                        nxt.append(p)
            frontier = nxt
        if self.goal not in seen:
            raise ValueError("the walls cut the start off from the goal")
        return seen[self.goal]
