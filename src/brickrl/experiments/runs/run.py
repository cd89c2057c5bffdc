"""A configured run: its task, agent, generator and engine (``Run``), the summary of its
episode rows, and what it used with every default resolved (for ``config.json``).

The trainer (``trainer.py``) and the batched engine (``batch.py``) both build on it.
"""

from brickrl.core import Random

from .. import registry
from ..engines.episode import Engine
from ..rewards import CheckedReward, RewardCode, is_file_spec, load_reward
from .rows import split
from .schedule import TestSchedule
from ..tasks import task_spec
from ..taskview import make_task, view


class Run:
    """A configured run: its task spec and view, agent, generator and engine, built
    from a ``RunConfig``; a reward file is run from ``reward_code`` (a ``RewardCode``)
    when given, else read from the file ``config.reward`` names (``reward``: its
    ``CheckedReward``, None for a built-in)."""

    def __init__(self, config, reward_code=None):
        self.config = config.check()
        self.spec = task_spec(config.task)
        self.reward_code = None
        if is_file_spec(config.reward):
            self.reward_code = reward_code or RewardCode.from_file(config.reward)
        reward = load_reward(config.reward, self.reward_code, self.spec.action_names) if config.reward else None
        self.reward = reward if isinstance(reward, CheckedReward) else None
        tabular = config.agent in registry.TABULAR
        kinds = ("tabular" if tabular else "linear", "robot" if config.robot else "sim")
        self.task, self.options = make_task(config.task, config.seed, config.task_params, reward, config.robot,
                                            kinds if config.agent != registry.HEURISTIC else None)
        self.view = view(self.task, self.options, tabular, self.spec.state_bins)
        self.rng = Random(config.seed)
        if config.agent == registry.HEURISTIC:
            self.agent = registry.HeuristicAgent(lambda: self.task.heuristic(self.view.raw_obs),
                                                 getattr(self.task, "heuristic_reset", None))
        else:
            self.agent = registry.make_agent(config.agent, self.view.size, self.view.n_actions,
                                             self.rng, **config.params)
        if config.test_after == "improvement" and (self.spec.improved is None or config.robot is not None):
            raise ValueError("test_after=improvement judges training episodes by the simulator's figures, which {} "
                             "has not; use test_after=every".format(
                                 "a real robot" if self.spec.improved else "the {} task".format(config.task)))
        self.engine = Engine(self.spec, self.view, self.agent, self.options["max_steps"], config.seed,
                             simulated=config.robot is None)
        self.trace_each_test = False  # record="last" traces each test in turn (a watched run)

    def episode(self, episode, mode, record=False):
        """One episode: (``EpisodeRow``, trace or None); see ``Engine.play``."""
        return self.engine.play(episode, mode, record)

    def play(self):
        """Every episode of the run, its tests where the schedule puts them, keeping
        nothing: the rows, as the trainer would log them (the scalar counterpart of a
        batch's ``run()``, for comparisons)."""
        rows, schedule = [], TestSchedule(self.config)
        for episode in range(self.config.episodes):
            rows.append(self.episode(episode, "train")[0])
            if schedule.feed(rows[-1]).due():
                rows.append(self.episode(episode, "test")[0])
                schedule.feed(rows[-1])
        return rows

    def close(self):
        """Let go of a real robot's link (the simulator holds nothing)."""
        brick = getattr(self.task, "brick", None)
        if self.config.robot is not None and hasattr(brick, "close"):
            brick.close()

    def records(self, episode, mode):
        """Whether episode ``episode`` of ``mode`` is traced. ``record="last"`` traces the
        last greedy test: the run's final one, known in advance, or, when a time limit may
        stop the run sooner, the tests follow signs of improvement or a live page shows the
        last test on the mat (``trace_each_test``), each test in turn, replacing the one
        before (``superseded``): the run's files end the same."""
        config = self.config
        if config.record == "last":
            last = (config.episodes // config.test_every) * config.test_every - 1
            unknown = config.time_limit_s is not None or config.test_after != "every" or self.trace_each_test
            return mode == "test" and (episode == last or unknown)
        return config.record == "all" or (config.record == "test" and mode == "test")

    def superseded(self, mode):
        """Whether a trace of ``mode`` replaces the run's previous one."""
        return mode == "test" and self.config.record == "last"


def summarize(config, rows):
    """The figures a user looks at first, from the episode rows."""
    train, test = split(rows)
    out = {"task": config.task, "agent": config.agent, "seed": config.seed,
           "train_episodes": len(train), "test_episodes": len(test)}
    out.update(task_spec(config.task).summarize(train, test))
    out["last_train_return"] = train[-1].ret if train else None
    return out



def resolved(run):
    """What the run used, defaults included, for ``config.json`` to record (the config
    itself holds only what the user gave): the task's options, the reward, the agent's
    parameters and the versions that ran it."""
    import platform

    from brickrl import __version__

    config = run.config
    agent = {} if config.agent == registry.HEURISTIC else dict(registry.agent_defaults(config.agent),
                                                              **config.params)
    return {"task_options": run.options, "reward": config.reward or run.spec.default_reward, "agent": agent,
            "versions": {"brickrl": __version__, "python": platform.python_version()}}
