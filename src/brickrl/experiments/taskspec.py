"""A task's PC side, declared once beside the task: ``TaskSpec``.

A task's record (``core.tasks``, a plain dict the brick reads too) says what the task
is: its name, actions, rewards, ports, readings and implementations. Its spec wraps
that record on the PC (``TaskSpec.of``) with what only the PC needs: its options (type,
default, range, help), how its truth ``info()`` becomes an episode's figures and a
run's summary, its test figure for plots, and the factory of its simulator. The
trainer, report, replay, reward lab, export, sweep and CLI read it; nothing else
branches on a task's name.

A record names its spec by entry point (``"spec"``), and ``experiments.tasks.task_spec``
finds it there; a PC-only task may also ``register(spec)`` itself, as
``gymnasium.register`` does. Adding a task takes its own modules and no edit elsewhere.
"""

from dataclasses import dataclass

from .names import unknown_name


MAX_STEPS = 1000000
"""The most decisions an episode may take (every task's ``max_steps`` option): 40 times
the line follower's default, so a setting of 1e12 in a run's file is refused, not run."""


@dataclass(frozen=True)
class Option:
    """One task option a user sets with ``--param task.NAME=VALUE``.

    The value's type is the default's, or ``kind`` (an int is accepted for a float);
    ``choices`` or ``low``/``high`` bound it; ``nullable`` options may be None (a file
    not given); ``only`` names the runs it applies to ("tabular" or "linear" agents,
    a real "robot" or the "sim"ulator), so that a setting that would be ignored is
    refused instead.
    """

    name: str
    default: object
    help: str
    choices: tuple = None
    low: float = None
    high: float = None
    nullable: bool = False
    kind: type = None
    only: str = None

    def check(self, value):
        """``value`` if it fits this option, else ValueError naming the option."""
        if value is None and self.nullable:
            return value
        kind = self.kind or type(self.default)
        ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if not ok:
            bounds = "" if self.low is None and self.high is None else " in [{}, {}]".format(self.low, self.high)
            raise ValueError("task option {} must be {}{}, got {!r}".format(self.name, kind.__name__, bounds, value))
        if self.choices is not None and value not in self.choices:
            raise unknown_name("value of task option {}".format(self.name), value, self.choices)
        if (self.low is not None and value < self.low) or (self.high is not None and value > self.high):
            raise ValueError("task option {} must be in [{}, {}], got {!r}".format(
                self.name, self.low, self.high, value))
        return value

    def describe(self):
        """``name=default`` with its range, for ``brickrl tasks``."""
        bounds = ""
        if self.choices is not None:
            bounds = " ({})".format("|".join(map(str, self.choices)))
        elif self.low is not None or self.high is not None:
            bounds = " ({}..{})".format("" if self.low is None else self.low, "" if self.high is None else self.high)
        return "{}={}{}".format(self.name, self.default, bounds)


@dataclass(frozen=True)
class TaskSpec:
    """Everything the PC side knows about one task.

    Attributes:
        name: as the CLI spells it.
        doc: one line for ``brickrl tasks``.
        options: ``Option``s; every task has ``period_ms`` and ``max_steps``.
        rewards: built-in reward names; the first is the default.
        action_names: one per action index.
        make_sim: ``make_sim(options, seed, reward)`` -> the simulated task (``reseed``,
            ``reset``, ``step``, ``info``, ``heuristic``).
        metrics: ``metrics(info)`` -> the episode's figures (None where unknown).
        summarize: ``summarize(train_rows, test_rows)`` -> the run's figures.
        evaluate: ``evaluate(rows)`` -> figures of greedy evaluation episodes.
        test_figure: ``test_figure(row)`` -> the number a greedy test is plotted by (NaN: unknown).
        test_label: that number's axis label.
        success: the metric that marks a successful greedy test ("lap", "arrived"), if any.
        reward_files: whether a user's ``file.py:function`` may replace the reward.
        obs_doc: what a reward file's ``obs`` and ``next_obs`` hold (with ``reward_files``).
        ports: EV3 ports of a robot doing the task; None: simulator only.
        make_robot: ``make_robot(robot, options, reward)`` -> the task over the real robot
            ``robot`` (a ``--robot`` spec).
        outcome: ``outcome(last_step)`` -> how a recorded episode ended, in words (replay).
        obs_names: names of the raw observation's parts (replay charts); empty: no replay.
        truth_charts: truth ``info()`` keys the replay charts.
        policy_grid: the observation is two readings in -0.5..0.5, so a learned policy
            can be drawn as a grid over them (``learned.policy_grid``).
        gym_id: the registered Gymnasium id.
        improved: ``improved(metrics, best)`` -> (whether a training episode of these
            metrics shows signs of improved performance over the earlier ones, whose
            record is ``best`` (None before the first), the record with it), for
            ``test_after = "improvement"`` (``runs.schedule``); None: no such test.
        batch_seeds: the fewest seeds of one configuration that ``engine="auto"``
            plays on the batched engine (``engine_choice``): where the batch passed the
            scalar engine end to end on the 2-core build machine
            (``benchmarks/engine_crossover.py``).
        state_bins: ``state_bins(options, n_features)`` -> a tabular agent's bins for each
            reading of the observation (1: the state ignores it); None: ``bins`` for each.
        record: the task's record (``core.tasks``), None for a task registered without one.
    """

    name: str
    doc: str
    options: tuple
    rewards: tuple
    action_names: tuple
    make_sim: object
    metrics: object
    summarize: object
    evaluate: object
    test_figure: object
    test_label: str
    success: str = None
    reward_files: bool = False
    obs_doc: str = None
    ports: dict = None
    make_robot: object = None
    outcome: object = None
    obs_names: tuple = ()
    truth_charts: tuple = ()
    policy_grid: bool = False
    gym_id: str = None
    improved: object = None
    # The line follower's crossover (docs/figures/engine-crossover.json): scalar time over
    # batch time 0.98 at 64 seeds, 1.56 at 128, and above 1 at every budget tried there.
    batch_seeds: int = 128
    state_bins: object = None
    record: dict = None

    @classmethod
    def of(cls, record, **pc):
        """The spec of the task ``record`` declares (``core.tasks``): its name, doc,
        rewards, action names, ports and Gymnasium id come from the record, and a robot
        task from its ``robot`` entry point; ``pc`` gives the rest."""
        fields = dict(name=record["name"], doc=record["doc"], rewards=tuple(record["rewards"]),
                      action_names=tuple(record["actions"]), ports=record.get("ports"),
                      gym_id=(record.get("env") or (None,))[0], record=record)
        if record.get("robot") and record.get("ports"):
            fields["make_robot"] = _robot_maker(record)
        fields.update(pc)
        return cls(**fields)

    @property
    def default_reward(self):
        return self.rewards[0]

    def option(self, name):
        for option in self.options:
            if option.name == name:
                return option
        raise unknown_name("option of task {}".format(self.name), name, [o.name for o in self.options])

    def defaults(self):
        return {o.name: o.default for o in self.options}

    def resolve(self, params, kinds=None):
        """The task's options with the user's ``params`` checked and applied.

        Args:
            params: option name -> value.
            kinds: what the run is ("tabular" or "linear", and "robot" or "sim"); an option
                for another kind of run is refused. None: accept every option.
        """
        options = self.defaults()
        for key, value in (params or {}).items():
            option = self.option(key)
            if kinds is not None and option.only is not None and option.only not in kinds:
                fits = [o.name for o in self.options if o.only is None or o.only in kinds]
                raise ValueError("task option {} is for {} runs, not this one; options that apply: {}".format(
                    key, option.only, ", ".join(fits)))
            options[key] = option.check(value)
        return options

    def check_reward(self, reward):
        """``reward`` (None, a built-in name, a ``file.py:function`` spec or a callable) if the task takes it."""
        if reward is None:
            return reward
        if callable(reward) or (isinstance(reward, str) and ":" in reward and reward.split(":")[0].endswith(".py")):
            if not self.reward_files:
                raise ValueError("the {} task's reward is fixed ({!r}); a reward file is for tasks that take "
                                 "one ({})".format(self.name, self.default_reward, ", ".join(
                                     s.name for s in all_tasks().values() if s.reward_files)))
            return reward
        if isinstance(reward, str) and reward.endswith(".py"):
            raise ValueError("a reward file is given as file.py:function, got {!r}".format(reward))
        if reward not in self.rewards:
            raise unknown_name("reward of task {}".format(self.name), reward, self.rewards)
        return reward


TASKS = {}
"""name -> TaskSpec of the tasks registered without a record, filled by ``register``."""


def register(spec):
    """Make ``spec`` known by its name (a task module calls this once)."""
    TASKS[spec.name] = spec
    return spec


def all_tasks():
    from .tasks import all_tasks as found

    return found()


def _robot_maker(record):
    """``make_robot(robot, options, reward)`` of a record's task: the robot's link
    (``hardware.robot.connect``) taking the record's readings in one round trip, its
    calibration loaded when the task needs one, and the task built by the record's
    ``robot`` entry point (``hardware.robot_task``); episodes start on a centre press."""

    def make_robot(robot, options, reward):
        from brickrl.hardware.robot import connect, load_calibration
        from brickrl.hardware.robot_task import robot_task

        try:
            brick = connect(robot, record["readings"], record["ports"])
        except ValueError as e:  # a sensor missing from its port, on a stock EV3
            raise ValueError("{} robot: {}".format(record["name"], e)) from None
        calibration = None
        if record.get("calibration"):
            if options.get("calibration") is None:
                brick.close()
                raise ValueError("{} on a robot needs --param task.calibration=FILE; write one with: "
                                 "brickrl calibrate --robot {} --out cal.json".format(record["name"], robot))
            try:
                calibration = load_calibration(options["calibration"])
            except ValueError:
                brick.close()
                raise
        return robot_task(record["name"], brick, options, calibration, reward, wait_for_start=True)

    return make_robot


def flag(value):
    """A truth flag as a bool, None where unknown (a real robot)."""
    return None if value is None else bool(value)


def mean(values):
    values = list(values)
    return sum(values) / len(values) if values else None
