"""The agents under test, as factories of a generator, built the same way everywhere."""

from brickrl.core import SOQ, LinearSarsa, QLearning, Sarsa, SarsaLambda


def tabular(n_states, n_actions, **kw):
    """A factory for every tabular agent (and trace and exploration variant), same
    hyperparameters."""
    args = dict(alpha=0.5, gamma=0.9, epsilon=0.2)
    args.update(kw)
    return [
        lambda rng: QLearning(n_states, n_actions, rng=rng, **args),
        lambda rng: Sarsa(n_states, n_actions, rng=rng, **args),
        lambda rng: SarsaLambda(n_states, n_actions, lam=0.8, trace="replacing", rng=rng, **args),
        lambda rng: SarsaLambda(n_states, n_actions, lam=0.8, trace="accumulating", rng=rng, **args),
        lambda rng: SOQ(n_states, n_actions, rng=rng, **args),
        lambda rng: QLearning(n_states, n_actions, rng=rng, explore="untried", **args),
    ]


def linear(n_features, n_actions, **kw):
    """A factory for linear Sarsa with TD(0), accumulating and replacing traces."""
    args = dict(alpha=0.3, gamma=0.9, epsilon=0.2, init_scale=0.1)
    args.update(kw)
    return [
        lambda rng: LinearSarsa(n_features, n_actions, rng=rng, **args),
        lambda rng: LinearSarsa(n_features, n_actions, lam=0.8, trace="accumulating", rng=rng, **args),
        lambda rng: LinearSarsa(n_features, n_actions, lam=0.8, trace="replacing", rng=rng, **args),
    ]


def every(n_states, n_actions):
    """(factory, feature_fn) for all nine agents; feature_fn maps a state to an obs."""
    one_hot = lambda s: [1.0 if i == s else 0.0 for i in range(n_states)]
    return ([(f, lambda s: s) for f in tabular(n_states, n_actions)]
            + [(f, one_hot) for f in linear(n_states, n_actions)])
