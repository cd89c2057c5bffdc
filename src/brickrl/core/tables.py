"""Tabular value stores: the dense Q table and the SOQ paper's best-action table.

Both are plain data with no update rule; agents own the rules. ``nbytes()`` is the
size of the packed form a brick would write (float32 values, one byte per action
index, one bit per action for the tried mask), which is what the SOQ paper's storage
argument is about; in memory they are Python lists.
"""

from . import checks
from .serialize import expect, header, register

__all__ = ["QTable", "BestActionTable"]

NO_ACTION = 255
"""Stored in place of an action index before a state's first update."""


def mark_tried(table, state, action):
    """``TriedMask.mark_tried`` of ``table``, a function for the update rules to call."""
    if table.track_tried:
        table.tried[state * table.mask_bytes + (action >> 3)] |= 1 << (action & 7)


class TriedMask:
    """The tried-actions bitmask of a table (one bit per action, ``mask_bytes`` per state),
    for SOQ's "explore an action not yet tried" (Section II.B); a table sets
    ``track_tried``, ``tried`` and ``mask_bytes``."""

    def mark_tried(self, state, action):
        """Record that ``action`` was taken in ``state`` (nothing without the mask)."""
        mark_tried(self, state, action)

    def is_tried(self, state, action):
        """Whether ``action`` was taken in ``state`` (always False without the mask)."""
        if not self.track_tried:
            return False
        return bool(self.tried[state * self.mask_bytes + (action >> 3)] & (1 << (action & 7)))

    def untried(self, state):
        """The actions not yet taken in ``state``, in index order."""
        return [a for a in range(self.n_actions) if not self.is_tried(state, a)]


class QTable(TriedMask):
    """One value per (state, action), |S| x |A| (SOQ paper, Fig. 1).

    Args:
        n_states: number of discrete states.
        n_actions: number of actions.
        initial: the value every entry starts from.
        track_tried: keep a tried-actions bitmask per state, as ``BestActionTable``
            does, for the untried-first exploration the SOQ paper writes into its
            Q-learning section (II.A). Off by default, and then the layout is the one
            stores had before the mask existed.
    """

    VERSION = 1

    def __init__(self, n_states, n_actions, initial=0.0, track_tried=False):
        n_states = checks.count("n_states", n_states)
        n_actions = checks.count("n_actions", n_actions)
        checks.number("initial", initial)
        self.n_states = n_states
        self.n_actions = n_actions
        self.initial = float(initial)
        self.track_tried = bool(track_tried)
        self.mask_bytes = (n_actions + 7) // 8
        self.values = [self.initial] * (n_states * n_actions)
        self.tried = bytearray(n_states * self.mask_bytes if track_tried else 0)

    def get(self, state, action):
        """Q(state, action)."""
        return self.values[state * self.n_actions + action]

    def set(self, state, action, value):
        """Set Q(state, action)."""
        self.values[state * self.n_actions + action] = value

    def row(self, state):
        """The values of every action in ``state``, as a new list."""
        start = state * self.n_actions
        return self.values[start:start + self.n_actions]

    def best_value(self, state):
        """max over actions of Q(state, action)."""
        start = state * self.n_actions
        return max(self.values[start:start + self.n_actions])

    def nbytes(self):
        """Packed size: one float32 per entry, plus the mask when it is kept."""
        return self.n_states * (4 * self.n_actions + (self.mask_bytes if self.track_tried else 0))

    # How a store keeps the table (``core.store``): the fields that fix its layout,
    # its live sequences, and their packing codes ("f" float32, "B" byte). Without the
    # mask they are those of the first QTable stores, which therefore keep loading.
    PACKED = ("values", "tried")

    def codes(self):
        return "fB" if self.track_tried else "f"

    def layout(self):
        layout = {"type": "QTable", "n_states": self.n_states, "n_actions": self.n_actions}
        if self.track_tried:
            layout["track_tried"] = True
        return layout

    def columns(self):
        return [self.values, self.tried] if self.track_tried else [self.values]

    def to_dict(self):
        data = header(self, self.VERSION)
        data.update(n_states=self.n_states, n_actions=self.n_actions,
                    initial=self.initial, values=list(self.values))
        if self.track_tried:
            data.update(track_tried=True, tried=list(self.tried))
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, "QTable", cls.VERSION, "n_states", "n_actions", "initial", "values")
        track_tried = data.get("track_tried", False)
        if track_tried not in (True, False):
            raise ValueError("track_tried must be true or false, got {!r}".format(track_tried))
        if track_tried:
            expect(data, "QTable", cls.VERSION, "tried")
        table = cls(data["n_states"], data["n_actions"], data["initial"], track_tried)
        checks.length("values", data["values"], len(table.values))
        table.values = [float(v) for v in data["values"]]
        if track_tried:
            checks.length("tried", data["tried"], len(table.tried))
            table.tried = bytearray(data["tried"])
        return table


class BestActionTable(TriedMask):
    """Per state: the best action found, its value, and which actions were tried.

    The SOQ paper's table (Xu, Wu, Zhao, Section II.B, Fig. 2): one action and one value
    per state instead of |A| values. The tried-actions bitmask (one byte for up to 8
    actions) serves the paper's "explore an action not yet explored" rule.

    Args:
        n_states: number of discrete states.
        n_actions: number of actions (at most 255, the index must fit in a byte).
        initial: the value of a state whose best action is still unknown.
        track_tried: keep the tried-actions bitmask.
    """

    VERSION = 1

    def __init__(self, n_states, n_actions, initial=0.0, track_tried=True):
        n_states = checks.count("n_states", n_states)
        n_actions = checks.count("n_actions", n_actions)
        if n_actions >= NO_ACTION:
            raise ValueError("n_actions must be below 255 for a one-byte index, got {}".format(n_actions))
        checks.number("initial", initial)
        self.n_states = n_states
        self.n_actions = n_actions
        self.initial = float(initial)
        self.track_tried = bool(track_tried)
        self.mask_bytes = (n_actions + 7) // 8
        self.actions = bytearray([NO_ACTION] * n_states)
        self.values = [self.initial] * n_states
        self.tried = bytearray(n_states * self.mask_bytes if track_tried else 0)

    def best_action(self, state):
        """The stored best action, or None before the state's first update."""
        action = self.actions[state]
        return None if action == NO_ACTION else action

    def value(self, state):
        """The stored best action's value (``initial`` if there is none yet)."""
        return self.values[state]

    def set_best(self, state, action, value):
        """Store ``action`` as the state's best, with its value."""
        self.actions[state] = action
        self.values[state] = value

    def nbytes(self):
        """Packed size: a float32 value and a one-byte action per state, plus the mask."""
        return self.n_states * (4 + 1 + (self.mask_bytes if self.track_tried else 0))

    PACKED = ("values", "actions", "tried")

    def codes(self):
        return "fBB"

    def layout(self):
        return {"type": "BestActionTable", "n_states": self.n_states, "n_actions": self.n_actions,
                "track_tried": self.track_tried}

    def columns(self):
        return [self.values, self.actions, self.tried]

    def to_dict(self):
        data = header(self, self.VERSION)
        data.update(n_states=self.n_states, n_actions=self.n_actions, initial=self.initial,
                    track_tried=self.track_tried, actions=list(self.actions),
                    values=list(self.values), tried=list(self.tried))
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, "BestActionTable", cls.VERSION, "n_states", "n_actions", "initial",
               "track_tried", "actions", "values", "tried")
        table = cls(data["n_states"], data["n_actions"], data["initial"], data["track_tried"])
        checks.length("actions", data["actions"], table.n_states)
        checks.length("values", data["values"], table.n_states)
        checks.length("tried", data["tried"], len(table.tried))
        for a in data["actions"]:
            if a != NO_ACTION:
                checks.index("action", a, table.n_actions)
        table.actions = bytearray(data["actions"])
        table.values = [float(v) for v in data["values"]]
        table.tried = bytearray(data["tried"])
        return table


register(QTable, BestActionTable)
