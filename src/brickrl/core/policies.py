"""Action-selection policies.

A policy is configuration, not state: ``epsilon_at(episode)`` gives its exploration
rate for a training episode and ``select`` picks an action from one state's action
values. The agent keeps the episode counter, so a saved agent resumes its schedule.
Ties between equal values are broken at random, so an untrained agent does not march
in the direction of action 0.
"""

from . import checks
from .serialize import expect, header, register

__all__ = ["Greedy", "EpsilonGreedy", "UntriedFirst"]


def greedy(values, rng):
    """The index of the largest value, ties broken uniformly at random."""
    best = values[0]
    ties = [0]
    for a in range(1, len(values)):
        v = values[a]
        if v > best:
            best = v
            ties = [a]
        elif v == best:
            ties.append(a)
    return ties[0] if len(ties) == 1 else rng.choice(ties)


class EpsilonGreedy:
    """Greedy with probability 1 - epsilon, a uniformly random action otherwise.

    Args:
        epsilon: exploration rate in the first training episode (Vamplew used 0.05).
        decay: factor applied per training episode, in [0, 1]; 1 keeps epsilon fixed.
        minimum: the rate never decays below this.
    """

    VERSION = 1

    def __init__(self, epsilon=0.05, decay=1.0, minimum=0.0):
        checks.unit_interval("epsilon", epsilon)
        checks.unit_interval("decay", decay)
        checks.unit_interval("minimum", minimum)
        self.epsilon = epsilon
        self.decay = decay
        self.minimum = minimum

    def epsilon_at(self, episode):
        """The exploration rate of training episode ``episode`` (0-based)."""
        return max(self.minimum, self.epsilon * self.decay ** episode)

    def select(self, values, epsilon, rng):
        """An action for one state, given its action values."""
        if epsilon and rng.random() < epsilon:
            return rng.randrange(len(values))
        return greedy(values, rng)

    def to_dict(self):
        data = header(self, self.VERSION)
        data.update(epsilon=self.epsilon, decay=self.decay, minimum=self.minimum)
        return data

    @classmethod
    def from_dict(cls, data):
        expect(data, cls.__name__, cls.VERSION, "epsilon", "decay", "minimum")
        return cls(data["epsilon"], data["decay"], data["minimum"])


class Greedy(EpsilonGreedy):
    """Always the best-valued action (the papers' test episodes)."""

    def __init__(self):
        EpsilonGreedy.__init__(self, 0.0)

    @classmethod
    def from_dict(cls, data):
        expect(data, "Greedy", cls.VERSION)
        return cls()


class UntriedFirst(EpsilonGreedy):
    """SOQ's exploration (Xu, Wu, Zhao, Section II.A, used by both of their agents): on
    an exploring step, an action not yet tried in this state, else a random one;
    otherwise the best action (``select_best`` for SOQ's table, ``select_row`` for a
    dense ``QTable`` with a tried mask); ``select``, on bare values, is epsilon-greedy.
    """

    def select_row(self, table, state, epsilon, rng):
        """An action for ``state`` from a ``QTable`` that tracks tried actions: greedy
        over its row, or on an exploring step an untried action, else a random one."""
        if not (epsilon and rng.random() < epsilon):
            return greedy(table.row(state), rng)
        untried = table.untried(state)
        if 0 < len(untried) < table.n_actions:
            return rng.choice(untried)
        # None tried (or no mask) or all tried: uniform, drawn as EpsilonGreedy draws it.
        return rng.randrange(table.n_actions)

    def select_best(self, table, state, epsilon, rng):
        """An action for ``state`` from a ``BestActionTable``; the tried mask is only
        read on an exploring step, or when the state has no best action yet."""
        best = table.best_action(state)
        if best is not None and not (epsilon and rng.random() < epsilon):
            return best
        untried = table.untried(state)
        return rng.choice(untried) if untried else rng.randrange(table.n_actions)


register(Greedy, EpsilonGreedy, UntriedFirst)
