"""The interface every agent shares, and the bookkeeping around the update rules.

An agent is driven by a loop (``core.loop``) in this order, the Sarsa order of
Vamplew's Section 3, which Q-learning and SOQ simply ignore the extra argument of::

    agent.reset_episode()
    a = agent.act(s)
    while not done:
        s2, r, done = task.step(a)
        a2 = None if done else agent.act(s2)
        agent.learn(s, a, r, s2, a2, done)
        s, a = s2, a2

``greedy = True`` is the papers' test mode: actions are greedy, ``learn`` changes
nothing and test episodes do not advance the exploration schedule. Subclasses write
only ``_values`` or ``act`` and ``update``; arguments are checked here, before
anything changes, so a rejected call leaves the agent as it was.
"""

from . import checks
from .policies import EpsilonGreedy, greedy
from .rng import Random
from .serialize import expect, from_dict, header
from .step_sizes import as_step_size


def td_target(reward, gamma, next_value, terminated):
    """The one-step TD target: ``reward``, plus ``gamma`` times the next value unless the
    episode ended (Sutton and Barto, Section 6.1)."""
    return reward if terminated else reward + gamma * next_value


def moved(value, alpha, target):
    """``value`` moved a step ``alpha`` toward ``target``: the tabular updates' rule."""
    return value + alpha * (target - value)


class Agent:
    """Base of all agents.

    Args:
        n_actions: number of actions.
        alpha: step size, a number in (0, 1] or a step-size object (``core.step_sizes``).
        gamma: discount factor in [0, 1].
        epsilon: exploration rate in [0, 1], or a policy object (``core.policies``).
        rng: the generator for exploration and tie-breaking; default ``Random(0)``.
    """

    VERSION = 1
    default_policy = EpsilonGreedy

    def __init__(self, n_actions, alpha, gamma, epsilon, rng):
        n_actions = checks.count("n_actions", n_actions)
        self.step_size = as_step_size(alpha)
        self.gamma = checks.unit_interval("gamma", gamma)
        if isinstance(epsilon, (int, float)):
            epsilon = self.default_policy(epsilon)
        elif not (hasattr(epsilon, "epsilon_at") and hasattr(epsilon, "select")):
            raise ValueError("epsilon must be a number in [0, 1] or a policy, got {!r}".format(epsilon))
        self.policy = epsilon
        self.n_actions = n_actions
        self.rng = Random(0) if rng is None else rng
        self.greedy = False
        self.episodes = 0
        self.updates = 0
        self.visits = {}
        self.epsilon = self.policy.epsilon_at(0)

    # -- the interface ---------------------------------------------------------------

    def act(self, obs):
        """The action to take on observation ``obs``."""
        values = self._values(self._checked_obs("obs", obs))
        if self.greedy:
            return greedy(values, self.rng)
        return self.policy.select(values, self.epsilon, self.rng)

    def learn(self, obs, action, reward, next_obs, next_action, terminated):
        """One update from the transition (obs, action, reward, next_obs, next_action).

        ``next_action`` may be None when ``terminated`` (there is no next step), and for
        off-policy agents; ``next_obs`` may be None when ``terminated``.
        """
        if self.greedy:
            return
        self._checked_obs("obs", obs)
        checks.index("action", action, self.n_actions)
        checks.number("reward", reward)
        if not terminated:
            self._checked_obs("next_obs", next_obs)
            if next_action is not None or self.needs_next_action:
                checks.index("next_action", next_action, self.n_actions)
        self.update(obs, action, reward, next_obs, next_action, bool(terminated))
        self.updates += 1

    def reset_episode(self):
        """Start an episode: clear traces; a training episode advances the schedule."""
        if not self.greedy:
            self.epsilon = self.policy.epsilon_at(self.episodes)
            self.episodes += 1
        self.clear_traces()

    # -- for subclasses ---------------------------------------------------------------

    needs_next_action = True

    def alpha_for(self, key):
        """The step size for an update of entry ``key``, counting its visits if needed."""
        if not self.step_size.counts:
            return self.step_size(1)
        n = self.visits.get(key, 0) + 1
        self.visits[key] = n
        return self.step_size(n)

    def update(self, obs, action, reward, next_obs, next_action, terminated):
        """``learn``'s update of a transition it has checked (the fast engines call it
        directly, on what they have checked once)."""
        raise NotImplementedError

    def clear_traces(self):
        """Forget the eligibility traces (an agent without them has none to forget)."""

    def params(self):
        """The constructor arguments that are plain values."""
        raise NotImplementedError

    # -- serialization --------------------------------------------------------------

    def to_dict(self):
        """Everything learned and every setting, as a JSON-ready dict.

        Traces are episode-local and not saved: a restored agent resumes at an episode
        boundary. The generator is not part of the agent; save its state separately.
        """
        data = header(self, self.VERSION)
        data.update(
            params=self.params(),
            table=self.table.to_dict(),
            alpha=self.step_size.to_dict(),
            epsilon=self.policy.to_dict(),
            gamma=self.gamma,
            episodes=self.episodes,
            updates=self.updates,
            visits=sorted([k, n] for k, n in self.visits.items()),
        )
        return data

    @classmethod
    def from_dict(cls, data, rng=None):
        """Rebuild an agent from ``to_dict``'s output, drawing from ``rng``."""
        expect(data, cls.__name__, cls.VERSION, "params", "alpha", "gamma", "epsilon", "table",
               "episodes", "updates", "visits")
        kwargs = dict(data["params"])
        kwargs.update(alpha=from_dict(data["alpha"]), gamma=data["gamma"],
                      epsilon=from_dict(data["epsilon"]), rng=rng)
        kwargs[cls.table_argument] = from_dict(data["table"])
        agent = cls(**kwargs)
        agent.restore(data["episodes"], data["updates"], dict((k, n) for k, n in data["visits"]))
        return agent

    def restore(self, episodes, updates, visits):
        """Take saved counters (a store's or a dict's): episodes, which drive the
        exploration schedule, updates and visits; ValueError, changing nothing, if bad."""
        episodes = checks.count("episodes", episodes, minimum=0)
        updates = checks.count("updates", updates, minimum=0)
        if not isinstance(visits, dict):
            raise ValueError("visits must be a dict, got {!r}".format(type(visits).__name__))
        self.episodes = episodes
        self.updates = updates
        self.visits = dict(visits)
        self.epsilon = self.policy.epsilon_at(max(0, episodes - 1))


class TabularAgent(Agent):
    """An agent over discrete states 0..n_states-1, with a table of values."""

    table_argument = "table"

    def __init__(self, n_states, n_actions, alpha, gamma, epsilon, rng, table):
        Agent.__init__(self, n_actions, alpha, gamma, epsilon, rng)
        n_states = checks.count("n_states", n_states)
        if (table.n_states, table.n_actions) != (n_states, n_actions):
            raise ValueError("table is {}x{}, the agent needs {}x{}".format(
                table.n_states, table.n_actions, n_states, n_actions))
        self.n_states = n_states
        self.table = table

    def _checked_obs(self, name, obs):
        return checks.index(name, obs, self.n_states)

    def params(self):
        return {"n_states": self.n_states, "n_actions": self.n_actions}
