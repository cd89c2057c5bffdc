"""How each core table kind is laid out in a store: its shape and its columns.

A column is one live sequence of the table, stored packed: ``"f"`` for float32 values
(a list of floats) and ``"B"`` for bytes (a bytearray). These are the sizes ``nbytes()``
counts on each table: one float32 per Q entry or weight; per state of a best-action
table a float32 value, a one-byte action and the tried mask (SOQ paper, Section II.B).
The shape is what must match for a store to be reopened with a table.
"""

from .linear import LinearApproximator
from .tables import BestActionTable, QTable

__all__ = ["shape", "columns", "codes", "ARRAY_FIELDS"]

ARRAY_FIELDS = ("values", "actions", "tried", "weights")
"""The fields of a table's dict that a store keeps packed, not in JSON."""


def shape(table):
    """The fields that fix the table's layout, as a JSON-ready dict."""
    if isinstance(table, QTable):
        return {"type": "QTable", "n_states": table.n_states, "n_actions": table.n_actions}
    if isinstance(table, BestActionTable):
        return {"type": "BestActionTable", "n_states": table.n_states, "n_actions": table.n_actions,
                "track_tried": table.track_tried}
    if isinstance(table, LinearApproximator):
        return {"type": "LinearApproximator", "n_features": table.n_features,
                "n_actions": table.n_actions}
    raise ValueError("the store cannot keep a {}".format(type(table).__name__))


def columns(table):
    """The table's live sequences, in store order (changing them changes the table)."""
    if isinstance(table, QTable):
        return [table.values]
    if isinstance(table, BestActionTable):
        return [table.values, table.actions, table.tried]
    if isinstance(table, LinearApproximator):
        return list(table.weights)
    raise ValueError("the store cannot keep a {}".format(type(table).__name__))


def codes(table):
    """The packing code of each column: "f" (float32) or "B" (byte)."""
    if isinstance(table, BestActionTable):
        return "fBB"
    return "f" * len(columns(table))
