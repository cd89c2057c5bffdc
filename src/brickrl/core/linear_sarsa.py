"""Sarsa with a linear approximator per action (Vamplew, Section 3), with TD(0), the
rule the RCX ran, or with eligibility traces (Sutton and Barto, 2018, Section 12.7).

delta = r + gamma * Q(x', a') - Q(x, a). TD(0): w_a += alpha * delta * x.
Traces: one trace vector per action; all decay by gamma * lambda, then the taken
action's trace adds x (accumulating) or is set to x where x is nonzero (replacing, the
usual choice for binary tile-coded features); every weight moves by alpha * delta * z.
"""

from . import checks
from .agent import Agent, td_target
from .linear import LinearApproximator
from .serialize import register

__all__ = ["LinearSarsa"]

TRACES = ("replacing", "accumulating")


def traced_step(weights, traces, features, action, step, decay, accumulating):
    """The traces' update of ``weights`` (a list per action, bias last) by the TD error
    times the step size, ``step``: every trace decays by ``decay`` (gamma * lambda), the
    taken action's adds ``features`` and 1 for the bias (``accumulating``) or takes each
    nonzero feature and 1, then every weight moves ``step`` times its trace."""
    n = len(features)
    for z in traces:
        for i in range(n + 1):
            z[i] *= decay
    z = traces[action]
    for i in range(n):
        x = features[i]
        if accumulating:
            z[i] += x
        elif x:
            z[i] = x
    z[n] = z[n] + 1.0 if accumulating else 1.0
    for w, z in zip(weights, traces):
        for i in range(n + 1):
            w[i] += step * z[i]


class LinearSarsa(Agent):
    """Linear Sarsa over a ``LinearApproximator``.

    Args:
        n_features, n_actions: feature-vector length and number of actions.
        alpha, gamma, epsilon, rng: see ``core.agent.Agent``; a visit-counting step
            size counts the agent's updates.
        lam: trace decay lambda in [0, 1]; 0 is TD(0), with no traces kept.
        trace: ``"replacing"`` or ``"accumulating"`` (used when lam > 0).
        init_scale: new weights start uniform in [-init_scale, init_scale].
        approximator: an existing ``LinearApproximator`` to continue from.
    """

    table_argument = "approximator"

    def __init__(self, n_features, n_actions, alpha=0.1, gamma=0.9, epsilon=0.05,
                 rng=None, lam=0.0, trace="accumulating", init_scale=0.0, approximator=None):
        checks.unit_interval("lam", lam)
        checks.choice("trace", trace, TRACES)
        Agent.__init__(self, n_actions, alpha, gamma, epsilon, rng)
        n_features = checks.count("n_features", n_features)
        if approximator is None:
            approximator = LinearApproximator(n_features, n_actions, init_scale, self.rng)
        if (approximator.n_features, approximator.n_actions) != (n_features, n_actions):
            raise ValueError("approximator has {} features x {} actions, the agent needs {} x {}".format(
                approximator.n_features, approximator.n_actions, n_features, n_actions))
        self.n_features = n_features
        self.lam = lam
        self.trace = trace
        self.table = approximator
        self.clear_traces()

    def _checked_obs(self, name, features):
        return checks.length(name, features, self.n_features)

    def _values(self, features):
        return self.table.values(features)

    def update(self, features, action, reward, next_features, next_action, terminated):
        approx = self.table
        next_value = 0.0 if terminated else approx.value(next_features, next_action)
        target = td_target(reward, self.gamma, next_value, terminated)
        step = self.alpha_for(0) * (target - approx.value(features, action))
        if not self.lam:
            approx.step(features, action, step)
            return
        traced_step(approx.weights, self.traces, features, action, step, self.gamma * self.lam,
                    self.trace == "accumulating")
        if terminated:
            self.clear_traces()

    def clear_traces(self):
        self.traces = [[0.0] * (self.n_features + 1) for _ in range(self.n_actions)] if self.lam else []

    def params(self):
        return {"n_features": self.n_features, "n_actions": self.n_actions,
                "lam": self.lam, "trace": self.trace}


register(LinearSarsa)
