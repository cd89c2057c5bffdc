"""Task names as the CLI spells them, and how each becomes something an agent can learn on.

``make_task("line-follow", seed, params, reward)`` builds the simulated task; ``view``
adapts its observations to an agent: tabular agents need a state index (the line
follower's two readings are binned), linear agents a feature vector (the beacon's
state is one-hot coded; the line follower's readings are used raw, or tile coded with
``features=tiles``). The heuristic of each task acts on the task's own observation.
"""

from brickrl.core.encoding import encoder, encoding_spec

from .registry import unknown_name

TASK_DOCS = {
    "line-follow": "Vamplew's two-sensor line follower on the vamplew mat (3 actions)",
    "beacon": "the SOQ paper's tracked robot finding an IR beacon (1002 states, 8 actions)",
    "walker": "Vamplew's four-legged shuffler on the gradient mat (3 actions; linear agents)",
}
# Options a user may set with --param task.NAME=VALUE, per task, and the defaults.
TASK_OPTIONS = {
    "line-follow": {"period_ms": 30, "max_steps": 4000, "features": "raw", "bins": 5, "tiles": 4,
                    "tilings": 4, "mat": "vamplew", "robot": "roverbot"},
    "beacon": {"period_ms": 100, "max_steps": 500, "heading_bins": 25, "distance_bins": 40},
    "walker": {"period_ms": 150, "max_steps": 200, "encoders": False, "pause": 5, "stop_action": "coast"},
}
REWARDS = {"line-follow": ("forward-on-track", "on-track"), "beacon": ("arrival",),
           "walker": ("brightness-change",)}


def task_options(name, params):
    """The task's options with the user's overrides; unknown names suggest the closest."""
    if name not in TASK_OPTIONS:
        raise unknown_name("task", name, TASK_OPTIONS)
    options = dict(TASK_OPTIONS[name])
    for key, value in params.items():
        if key not in options:
            raise unknown_name("option of task {}".format(name), key, options)
        options[key] = value
    return options


def check_reward(name, reward):
    """A reward of task ``name``: a built-in name (suggesting the closest) or a callable."""
    if reward is None:
        return reward
    if callable(reward):
        if len(REWARDS[name]) == 1:
            raise ValueError("the {} task's reward is fixed ({!r}); a reward file is for line-follow".format(
                name, REWARDS[name][0]))
        return reward
    if isinstance(reward, str) and reward.endswith(".py"):
        raise ValueError("a reward file is given as file.py:function, got {!r}".format(reward))
    if reward not in REWARDS[name]:
        raise unknown_name("reward of task {}".format(name), reward, REWARDS[name])
    return reward


def make_task(name, seed, params=None, reward=None, robot=None):
    """The simulated task ``name`` seeded with ``seed``, or with ``robot``
    ("remote:HOST:PORT") the core task over that robot; returns (task, options)."""
    if robot is not None:
        from brickrl.hardware.robot import ROBOT_OPTIONS, robot_task

        params = params or {}
        own = {k: v for k, v in params.items() if k in ROBOT_OPTIONS}
        options = task_options(name, {k: v for k, v in params.items() if k not in ROBOT_OPTIONS})
        return robot_task(name, robot, options, reward, **own), options
    options = task_options(name, params or {})
    reward = check_reward(name, reward)
    if name == "line-follow":
        from brickrl.sim import LineFollowSim

        task = LineFollowSim(mat=options["mat"], robot=options["robot"], reward=reward or "forward-on-track",
                             period_ms=options["period_ms"], seed=seed)
    elif name == "walker":
        from brickrl.core.tasks.walker import PauseGait
        from brickrl.sim.walker import WalkerSim

        task = WalkerSim(seed=seed, encoders=options["encoders"], stop_action=options["stop_action"],
                         period_ms=options["period_ms"])
        gait = PauseGait(options["pause"])
        task.heuristic = lambda obs: gait.act(task.brick)
        task.heuristic_reset = gait.reset
    else:
        from brickrl.sim import BeaconSim

        task = BeaconSim(seed=seed, period_ms=options["period_ms"],
                         heading_bins=options["heading_bins"], distance_bins=options["distance_bins"])
    return task, options


class TaskView:
    """A task seen as an agent needs it: ``reset``/``step`` with converted observations,
    ``size`` (states or features) for building the agent, ``heuristic`` on the raw obs.

    Set ``trace`` to a list to record the episode: one row per step, (raw obs, action,
    reward, the task's truth ``info()``), the first row being the start (action None).
    """

    def __init__(self, task, encode, size):
        self.task = task
        self.encode = encode
        self.size = size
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


def view(task, options, tabular):
    """Adapt ``task`` for a tabular (state index) or linear (feature vector) agent, as
    ``core.encoding`` specifies; the spec is kept as ``view.spec`` (a brick reuses it)."""
    spec = encoding_spec(options, tabular, getattr(task, "n_states", None), getattr(task, "n_features", None))
    result = TaskView(task, encoder(spec), spec["size"])
    result.spec = spec
    return result


def _flag(value):
    return None if value is None else bool(value)


def episode_metrics(name, info):
    """The task's own per-episode figures, from its truth at the episode's end; None
    where it is unknown (a real robot knows no progress or laps)."""
    if name == "line-follow":
        return {"progress": info["progress"], "best_progress": info["best_progress"],
                "bends": info["bends"], "lap": _flag(info["lap"])}
    if name == "walker":
        return {"distance_mm": info["distance_mm"], "speed_mm_s": info["speed_mm_s"]}
    return {"arrived": _flag(info["arrived"]), "crashed": _flag(info["crashed"])}
