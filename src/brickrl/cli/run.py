"""The commands that train, test, compare and show runs: a thin layer over ``experiments``."""

import inspect
import json
import os
from dataclasses import fields

import click

from brickrl.experiments.runs.config import RunConfig

from .group import echo_json, folder, friendly, run_directory
from .watch import live_page, tensorboard_option, tensorboard_run, tensorboard_sweep, watch_options

OUT = "out"
"""Where the commands write by default (one folder to ignore or delete): ``out/demo``,
``out/runs/...``, ``out/reproduce-NAME``, ``out/reward-lab-example``."""


def say(message):
    """One line of what a command did to load or keep a run (stderr, beside the results)."""
    click.echo(message, err=True)


def plural(n, word):
    return "{} {}{}".format(n, word, "" if n == 1 else "s")


def reward_code(spec):
    """The ``RewardCode`` of a ``--reward file.py:function``; None for a built-in name or none."""
    from brickrl.experiments.rewards import RewardCode, is_file_spec

    return RewardCode.from_file(spec) if is_file_spec(spec) else None


def accept_loss_option(command):
    return click.option("--accept-loss", is_flag=True,
                        help="Go on with what a damaged run keeps (a store or log that lost part of the run; said on stderr).")(command)


def parse_params(pairs):
    """``key=value`` pairs into (agent params, task params); values are JSON or strings."""
    agent, task = {}, {}
    for pair in pairs:
        if "=" not in pair:
            raise ValueError("--param needs key=value, got {!r}".format(pair))
        key, text = pair.split("=", 1)
        try:
            value = json.loads(text)
        except ValueError:
            value = text
        if key.startswith("task."):
            task[key[5:]] = value
        else:
            agent[key] = value
    return agent, task



@click.command()
def agents():
    """List the learning agents and where each comes from."""
    from brickrl.experiments.registry import AGENTS, HEURISTIC, HEURISTIC_DOC, agent_defaults

    for name, (_cls, description) in AGENTS.items():
        click.echo("{:<14} {}".format(name, description))
        click.echo("{:<14} parameters: {}".format("", ", ".join(
            "{}={}".format(k, v) for k, v in agent_defaults(name).items())))
    click.echo("{:<14} {}".format(HEURISTIC, HEURISTIC_DOC))


@click.command()
def tasks():
    """List the tasks, their options (--param task.NAME=VALUE), rewards and actions, and what a reward file gets."""
    from brickrl.experiments.tasks import all_tasks

    for name, spec in all_tasks().items():
        click.echo("{:<12} {}".format(name, spec.doc))
        click.echo("{:<12} options: {}".format("", ", ".join(o.describe() for o in spec.options)))
        click.echo("{:<12} rewards: {} (default {}){}".format("", ", ".join(spec.rewards), spec.default_reward,
                                                              "; or file.py:function" if spec.reward_files else ""))
        click.echo("{:<12} actions: {}".format("", ", ".join("{} {}".format(i, n)
                                                            for i, n in enumerate(spec.action_names))))
        if spec.reward_files:
            click.echo("{:<12} a reward file's function: reward(obs, action, next_obs) -> number, where obs and "
                       "next_obs are {}, before and after the step; action is the action's index, equal to its name "
                       "too (action == \"forward\"); see docs/rewards.md".format("", spec.obs_doc))

    from brickrl.sim.robots import ROBOTS

    click.echo("simulated robots (line-follow: --param task.robot=NAME):")
    for name, robot in ROBOTS.items():
        click.echo("  {:<10} {}".format(name, robot.doc))


@click.command()
@click.option("--out", callback=folder, default=os.path.join(OUT, "demo"), show_default=True,
              help="Report folder.")
@click.option("--seeds", default=3, show_default=True, type=click.IntRange(min=1))
@click.option("--episodes", default=15, show_default=True, type=click.IntRange(min=1))
@friendly
def demo(out, seeds, episodes):
    """Learn Vamplew's line follower in the simulator and compare it with the heuristic."""
    from brickrl.experiments.demo import run_demo

    s = run_demo(out, seeds, episodes)
    click.echo("Line following on the vamplew mat, {} x {} (Vamplew's linear Sarsa)".format(
        plural(seeds, "seed"), plural(episodes, "episode")))
    for label, key, fmt in (("heuristic lap", "heuristic_lap_steps", "{:.0f} steps"),
                            ("first greedy lap", "first_test_lap_episode", "episode {:g}"),
                            ("learned greedy lap", "final_test_lap_steps", "{:.0f} steps"),
                            ("learned / heuristic", "ratio_to_heuristic", "{:.2f}")):
        stats = s[key]
        click.echo("  {:<20} {}".format(label + ":", _median_text(stats, fmt, episodes)))
    click.echo("Replay (open in a browser): {}".format(os.path.abspath(s["replay"]["path"])))
    click.echo("Report: {}".format(os.path.abspath(out)))
    click.echo(NEXT)


NEXT = """Try next (brickrl is in .venv/bin; `source .venv/bin/activate` puts it on PATH):
  brickrl reward-lab --example                 Vamplew's reward hack, and what his fix changes
  brickrl train line-follow --agent linear-sarsa --reward my_reward.py:reward
                                               your own reward(obs, action, next_obs)
  brickrl reproduce soq-storage                the SOQ paper's flash figures"""


def _median_text(stats, fmt, episodes):
    """A median with its n, and how the seeds without a figure enter (they do not)."""
    if not stats["n_value"]:
        return "no seed lapped within {} (n = {})".format(plural(episodes, "episode"), stats["n"])
    text = "{} (median of {}".format(fmt.format(stats["median"]), plural(stats["n_value"], "seed"))
    if stats["n_missing"]:
        return text + " that lapped; {} of {} never lapped, left out)".format(stats["n_missing"], stats["n"])
    return text + ")"


def _given(reward):
    """A user's ``--reward`` for a command on an existing run, as the trainer takes it."""
    if reward is None:
        return None
    from brickrl.experiments.rewards import RewardCode, is_file_spec

    if is_file_spec(reward):
        return RewardCode.from_file(reward)
    return _Named(reward)


class _Named:
    """A built-in reward named with ``--reward`` (no code to pin or check)."""

    sha256 = None

    def __init__(self, spec):
        self.spec = spec

    def load(self):
        return self.spec


def config_options(command):
    """The ``RunConfig`` settings that have a flag, as click options: declared once there."""
    for f in reversed(fields(RunConfig)):
        meta = f.metadata
        if meta["option"] is None:
            continue
        if meta["choices"] is not None:
            kind = click.Choice(meta["choices"])
        elif f.type is int:
            kind = click.IntRange(min=meta["low"])
        elif f.type is float:
            kind = click.FloatRange(min=meta["low"], min_open=meta["low_open"])
        else:
            kind = str
        command = click.option(meta["option"], f.name, default=f.default, type=kind, help=meta["help"],
                               required=f.default is None and f.name == "agent",
                               show_default=f.default is not None)(command)
    return command


@click.command()
@click.argument("task")
@config_options
@click.option("--param", "params", multiple=True, help="key=value for the agent, task.key=value for the task.")
@click.option("--out", callback=folder, default=None,
              help="Run directory (default out/runs/TASK-AGENT-sSEED).")
@click.option("--resume", is_flag=True, help="Continue the run in --out from wherever it stopped (a complete "
              "run is left as it is).")
@click.option("--restart", is_flag=True, help="Delete the run in --out and train it afresh.")
@click.option("--db", default=None, help="Also record the run in this results database.")
@accept_loss_option
@watch_options
@tensorboard_option
@friendly
def train(task, params, out, resume, restart, db, accept_loss, watch_page, watch_host, tensorboard_dir,
          **settings):
    """Train AGENT on TASK in the simulator, with a greedy test every --test-every episodes.

    With --resume, the run's own settings are read from --out; give --episodes (the new
    total) and, if you like, --time-limit; other options given must match the run's.
    Ctrl-C saves what was played and prints the command that resumes.

    A reward file (--reward FILE.py:FUNCTION) is a function reward(obs, action,
    next_obs) returning a number; `brickrl tasks` shows what obs holds for each task
    and the names of its actions (action is an int; compare it with a name, as in
    action == "forward", or an index). See docs/rewards.md."""
    from brickrl.experiments.runs.results import ResultsDB
    from brickrl.experiments.rewards import is_file_spec
    from brickrl.experiments.runs.rundir import holds_no_run, load_run
    from brickrl.experiments.registry import agent_names
    from brickrl.experiments.runs.trainer import train as train_run
    from brickrl.experiments.tasks import task_spec

    task_spec(task)  # an unknown task (with the closest name) before a missing agent
    if settings["agent"] is None:
        raise ValueError("train needs --agent: one of {}".format(", ".join(agent_names())))
    agent_params, task_params = parse_params(params)
    config = RunConfig(task=task, params=agent_params, task_params=task_params, **settings)
    started = out is not None and os.path.isdir(out) and not holds_no_run(out)
    if resume and started:
        ctx = click.get_current_context()
        given = {name: value for name, value in settings.items()
                 if ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE}
        if params:
            given.update(params=agent_params, task_params=task_params)
        # A reward file named again is checked against the run's pinned copy by its hash.
        code = reward_code(given.pop("reward", None)) if is_file_spec(given.get("reward")) else None
        # The task and agent are always the user's: the trainer refuses them if they differ.
        config = load_run(out, accept_loss, say)[0].resumed_with(dict(given, task=task, agent=config.agent))
    elif resume and out is None:
        raise ValueError("--resume needs --out RUN_DIR, the run to continue")
    else:  # a run stopped before it wrote its settings starts from the command line's
        code = reward_code(config.reward)
    out = out or os.path.join(OUT, "runs", "{}-{}-s{}".format(task, config.agent, config.seed))
    results = ResultsDB(db) if db else None
    # What the run gives is said inside the block: a live page stays up after it.
    with live_page(out, "run", watch_page, watch_host), tensorboard_run(tensorboard_dir, config, out) as on_rows:
        try:
            summary = train_run(config, out, results, resume=resume, reward_code=code, accept_loss=accept_loss,
                                say=say, restart=restart, on_rows=on_rows, watched=watch_page)
        except KeyboardInterrupt as e:
            click.echo(_interrupted(e, task, config, out, db), err=True)
            raise SystemExit(130) from None
        echo_json(summary)
        click.echo("Run: {}".format(os.path.abspath(out)))
        if is_file_spec(config.reward) and not resume:
            click.echo("Reward {} pinned as {} (its sha256 in config.json)".format(
                config.reward, os.path.abspath(os.path.join(out, "reward.py"))))


def _interrupted(e, task, config, out, db):
    """The one line a Ctrl-C prints: what was saved, and the command that resumes."""
    import shlex

    command = ["brickrl", "train", task, "--agent", config.agent, "--out", out, "--resume",
               "--episodes", str(config.episodes)] + (["--db", db] if db else [])
    resume = " ".join(shlex.quote(a) for a in command)
    saved = getattr(e, "saved", None)
    if saved is None:
        return "Interrupted before training began; nothing new was kept. Resume with: {}".format(resume)
    if saved == e.logged:
        what = "saved all {} played".format(plural(saved, "training episode"))
    else:
        what = "saved {} of the {} played (the rest are played again)".format(saved, plural(e.logged,
                                                                                          "training episode"))
    return "Interrupted: {} {}. Resume with: {}".format(out, what, resume)


@click.command()
@click.argument("run_dir", callback=run_directory)
@click.option("--episodes", default=10, show_default=True, type=click.IntRange(min=1))
@click.option("--reward", default=None, help="Score with this reward instead of the run's pinned one.")
@accept_loss_option
@friendly
def evaluate(run_dir, episodes, reward, accept_loss):
    """Greedy test episodes of a run's learned agent (its store checked against the run)."""
    from brickrl.experiments.runs.trainer import evaluate as evaluate_run

    result = evaluate_run(run_dir, episodes, _given(reward), accept_loss, say)
    result.pop("rows")
    echo_json(result)


@click.command()
@click.argument("spec")
@click.option("--db", required=True, help="Results database (SQLite file).")
@click.option("--workers", default=None, type=click.IntRange(min=1), help="Parallel workers.")
@click.option("--scheduler", default=None, help="A Dask scheduler address, or local-cluster.")
@click.option("--out", default=None, help="Also keep each run's directory under this folder.")
@watch_options
@tensorboard_option
@friendly
def sweep(spec, db, workers, scheduler, out, watch_page, watch_host, tensorboard_dir):
    """Run every configuration of a TOML SPEC over its seeds, into --db."""
    from brickrl.experiments.runs.sweep import run_sweep

    with live_page(db, "sweep", watch_page, watch_host), tensorboard_sweep(tensorboard_dir) as on_run:
        try:
            results = run_sweep(spec, db, workers, scheduler, out, say, on_run)
        except KeyboardInterrupt:
            click.echo("Interrupted (Ctrl-C): the runs that finished are kept in {}; the same command runs "
                       "the rest".format(db), err=True)
            raise SystemExit(130) from None
        failed = [r for r in results if "error" in r]
        skipped = sum(1 for r in results if r.get("skipped"))
        click.echo("{}: {} complete, {} failed{}; results in {}".format(
            plural(len(results), "run"), len(results) - len(failed), len(failed),
            " ({} already complete in the database, skipped)".format(skipped) if skipped else "", db))
        for r in failed:
            click.echo("  failed: {} {} seed {}: {}".format(r["config"]["task"], r["config"]["agent"],
                                                            r["config"]["seed"], r["error"]))
        if failed:
            raise SystemExit(1)


@click.command()
@click.argument("source")
@click.option("--out", callback=folder, required=True, help="Report folder.")
@accept_loss_option
@friendly
def report(source, out, accept_loss):
    """Plots (learning curves with bands over seeds; lap steps) from a database or run directory."""
    from brickrl.experiments.report.plots import report as make_report

    summary = make_report(source, out, accept_loss, say)
    click.echo("{} reported in {}".format(plural(len(summary["groups"]), "group"), os.path.abspath(out)))


@click.command()
@click.argument("name")
@click.option("--seeds", default=None, type=click.IntRange(min=1), help="Seeds (default per reproduction).")
@click.option("--out", callback=folder, default=None, help="Output folder (default out/reproduce-NAME).")
@click.option("--episodes", default=None, type=click.IntRange(min=1), help="Training episodes per run (soq-beacon: at least 20, a full window of greedy tests).")
@click.option("--json", "as_json", is_flag=True, help="Print the full result as JSON.")
@click.option("--protocol", default=None, help="vamplew-line: every (a greedy test after every training episode, "
              "the default) or paper (only after signs of improvement, as Vamplew tested).")
@click.option("--timing", default=None, help="vamplew-line: the simulated brick's timing, ideal (default), ev3dev "
              "or pybricks (task option timing).")
@click.option("--surface-margin", default=None, type=float, help="vamplew-line: the sheet's margin around the "
              "circuit, mm (task option surface_margin; default 220).")
@click.option("--robot", default=None, help="vamplew-line: the simulated robot, vamplew (the paper's RCX "
              "Roverbot, the default), roverbot (the EV3 one) or rcx (task option robot; brickrl tasks).")
@click.option("--table1", "table1_seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="vamplew-line: the seed whose episodes are printed beside Table 1.")
@friendly
def reproduce(name, seeds, out, episodes, as_json, protocol, timing, surface_margin, robot, table1_seed):
    """Reproduce a paper result: vamplew-line, vamplew-walk, soq-beacon, soq-storage.

    vamplew-line and soq-beacon run again into the same --out run only what its results.db
    does not hold complete (see docs/reproductions.md)."""
    from brickrl.experiments.names import unknown_name
    from brickrl.experiments.papers.reproduce import REPRODUCTIONS

    if name not in REPRODUCTIONS:
        raise unknown_name("reproduction", name, REPRODUCTIONS)
    line = {"protocol": protocol, "timing": timing, "surface_margin": surface_margin, "robot": robot}
    kwargs = {k: v for k, v in line.items() if v is not None}
    if name != "vamplew-line" and (kwargs or table1_seed):
        raise ValueError("--{} is for vamplew-line".format(
            next(iter(kwargs), "table1").replace("_", "-")))
    if name == "vamplew-line" and robot is None:
        from brickrl.experiments.papers.reproduce import PAPER_ROBOT

        kwargs["robot"] = PAPER_ROBOT
    reproduction, text = REPRODUCTIONS[name]
    n_seeds = seeds or inspect.signature(reproduction).parameters["seeds"].default
    if table1_seed >= n_seeds:
        raise ValueError("--table1 {} is not one of the {} seeds (0-{})".format(table1_seed, n_seeds, n_seeds - 1))
    if seeds is not None:
        kwargs["seeds"] = seeds
    if episodes is not None:
        kwargs["episodes"] = episodes
    kwargs["out_dir"] = out or os.path.join(OUT, "reproduce-" + name)
    if "say" in inspect.signature(reproduction).parameters:  # those with a results database
        kwargs["say"] = say
    result = reproduction(**kwargs)
    if as_json:
        echo_json(result)
    else:
        click.echo(text(result, table1_seed) if name == "vamplew-line" else text(result))


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print the figures as JSON.")
@click.option("--steps", default=30000, show_default=True, type=click.IntRange(min=1000),
              help="Steps per workload.")
def bench(as_json, steps):
    """Simulator speed: line-follow and beacon steps/s against Gymnasium CartPole."""
    from brickrl.experiments.engines.bench import measure

    figures = measure(steps)
    if as_json:
        echo_json(figures)
        return
    ref = figures["cartpole_random_steps_per_s"]
    click.echo("{:<44} {:>12} {:>8}".format("workload", "steps/s", "x CartPole"))
    n = figures["batch_n"]
    for label, key in (("CartPole-v1, random policy (reference)", "cartpole_random_steps_per_s"),
                       ("line-follow, linear Sarsa learning", "line_follow_linear_sarsa_steps_per_s"),
                       ("beacon, SOQ learning", "beacon_soq_steps_per_s"),
                       ("walker, linear Sarsa learning", "walker_linear_sarsa_steps_per_s"),
                       ("line-follow, layered loop (run_episode)", "line_follow_layered_steps_per_s"),
                       ("beacon, layered loop (run_episode)", "beacon_layered_steps_per_s"),
                       ("walker, layered loop (run_episode)", "walker_layered_steps_per_s"),
                       ("line-follow, batch of {}".format(n), "batch_line_follow_steps_per_s"),
                       ("beacon, batch of {}".format(n), "batch_beacon_steps_per_s"),
                       ("walker, batch of {}".format(n), "batch_walker_steps_per_s"),
                       ("train line-follow (default), end to end", "train_line_follow_steps_per_s")):
        click.echo("{:<44} {:>12,.0f} {:>8.2f}".format(label, figures[key], figures[key] / ref))
    click.echo("first step {:.2f} s after the process starts".format(figures["first_step_s"]))


@click.command()
@click.argument("run_dir", callback=run_directory)
@click.option("--episode", default=None, type=click.IntRange(min=1),
              help="Episode, numbered from 1 (default: the last recorded).")
@click.option("--mode", default="test", show_default=True, type=click.Choice(["test", "train"]))
@click.option("--out", required=True, help="The HTML file to write.")
@click.option("--png", default=None, help="Also write the trajectory as this PNG.")
@click.option("--reward", default=None, help="Use this reward instead of the run's pinned one.")
@accept_loss_option
@friendly
def replay(run_dir, episode, mode, out, png, reward, accept_loss):
    """Write one recorded episode of RUN_DIR as a self-contained HTML page (opens offline)."""
    from brickrl.experiments.report.replay import replay as write_replay
    from brickrl.experiments.report.trajectory import trajectory_png

    result = write_replay(run_dir, out, episode, mode, _given(reward), accept_loss, say)
    click.echo("{} episode {}: {} steps; {} ({:.0f} KB)".format(
        result["mode"], result["episode"], result["steps"], os.path.abspath(out), result["bytes"] / 1024))
    if png:
        trajectory_png(run_dir, png, result["episode"], result["mode"], accept_loss)
        click.echo("trajectory: {}".format(os.path.abspath(png)))


def _echo_lab(result):
    click.echo("{}: trained with {}, re-scored with {}".format(result["run_dir"], result["trained_with"],
                                                               result["reward_code"]))
    click.echo("episodes are numbered from 1; logged: the reward the run earned, re-scored: under the reward above")
    if result["constant"] is not None:
        click.echo("warning: the reward paid {} on every step: flags that say paid are about what the robot did, "
                   "not about what it earned".format(result["constant"]))
    click.echo("{:>7} {:<5} {:>6} {:>9} {:>9} {:>8}  flags".format(
        "episode", "mode", "steps", "logged", "re-scored", "progress"))
    for e in result["episodes"]:
        click.echo("{:>7} {:<5} {:>6} {:>9.1f} {:>9.1f} {:>8.2f}  {}".format(
            e["episode"], e["mode"], e["steps"], e["logged_return"], e["return"], e["progress"],
            ", ".join(f["kind"] for f in e["flags"]) or "-"))
    for kind, episodes in result["flagged"].items():
        if episodes:
            click.echo("{}: {} ({})".format(kind, plural(len(episodes), "episode"), ", ".join(
                "{} {}".format(m, e) for e, m in episodes)))
            first = next(e for e in result["episodes"] if [e["episode"], e["mode"]] == episodes[0])
            flag = next(f for f in first["flags"] if f["kind"] == kind)
            click.echo("  e.g. {} episode {}: {}".format(first["mode"], first["episode"], flag["explanation"]))


def _echo_example(result):
    click.echo("Vamplew's reward hack in the simulator: linear Sarsa, {} x {}".format(
        plural(result["seeds"], "seed"), plural(result["episodes"], "episode")))
    for c in result["conditions"]:
        r = c["rates"]
        click.echo("{}: {} of {} episodes flagged (no-progress {}, turned-around {}, oscillating {}); "
                   "greedy laps {}/{}".format(c["name"], r["any"], r["episodes"], r["no-progress"],
                                              r["turned-around"], r["oscillating"], r["test_laps"],
                                              r["test_episodes"]))
        for line in c["examples"]:
            click.echo("  e.g. " + line)
    moved = result["retrained"]
    click.echo("Retrained with forward-on-track, against on-track: fewer episodes flagged {}{}".format(
        _moves(moved["fewer"]) or "for no kind",
        "; more flagged {}: the new reward is exploited another way (see the e.g. lines)".format(
            _moves(moved["more"])) if moved["more"] else ""))
    click.echo("Runs: {}".format(os.path.abspath(result["out_dir"])))


def _moves(kinds):
    return ", ".join("{} ({} -> {})".format(k, a, b) for k, (a, b) in kinds.items())


@click.command("reward-lab")
@click.argument("run_dir", callback=run_directory, required=False)
@click.option("--reward", default=None, help="A reward name or file.py:function (default: the run's own).")
@click.option("--example", is_flag=True, help="Reproduce Vamplew's hack: on-track runs, then the fix.")
@click.option("--seeds", default=3, show_default=True, type=click.IntRange(min=1), help="With --example.")
@click.option("--episodes", default=8, show_default=True, type=click.IntRange(min=1), help="With --example.")
@click.option("--out", callback=folder, default=os.path.join(OUT, "reward-lab-example"), show_default=True,
              help="With --example: where runs go.")
@click.option("--json", "as_json", is_flag=True, help="Print the full result as JSON.")
@accept_loss_option
@friendly
def reward_lab(run_dir, reward, example, seeds, episodes, out, as_json, accept_loss):
    """Re-score RUN_DIR's logged steps under --reward and flag reward hacks (needs --record all)."""
    from brickrl.experiments.report import reward_lab as lab

    if example == bool(run_dir):
        raise ValueError("give either RUN_DIR or --example")
    result = lab.example(out, seeds, episodes) if example else lab.lab(run_dir, reward, say, accept_loss)
    if as_json:
        echo_json(result)
    elif example:
        _echo_example(result)
    else:
        _echo_lab(result)



@click.command()
@click.argument("lock_file")
@friendly
def unlock(lock_file):
    """Remove a lock file (writer.lock, DB.lock) left by a writer on another host that is gone."""
    from brickrl.experiments.runs.lock import clear

    info = clear(lock_file)
    click.echo("cleared {}{}".format(lock_file, " (it named pid {} on {})".format(
        info.get("pid"), info.get("host")) if info else ""))
