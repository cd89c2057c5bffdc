"""Agent names as the CLI and experiment files spell them, and how to build each.

``make_agent("soq", n_states=1000, n_actions=8, rng=rng, alpha=0.2)`` builds a core
agent from a name and keyword parameters; unknown names and parameters get a
``ValueError`` that suggests the closest match.
"""

import inspect

from brickrl import core

from .names import unknown_name

AGENTS = {
    "q-learning": (core.QLearning, "tabular Q-learning (Watkins; SOQ paper, Algorithm 1)"),
    "soq": (core.SOQ, "simplified online Q-learning: best action and value per state (Xu, Wu, Zhao)"),
    "sarsa": (core.Sarsa, "tabular one-step Sarsa (Vamplew, Section 3)"),
    "sarsa-lambda": (core.SarsaLambda, "tabular Sarsa(lambda), replacing or accumulating traces"),
    "linear-sarsa": (core.LinearSarsa, "Sarsa with a linear approximator per action (Vamplew), TD(0) or traces"),
}
HEURISTIC = "heuristic"
HEURISTIC_DOC = "the task's hand-written controller (Vamplew's ratio follower; a beacon seeker; a pause gait)"
TABULAR = ("q-learning", "soq", "sarsa", "sarsa-lambda")


class HeuristicAgent:
    """A task's heuristic with the agent interface, so it runs wherever agents do; it
    learns nothing."""

    def __init__(self, policy, on_reset=None):
        self.policy = policy
        self.on_reset = on_reset
        self.greedy = False
        self.episodes = 0
        self.table = None

    def act(self, obs):
        return self.policy()

    def learn(self, obs, action, reward, next_obs, next_action, terminated):
        pass

    def reset_episode(self):
        if self.on_reset:
            self.on_reset()
        if not self.greedy:
            self.episodes += 1


def agent_names():
    return list(AGENTS) + [HEURISTIC]


def agent_class(name):
    """The core class of an agent name."""
    if name not in AGENTS:
        raise unknown_name("agent", name, agent_names())
    return AGENTS[name][0]


def agent_parameters(name):
    """The keyword parameters an agent takes beyond its sizes and generator."""
    return list(agent_defaults(name))


def agent_defaults(name):
    """Each keyword parameter of agent ``name`` and its default (a number, a name, or
    the text of a default object such as a step-size schedule)."""
    signature = inspect.signature(agent_class(name).__init__)
    out = {}
    for p in signature.parameters.values():
        if p.name in ("self", "n_states", "n_features", "n_actions", "rng", "table", "approximator"):
            continue
        default = p.default
        out[p.name] = default if default is None or isinstance(default, (bool, int, float, str)) else repr(default)
    return out


def make_agent(name, size, n_actions, rng, **params):
    """Build the agent ``name`` over ``size`` states (or features for linear agents)."""
    cls = agent_class(name)
    allowed = agent_parameters(name)
    for key in params:
        if key not in allowed:
            raise unknown_name("parameter of {}".format(name), key, allowed)
    return cls(size, n_actions, rng=rng, **params)
