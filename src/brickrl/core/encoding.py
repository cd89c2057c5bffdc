"""How a task's observation reaches an agent, as a JSON-ready spec, and its encoder.

One definition for the PC and the brick: ``experiments.tasks.view`` builds its agent
input from ``encoding_spec``, and an exported brick program rebuilds the same encoder
from the spec saved beside its table, so a table learned in simulation means the same
on the robot. Kinds: ``identity`` (a discrete state), ``one-hot`` (a discrete state for
a linear agent), ``index`` (continuous readings binned into a state index), ``tiles``
(tile-coded features) and ``raw`` (the readings themselves). Every spec carries
``size``: the states or features an agent is built over.
"""

from .features import Discretizer, StateIndex, TileCoder

KINDS = ("identity", "one-hot", "index", "tiles", "raw")


def encoding_spec(options, tabular, n_states=None, n_features=None, bins=None):
    """The spec for a task with ``n_states`` discrete states or ``n_features`` readings.

    Args:
        options: the task's options (``bins`` for tabular agents on readings;
            ``features`` "raw" or "tiles", with ``tiles`` and ``tilings``, for linear ones).
        tabular: whether the agent needs a state index.
        bins: for a tabular agent on readings, the bins of each reading (1: the state
            ignores it); None: ``options["bins"]`` for each.
    """
    if n_states is not None:
        return {"kind": "identity" if tabular else "one-hot", "size": n_states}
    if tabular:
        if "bins" not in options:
            raise ValueError("this task's observation is continuous: use linear-sarsa (or the heuristic)")
        counts = [options["bins"]] * n_features if bins is None else list(bins)
        if len(counts) != n_features:
            raise ValueError("bins must give one count per reading ({}), got {!r}".format(n_features, bins))
        index = StateIndex([Discretizer(-0.5, 0.5, n) for n in counts])
        return {"kind": "index", "index": index.to_dict(), "size": index.n_states}
    features = options.get("features", "raw")
    if features == "tiles":
        coder = TileCoder([-0.5] * n_features, [0.5] * n_features, options["tiles"], options["tilings"])
        return {"kind": "tiles", "coder": coder.to_dict(), "size": coder.n_features}
    if features != "raw":
        raise ValueError("features must be 'raw' or 'tiles', got {!r}".format(features))
    return {"kind": "raw", "size": n_features}


def encoder(spec):
    """The callable obs -> agent input of a spec ``{"kind": ..., ...}``."""
    kind = spec.get("kind")
    if kind == "identity":
        return lambda s: s
    if kind == "raw":
        return list
    if kind == "index":
        return StateIndex.from_dict(spec["index"]).index
    if kind == "tiles":
        return TileCoder.from_dict(spec["coder"]).features
    if kind == "one-hot":
        n = spec["size"]

        def one_hot(s):
            x = [0.0] * n
            x[s] = 1.0
            return x

        return one_hot
    raise ValueError("encoding kind must be one of {}, got {!r}".format(", ".join(KINDS), kind))
