"""The linear action-value approximator of Vamplew (Section 3): one weight vector and
one bias per action, over any fixed-length feature vector.

Q(x, a) = w_a . x + b_a. The bias is stored as the last weight of each action, so a
gradient step on action ``a`` adds ``amount * x`` to ``w_a`` and ``amount`` to ``b_a``.
"""

from . import checks
from .serialize import expect, header, register

__all__ = ["LinearApproximator"]


class LinearApproximator:
    """Linear Q(x, a) with a bias per action.

    Args:
        n_features: length of every feature vector.
        n_actions: number of actions.
        init_scale: weights start uniform in [-init_scale, init_scale] ("small random
            weights", Vamplew Section 3.1); 0 starts them at zero.
        rng: generator for the initial weights (needed when ``init_scale`` > 0).
    """

    VERSION = 1

    def __init__(self, n_features, n_actions, init_scale=0.0, rng=None):
        n_features = checks.count("n_features", n_features)
        n_actions = checks.count("n_actions", n_actions)
        checks.number("init_scale", init_scale)
        if init_scale < 0:
            raise ValueError("init_scale must be >= 0, got {!r}".format(init_scale))
        if init_scale and rng is None:
            raise ValueError("init_scale > 0 needs an rng for the initial weights")
        self.n_features = n_features
        self.n_actions = n_actions
        self.weights = [
            [(2 * rng.random() - 1) * init_scale if init_scale else 0.0 for _ in range(n_features + 1)]
            for _ in range(n_actions)
        ]

    def value(self, features, action):
        """Q(features, action)."""
        w = self.weights[action]
        total = w[-1]
        for i in range(self.n_features):
            total += w[i] * features[i]
        return total

    def values(self, features):
        """Q(features, a) for every action, as a list (one loop, no call per action)."""
        out = []
        n = self.n_features
        for w in self.weights:
            total = w[-1]
            for i in range(n):
                total += w[i] * features[i]
            out.append(total)
        return out

    def step(self, features, action, amount):
        """Move Q(features, action) along its gradient: w_a += amount * x, b_a += amount."""
        w = self.weights[action]
        for i in range(self.n_features):
            w[i] += amount * features[i]
        w[-1] += amount

    def nbytes(self):
        """Packed size: one float32 per weight and bias."""
        return 4 * self.n_actions * (self.n_features + 1)

    # How a store keeps the approximator (``core.store``): one float32 column per action.
    PACKED = ("weights",)

    def codes(self):
        return "f" * self.n_actions

    def layout(self):
        return {"type": "LinearApproximator", "n_features": self.n_features, "n_actions": self.n_actions}

    def columns(self):
        return list(self.weights)

    def to_dict(self):
        data = header(self, self.VERSION)
        data.update(n_features=self.n_features, n_actions=self.n_actions,
                    weights=[list(w) for w in self.weights])
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, "LinearApproximator", cls.VERSION, "n_features", "n_actions", "weights")
        approx = cls(data["n_features"], data["n_actions"])
        checks.length("weights", data["weights"], approx.n_actions)
        for w in data["weights"]:
            checks.length("weights[a]", w, approx.n_features + 1)
        approx.weights = [[float(v) for v in w] for w in data["weights"]]
        return approx


register(LinearApproximator)
