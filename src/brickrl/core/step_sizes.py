"""Step sizes (alpha) as callables of the number of updates made so far.

An agent calls ``step(n)`` with n = 1 for the first update of an entry (a state-action
pair for tables, the whole approximator for linear agents). ``counts`` says whether the
agent must keep visit counts for it; a constant step size costs no memory.
"""

from . import checks
from .serialize import expect, header, register

__all__ = ["Constant", "InverseVisits", "Decaying"]


class Constant:
    """alpha(n) = alpha (Vamplew used 0.1)."""

    VERSION = 1
    counts = False

    def __init__(self, alpha=0.1):
        self.alpha = checks.step_size("alpha", alpha)

    def __call__(self, n):
        return self.alpha

    def to_dict(self):
        data = header(self, self.VERSION)
        data["alpha"] = self.alpha
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, "Constant", cls.VERSION, "alpha")
        return cls(data["alpha"])


class InverseVisits:
    """alpha(n) = 1 / n: the sample mean of the targets; exact for deterministic tasks."""

    VERSION = 1
    counts = True

    def __call__(self, n):
        return 1.0 / n

    def to_dict(self):
        return header(self, self.VERSION)

    @classmethod
    def from_dict(cls, data):
        expect(data, "InverseVisits", cls.VERSION)
        return cls()


class Decaying:
    """alpha(n) = max(minimum, alpha / (1 + rate * (n - 1))).

    Args:
        alpha: the first step size, in (0, 1].
        rate: how fast it falls; 0 keeps it constant.
        minimum: floor, in [0, alpha].
    """

    VERSION = 1
    counts = True

    def __init__(self, alpha=0.5, rate=0.01, minimum=0.01):
        self.alpha = checks.step_size("alpha", alpha)
        checks.number("rate", rate)
        if rate < 0:
            raise ValueError("rate must be >= 0, got {!r}".format(rate))
        checks.unit_interval("minimum", minimum)
        if minimum > alpha:
            raise ValueError("minimum must be at most alpha ({!r}), got {!r}".format(alpha, minimum))
        self.rate = rate
        self.minimum = minimum

    def __call__(self, n):
        return max(self.minimum, self.alpha / (1.0 + self.rate * (n - 1)))

    def to_dict(self):
        data = header(self, self.VERSION)
        data.update(alpha=self.alpha, rate=self.rate, minimum=self.minimum)
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, "Decaying", cls.VERSION, "alpha", "rate", "minimum")
        return cls(data["alpha"], data["rate"], data["minimum"])


def as_step_size(alpha):
    """A float becomes ``Constant(alpha)``; a step-size object passes through."""
    if callable(alpha):
        return alpha
    return Constant(alpha)


register(Constant, InverseVisits, Decaying)
