"""Q-learning (Watkins, 1989), as Algorithm 1 of Xu, Wu and Zhao's SOQ paper.

Q(s, a) += alpha * (r + gamma * max_a' Q(s', a') - Q(s, a)), with max over an empty
future (a terminal s') taken as 0.
"""

from .agent import TabularAgent
from .serialize import register
from .tables import QTable

__all__ = ["QLearning"]


class QLearning(TabularAgent):
    """Tabular Q-learning over a dense ``QTable``.

    Args:
        n_states, n_actions: sizes of the discrete state and action sets.
        alpha, gamma, epsilon, rng: see ``core.agent.Agent``.
        initial: the value every entry of a new table starts from.
        table: an existing ``QTable`` to continue from (e.g. pretrained in simulation).
    """

    needs_next_action = False

    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.9, epsilon=0.05,
                 rng=None, initial=0.0, table=None):
        if table is None:
            table = QTable(n_states, n_actions, initial)
        TabularAgent.__init__(self, n_states, n_actions, alpha, gamma, epsilon, rng, table)

    def _values(self, state):
        return self.table.row(state)

    def _update(self, state, action, reward, next_state, next_action, terminated):
        target = reward
        if not terminated:
            target += self.gamma * self.table.best_value(next_state)
        q = self.table.get(state, action)
        alpha = self._alpha(state * self.n_actions + action)
        self.table.set(state, action, q + alpha * (target - q))


register(QLearning)
