"""Simplified online Q-learning (Xu, Wu and Zhao, Section II.B), as DESIGN.md fixes it.

The table keeps, per state, only the best action found and its value (and a bitmask
of tried actions), about 8 times less than |A| values. With target
t = r + gamma * value(s') (0 after a terminal s'):

- the stored best action takes the usual Q-learning step, v += alpha * (t - v);
- any other action has no stored estimate: it starts from ``initial``, takes one step
  toward the same target, and replaces the stored best if the result is larger;
- a state with no best action yet stores the first action updated in it (our reading:
  otherwise, with step costs below ``initial``, a state could never get one).

Acting: the stored best action, or on an exploring step (probability epsilon) an
action not yet tried in the state, else a random one (``policies.UntriedFirst``).

Variants, as parameters rather than forks:
    explore="random": explore uniformly and keep no tried mask (1 byte less per state).
    challenger="target": a challenger's estimate is the full target, not one step.
"""

from . import checks
from .agent import TabularAgent, moved, td_target
from .policies import UntriedFirst
from .serialize import register
from .tables import NO_ACTION, BestActionTable, mark_tried

__all__ = ["SOQ"]

EXPLORE = ("untried", "random")
CHALLENGER = ("one-step", "target")


def update_best(table, state, action, target, alpha, one_step):
    """SOQ's update of ``table`` (a ``BestActionTable``) by an update of ``action`` in
    ``state`` toward ``target``: the action is marked tried; the stored best takes a
    step ``alpha``; another action's estimate (one step from ``initial``, or with
    ``one_step`` False the target) becomes the best if the state has none or it is larger."""
    mark_tried(table, state, action)
    best, values = table.actions[state], table.values
    if action == best:
        values[state] = moved(values[state], alpha, target)
    else:
        estimate = moved(table.initial, alpha, target) if one_step else target
        if best == NO_ACTION or estimate > values[state]:
            table.actions[state] = action
            values[state] = estimate


class SOQ(TabularAgent):
    """SOQ over a ``BestActionTable``.

    Args:
        n_states, n_actions: sizes of the discrete state and action sets.
        alpha, gamma, rng: see ``core.agent.Agent``.
        epsilon: exploration rate, or an ``UntriedFirst`` policy.
        initial: the value an untried action's estimate starts from.
        explore: ``"untried"`` (the paper) or ``"random"``.
        challenger: ``"one-step"`` (the paper, as we read it) or ``"target"``.
        table: an existing ``BestActionTable`` to continue from.
    """

    default_policy = UntriedFirst
    needs_next_action = False

    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.9, epsilon=0.05,
                 rng=None, initial=0.0, explore="untried", challenger="one-step", table=None):
        checks.choice("explore", explore, EXPLORE)
        checks.choice("challenger", challenger, CHALLENGER)
        if table is None:
            table = BestActionTable(n_states, n_actions, initial, track_tried=explore == "untried")
        TabularAgent.__init__(self, n_states, n_actions, alpha, gamma, epsilon, rng, table)
        if not hasattr(self.policy, "select_best"):
            raise ValueError("SOQ needs an UntriedFirst policy, got {}".format(type(self.policy).__name__))
        self.explore = explore
        self.challenger = challenger

    def act(self, state):
        checks.index("obs", state, self.n_states)
        return self.policy.select_best(self.table, state, 0 if self.greedy else self.epsilon, self.rng)

    def update(self, state, action, reward, next_state, next_action, terminated):
        table = self.table
        target = td_target(reward, self.gamma, 0.0 if terminated else table.value(next_state), terminated)
        update_best(table, state, action, target, self.alpha_for(state * self.n_actions + action),
                    self.challenger == "one-step")

    def params(self):
        params = TabularAgent.params(self)
        params.update(explore=self.explore, challenger=self.challenger)
        return params


register(SOQ)
