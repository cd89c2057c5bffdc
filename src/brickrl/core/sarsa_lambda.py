"""Sarsa(lambda) with eligibility traces, tabular (Sutton and Barto, 2018, Section
12.7; replacing traces: Singh and Sutton, 1996). Vamplew's Section 6 names TD(lambda)
as the next step beyond the TD(0) the RCX ran.

delta = r + gamma * Q(s', a') - Q(s, a); the trace of (s, a) is set to 1 (replacing)
or raised by 1 (accumulating); every traced entry moves by alpha * delta * e, and then
all traces decay by gamma * lambda. Traces are kept sparse, in a dict, and dropped
below ``cutoff``, so memory follows the recent path rather than the table's size.
"""

from . import checks
from .agent import TabularAgent, td_target
from .serialize import register
from .tables import QTable

__all__ = ["SarsaLambda"]

TRACES = ("replacing", "accumulating")


class SarsaLambda(TabularAgent):
    """Tabular Sarsa(lambda).

    Args:
        n_states, n_actions: sizes of the discrete state and action sets.
        alpha, gamma, epsilon, rng: see ``core.agent.Agent``; with a visit-counting step
            size, every traced entry moves by the step size of the pair just visited.
        lam: trace decay lambda, in [0, 1]; 0 is one-step Sarsa.
        trace: ``"replacing"`` or ``"accumulating"``.
        cutoff: traces smaller than this are forgotten.
        initial, table: as for ``Sarsa``.
    """

    def __init__(self, n_states, n_actions, alpha=0.1, gamma=0.9, epsilon=0.05,
                 rng=None, lam=0.9, trace="replacing", cutoff=1e-3, initial=0.0, table=None):
        checks.unit_interval("lam", lam)
        checks.choice("trace", trace, TRACES)
        checks.unit_interval("cutoff", cutoff)
        if table is None:
            table = QTable(n_states, n_actions, initial)
        TabularAgent.__init__(self, n_states, n_actions, alpha, gamma, epsilon, rng, table)
        self.lam = lam
        self.trace = trace
        self.cutoff = cutoff
        self.traces = {}

    def _values(self, state):
        return self.table.row(state)

    def update(self, state, action, reward, next_state, next_action, terminated):
        values = self.table.values
        key = state * self.n_actions + action
        next_value = 0.0 if terminated else values[next_state * self.n_actions + next_action]
        target = td_target(reward, self.gamma, next_value, terminated)
        delta = target - values[key]
        traces = self.traces
        traces[key] = 1.0 if self.trace == "replacing" else traces.get(key, 0.0) + 1.0
        step = self.alpha_for(key) * delta
        decay = self.gamma * self.lam
        kept = {}
        for k, e in traces.items():
            values[k] += step * e
            e *= decay
            if e >= self.cutoff:
                kept[k] = e
        self.traces = {} if terminated else kept

    def clear_traces(self):
        self.traces = {}

    def params(self):
        params = TabularAgent.params(self)
        params.update(lam=self.lam, trace=self.trace, cutoff=self.cutoff)
        return params


register(SarsaLambda)
