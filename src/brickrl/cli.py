"""The ``brickrl`` command: a thin layer over the library.

A user's mistake (a bad name, value or file) prints one line, ``Error: ...``, and
exits with code 2; nothing that looks like a complete result is left behind.
"""

import functools
import json
import os
import sqlite3
import sys

import click

from brickrl import __version__


class BadInput(click.ClickException):
    exit_code = 2


class OneLineGroup(click.Group):
    """Every error is one line on stderr, ``Error: ...``, including click's own usage
    errors (which would otherwise add the usage and a hint)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.ClickException as e:
            click.echo("Error: {}".format(e.format_message()), err=True)
            sys.exit(e.exit_code)
        except click.Abort:
            click.echo("Aborted!", err=True)
            sys.exit(1)
        if isinstance(code, int) and code:
            sys.exit(code)


def friendly(fn):
    """Turn what a user can cause (a bad value, a missing or unwritable file, a busy port,
    an unreachable robot, a failed run) into one line and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (ValueError, OSError, sqlite3.Error, RuntimeError) as e:
            raise BadInput(str(e) or type(e).__name__) from None

    return wrapper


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


def _echo_json(data):
    click.echo(json.dumps(data, indent=2, sort_keys=True))


@click.group(cls=OneLineGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="brickrl")
def main():
    """Reinforcement learning on LEGO Mindstorms robots: simulator, PC and EV3 brick."""


@main.command()
def agents():
    """List the learning agents and where each comes from."""
    from brickrl.experiments.registry import AGENTS, HEURISTIC, HEURISTIC_DOC, agent_parameters

    for name, (_cls, description) in AGENTS.items():
        click.echo("{:<14} {}".format(name, description))
        click.echo("{:<14} parameters: {}".format("", ", ".join(agent_parameters(name))))
    click.echo("{:<14} {}".format(HEURISTIC, HEURISTIC_DOC))


@main.command()
def tasks():
    """List the tasks, their options (--param task.NAME=VALUE) and rewards."""
    from brickrl.experiments.tasks import REWARDS, TASK_DOCS, TASK_OPTIONS

    for name, doc in TASK_DOCS.items():
        click.echo("{:<12} {}".format(name, doc))
        click.echo("{:<12} options: {}".format("", ", ".join(
            "{}={}".format(k, v) for k, v in TASK_OPTIONS[name].items())))
        click.echo("{:<12} rewards: {}".format("", ", ".join(REWARDS[name])))


@main.command()
@click.option("--out", default="reports/demo", show_default=True, help="Report folder.")
@click.option("--seeds", default=3, show_default=True, type=click.IntRange(min=1))
@click.option("--episodes", default=15, show_default=True, type=click.IntRange(min=1))
@friendly
def demo(out, seeds, episodes):
    """Learn Vamplew's line follower in the simulator and compare it with the heuristic."""
    from brickrl.experiments.demo import run_demo

    s = run_demo(out, seeds, episodes)
    click.echo("Line following on the vamplew mat, {} seeds x {} episodes (Vamplew's linear Sarsa)".format(
        seeds, episodes))
    click.echo("  heuristic lap:               {:.0f} steps".format(s["heuristic_lap_steps"]))
    first, lap, ratio = s["first_test_lap_episode"], s["final_test_lap_steps"], s["ratio_to_heuristic"]
    none = "no seed lapped within {} episodes".format(episodes)
    click.echo("  first greedy lap (median):   {}".format(
        "episode {:g}".format(first["median"]) if first["median"] else none))
    click.echo("  learned greedy lap (median): {}".format(
        "{:.0f} steps".format(lap["median"]) if lap["median"] else none))
    click.echo("  learned / heuristic:         {}".format(
        "{:.2f}".format(ratio["median"]) if ratio["median"] else "-"))
    click.echo("Replay (open in a browser): {}".format(os.path.abspath(s["replay"]["path"])))
    click.echo("Report: {}".format(os.path.abspath(out)))


@main.command()
@click.argument("task")
@click.option("--agent", required=True, help="Agent name (brickrl agents).")
@click.option("--episodes", default=30, show_default=True, type=click.IntRange(min=1))
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0))
@click.option("--reward", default=None, help="A reward name or file.py:function.")
@click.option("--param", "params", multiple=True, help="key=value for the agent, task.key=value for the task.")
@click.option("--out", default=None, help="Run directory (default runs/TASK-AGENT-sSEED).")
@click.option("--store", default="journal", show_default=True, type=click.Choice(["journal", "full", "best-action"]))
@click.option("--resume", is_flag=True, help="Continue the run in --out from its store.")
@click.option("--test-every", default=1, show_default=True, type=click.IntRange(min=1))
@click.option("--db", default=None, help="Also record the run in this results database.")
@click.option("--record", default="test", show_default=True, type=click.Choice(["none", "test", "all"]),
              help="Which episodes keep step-by-step traces (for replay and reward-lab).")
@click.option("--time-limit", default=None, type=click.FloatRange(min=0, min_open=True),
              help="Stop starting episodes after this many seconds (the run stays complete).")
@click.option("--robot", default=None, help="remote:HOST:PORT: train a real robot (brickrl serve) instead.")
@friendly
def train(task, agent, episodes, seed, reward, params, out, store, resume, test_every, db, record, time_limit,
          robot):
    """Train AGENT on TASK in the simulator, with a greedy test every --test-every episodes.

    With --resume, the run's own settings are read from --out; give --episodes (the new
    total) and, if you like, --time-limit; other options given must match the run's."""
    from brickrl.experiments.results import ResultsDB
    from brickrl.experiments.runconfig import RunConfig
    from brickrl.experiments.rundir import load_run
    from brickrl.experiments.trainer import train as train_run

    agent_params, task_params = parse_params(params)
    config = RunConfig(task, agent, episodes, seed, agent_params, task_params, reward, test_every,
                       time_limit_s=time_limit, store=store, record=record, robot=robot)
    if resume:
        if out is None:
            raise ValueError("--resume needs --out RUN_DIR, the run to continue")
        ctx = click.get_current_context()
        given = {name for name in ctx.params
                 if ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE}
        saved = load_run(out)[0].to_dict()
        mine = config.to_dict()
        for field, option in (("episodes", "episodes"), ("time_limit_s", "time_limit"), ("seed", "seed"),
                              ("reward", "reward"), ("store", "store"), ("record", "record"),
                              ("test_every", "test_every"), ("robot", "robot")):
            if option in given:
                saved[field] = mine[field]
        if "params" in given:
            saved["params"], saved["task_params"] = agent_params, task_params
        saved["task"], saved["agent"] = task, agent  # the trainer refuses them if they differ
        config = RunConfig.from_dict(saved)
    out = out or os.path.join("runs", "{}-{}-s{}".format(task, agent, seed))
    results = ResultsDB(db) if db else None
    summary = train_run(config, out, results, resume=resume)
    _echo_json(summary)
    click.echo("Run: {}".format(os.path.abspath(out)))


@main.command()
@click.argument("run_dir")
@click.option("--episodes", default=10, show_default=True, type=click.IntRange(min=1))
@friendly
def evaluate(run_dir, episodes):
    """Greedy test episodes of a run's learned agent."""
    from brickrl.experiments.trainer import evaluate as evaluate_run

    result = evaluate_run(run_dir, episodes)
    result.pop("rows")
    _echo_json(result)


@main.command()
@click.argument("spec")
@click.option("--db", required=True, help="Results database (SQLite file).")
@click.option("--workers", default=None, type=click.IntRange(min=1), help="Parallel workers.")
@click.option("--scheduler", default=None, help="A Dask scheduler address, or local-cluster.")
@click.option("--out", default=None, help="Also keep each run's directory under this folder.")
@friendly
def sweep(spec, db, workers, scheduler, out):
    """Run every configuration of a TOML SPEC over its seeds, into --db."""
    from brickrl.experiments.sweep import run_sweep

    results = run_sweep(spec, db, workers, scheduler, out)
    failed = [r for r in results if "error" in r]
    click.echo("{} runs: {} complete, {} failed; results in {}".format(
        len(results), len(results) - len(failed), len(failed), db))
    for r in failed:
        click.echo("  failed: {} {} seed {}: {}".format(r["config"]["task"], r["config"]["agent"],
                                                        r["config"]["seed"], r["error"]))
    if failed:
        raise SystemExit(1)


@main.command()
@click.argument("source")
@click.option("--out", required=True, help="Report folder.")
@friendly
def report(source, out):
    """Plots (learning curves with bands over seeds; lap steps) from a database or run directory."""
    from brickrl.experiments.report import report as make_report

    summary = make_report(source, out)
    click.echo("{} groups reported in {}".format(len(summary["groups"]), os.path.abspath(out)))


@main.command()
@click.argument("name")
@click.option("--seeds", default=None, type=click.IntRange(min=1), help="Seeds (default per reproduction).")
@click.option("--out", default=None, help="Output folder (default reproduce-NAME).")
@click.option("--episodes", default=None, type=click.IntRange(min=1), help="Training episodes per run.")
@click.option("--json", "as_json", is_flag=True, help="Print the full result as JSON.")
@friendly
def reproduce(name, seeds, out, episodes, as_json):
    """Reproduce a paper result: vamplew-line, vamplew-walk, soq-beacon, soq-storage."""
    from brickrl.experiments.registry import unknown_name
    from brickrl.experiments.reproduce import REPRODUCTIONS, summarize

    if name not in REPRODUCTIONS:
        raise unknown_name("reproduction", name, REPRODUCTIONS)
    kwargs = {}
    if seeds is not None:
        kwargs["seeds"] = seeds
    if episodes is not None:
        kwargs["episodes"] = episodes
    if out is not None:
        kwargs["out_dir"] = out
    result = REPRODUCTIONS[name](**kwargs)
    if as_json:
        _echo_json(result)
    else:
        click.echo(summarize(name, result))


@main.command()
@click.option("--json", "as_json", is_flag=True, help="Print the figures as JSON.")
@click.option("--steps", default=30000, show_default=True, type=click.IntRange(min=1000),
              help="Steps per workload.")
def bench(as_json, steps):
    """Simulator speed: line-follow and beacon steps/s against Gymnasium CartPole."""
    from brickrl.sim.bench import measure

    figures = measure(steps)
    if as_json:
        _echo_json(figures)
        return
    ref = figures["cartpole_random_steps_per_s"]
    click.echo("{:<44} {:>12} {:>8}".format("workload", "steps/s", "x CartPole"))
    for label, key in (("CartPole-v1, random policy (reference)", "cartpole_random_steps_per_s"),
                       ("line-follow, linear Sarsa learning", "line_follow_linear_sarsa_steps_per_s"),
                       ("beacon, SOQ learning", "beacon_soq_steps_per_s")):
        click.echo("{:<44} {:>12,.0f} {:>8.2f}".format(label, figures[key], figures[key] / ref))


@main.command()
@click.argument("run_dir")
@click.option("--episode", default=None, type=click.IntRange(min=0), help="Episode (default: the last recorded).")
@click.option("--mode", default="test", show_default=True, type=click.Choice(["test", "train"]))
@click.option("--out", required=True, help="The HTML file to write.")
@click.option("--png", default=None, help="Also write the trajectory as this PNG.")
@friendly
def replay(run_dir, episode, mode, out, png):
    """Write one recorded episode of RUN_DIR as a self-contained HTML page (opens offline)."""
    from brickrl.experiments.replay import replay as write_replay
    from brickrl.experiments.trajectory import trajectory_png

    result = write_replay(run_dir, out, episode, mode)
    click.echo("{} episode {}: {} steps; {} ({:.0f} KB)".format(
        result["mode"], result["episode"], result["steps"], os.path.abspath(out), result["bytes"] / 1024))
    if png:
        trajectory_png(run_dir, png, result["episode"], result["mode"])
        click.echo("trajectory: {}".format(os.path.abspath(png)))


def _echo_lab(result):
    click.echo("{}: trained with {}, re-scored with {}".format(result["run_dir"], result["trained_with"],
                                                               result["reward"]))
    click.echo("{:>7} {:<5} {:>6} {:>9} {:>9} {:>8}  flags".format(
        "episode", "mode", "steps", "logged", "re-scored", "progress"))
    for e in result["episodes"]:
        click.echo("{:>7} {:<5} {:>6} {:>9.1f} {:>9.1f} {:>8.2f}  {}".format(
            e["episode"], e["mode"], e["steps"], e["logged_return"], e["return"], e["progress"],
            ", ".join(f["kind"] for f in e["flags"]) or "-"))
    for kind, episodes in result["flagged"].items():
        if episodes:
            click.echo("{}: {} episodes ({})".format(kind, len(episodes), ", ".join(
                "{} {}".format(m, e) for e, m in episodes)))
            first = next(e for e in result["episodes"] if [e["episode"], e["mode"]] == episodes[0])
            flag = next(f for f in first["flags"] if f["kind"] == kind)
            click.echo("  e.g. {} episode {}: {}".format(first["mode"], first["episode"], flag["explanation"]))


def _echo_example(result):
    click.echo("Vamplew's reward hack in the simulator: linear Sarsa, {} seeds x {} episodes".format(
        result["seeds"], result["episodes"]))
    for c in result["conditions"]:
        r = c["rates"]
        click.echo("{}: {} of {} episodes flagged (no-progress {}, turned-around {}, oscillating {}); "
                   "greedy laps {}/{}".format(c["name"], r["any"], r["episodes"], r["no-progress"],
                                              r["turned-around"], r["oscillating"], r["test_laps"],
                                              r["test_episodes"]))
        for line in c["examples"]:
            click.echo("  e.g. " + line)
    click.echo("Runs: {}".format(os.path.abspath(result["out_dir"])))


@main.command("reward-lab")
@click.argument("run_dir", required=False)
@click.option("--reward", default=None, help="A reward name or file.py:function (default: the run's own).")
@click.option("--example", is_flag=True, help="Reproduce Vamplew's hack: on-track runs, then the fix.")
@click.option("--seeds", default=3, show_default=True, type=click.IntRange(min=1), help="With --example.")
@click.option("--episodes", default=8, show_default=True, type=click.IntRange(min=1), help="With --example.")
@click.option("--out", default="reward-lab-example", show_default=True, help="With --example: where runs go.")
@click.option("--json", "as_json", is_flag=True, help="Print the full result as JSON.")
@friendly
def reward_lab(run_dir, reward, example, seeds, episodes, out, as_json):
    """Re-score RUN_DIR's logged steps under --reward and flag reward hacks (needs --record all)."""
    from brickrl.experiments import reward_lab as lab

    if example == bool(run_dir):
        raise ValueError("give either RUN_DIR or --example")
    result = lab.example(out, seeds, episodes) if example else lab.lab(run_dir, reward)
    if as_json:
        _echo_json(result)
    elif example:
        _echo_example(result)
    else:
        _echo_lab(result)


# The hardware layer's commands (brickrl.hardware.commands).
from brickrl.hardware.commands import calibrate, export, serve  # noqa: E402

main.add_command(export)
main.add_command(serve)
main.add_command(calibrate)
