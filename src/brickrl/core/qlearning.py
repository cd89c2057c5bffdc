"""Q-learning (Watkins, 1989), as Algorithm 1 of Xu, Wu and Zhao's SOQ paper.

Q(s, a) += alpha * (r + gamma * max_a' Q(s', a') - Q(s, a)), with max over an empty
future (a terminal s') taken as 0.

Exploration, as a parameter: ``explore="random"`` (the default) explores uniformly;
``explore="untried"`` is the rule the SOQ paper writes into its Q-learning section
(II.A): on an exploring step, an action not yet tried in the state. It keeps a tried
mask in the table (1 byte per state for up to 8 actions) and acts through
``policies.UntriedFirst``, so the comparison with SOQ differs in the table only.
"""

from . import checks
from .agent import TabularAgent, moved, td_target
from .policies import UntriedFirst, greedy
from .serialize import register
from .tables import QTable

__all__ = ["QLearning"]

EXPLORE = ("random", "untried")


class QLearning(TabularAgent):
    """Tabular Q-learning over a dense ``QTable``.

    Args:
        n_states, n_actions: sizes of the discrete state and action sets.
        alpha, gamma, epsilon, rng: see ``core.agent.Agent``; with ``explore="untried"``
            a number for epsilon becomes an ``UntriedFirst`` policy.
        initial: the value every entry of a new table starts from.
        explore: ``"random"`` (uniform) or ``"untried"`` (the SOQ paper, II.A).
        table: an existing ``QTable`` to continue from (e.g. pretrained in simulation);
            with ``explore="untried"`` it must track tried actions.
    """

    needs_next_action = False

    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.9, epsilon=0.05,
                 rng=None, initial=0.0, explore="random", table=None):
        checks.choice("explore", explore, EXPLORE)
        untried = explore == "untried"
        if table is None:
            table = QTable(n_states, n_actions, initial, track_tried=untried)
        elif untried and not table.track_tried:
            raise ValueError("explore='untried' needs a QTable with track_tried")
        if untried and isinstance(epsilon, (int, float)) and not isinstance(epsilon, bool):
            epsilon = UntriedFirst(epsilon)
        TabularAgent.__init__(self, n_states, n_actions, alpha, gamma, epsilon, rng, table)
        if untried and not hasattr(self.policy, "select_row"):
            raise ValueError("explore='untried' needs an UntriedFirst policy, got {}".format(
                type(self.policy).__name__))
        self.explore = explore

    def act(self, state):
        if not hasattr(self.policy, "select_row"):
            return TabularAgent.act(self, state)
        checks.index("obs", state, self.n_states)
        if self.greedy:
            return greedy(self.table.row(state), self.rng)
        return self.policy.select_row(self.table, state, self.epsilon, self.rng)

    def _values(self, state):
        return self.table.row(state)

    def update(self, state, action, reward, next_state, next_action, terminated):
        self.table.mark_tried(state, action)
        best_next = 0.0 if terminated else self.table.best_value(next_state)
        target = td_target(reward, self.gamma, best_next, terminated)
        alpha = self.alpha_for(state * self.n_actions + action)
        self.table.set(state, action, moved(self.table.get(state, action), alpha, target))

    def params(self):
        params = TabularAgent.params(self)
        if self.explore != "random":
            # Only when set, so a store saved before the option existed keeps its settings.
            params["explore"] = self.explore
        return params


register(QLearning)
