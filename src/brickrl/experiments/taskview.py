"""A task built from its spec and seen as an agent needs it.

``make_task("line-follow", seed, params, reward)`` builds the simulated task (or, with
``robot``, the task over a real robot) from its ``TaskSpec``; ``view`` adapts its
observations to an agent as ``core.encoding`` specifies: tabular agents need a state
index (the line follower's two readings are binned), linear agents a feature vector
(the beacon's state is one-hot coded; the line follower's readings are used raw, or
tile coded with ``features=tiles``). The heuristic acts on the task's own observation.
"""

from brickrl.core.encoding import encoder, encoding_spec

from .tasks import task_spec


def make_task(name, seed, params=None, reward=None, robot=None, kinds=None):
    """The task ``name`` seeded with ``seed`` (or over ``robot``, a ``--robot`` spec);
    returns (task, resolved options). ``kinds``: see ``TaskSpec.resolve``."""
    spec = task_spec(name)
    options = spec.resolve(params, kinds)
    reward = spec.check_reward(reward)
    if robot is None:
        return spec.make_sim(options, seed, reward), options
    if spec.make_robot is None:
        raise ValueError("the {} task runs only in the simulator".format(name))
    return spec.make_robot(robot, options, reward), options


class TaskView:
    """A task seen as an agent needs it: ``reset``/``step`` with converted observations,
    ``size`` (states or features) for building the agent, ``heuristic`` on the raw obs.

    Set ``trace`` to a list to record the episode: one row per step, (raw obs, action,
    reward, the task's truth ``info()``), the first row being the start (action None).
    """

    def __init__(self, task, spec):
        self.task = task
        self.spec = spec
        self.encode = encoder(spec)
        self.size = spec["size"]
        self.n_actions = task.n_actions
        self.raw_obs = None
        self.trace = None

    def reset(self, rng):
        self.raw_obs = self.task.reset(rng)
        if self.trace is not None:
            self.trace.append((self.raw_obs, None, 0.0, self.task.info()))
        return self.encode(self.raw_obs)

    def step(self, action):
        obs, reward, done = self.task.step(action)
        self.raw_obs = obs
        if self.trace is not None:
            self.trace.append((obs, action, reward, self.task.info()))
        return self.encode(obs), reward, done

    def info(self):
        return self.task.info()


def view(task, options, tabular, state_bins=None):
    """Adapt ``task`` for a tabular (state index) or linear (feature vector) agent, as
    ``core.encoding`` specifies; the encoding spec is kept as ``view.spec`` (a brick reuses it).
    ``state_bins(options, n_features)``: a tabular state's bins for each reading (a
    ``TaskSpec``'s), None: ``options["bins"]`` for each."""
    n_features = getattr(task, "n_features", None)
    bins = state_bins(options, n_features) if tabular and state_bins and n_features else None
    return TaskView(task, encoding_spec(options, tabular, getattr(task, "n_states", None), n_features, bins))
