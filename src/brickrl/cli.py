"""The ``brickrl`` command: a thin layer over the library.

User mistakes (a bad name, a bad value) print one line and exit with code 2.
"""

import click

from brickrl import __version__


def _fail(message):
    raise click.UsageError(message)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="brickrl")
def main():
    """Reinforcement learning on LEGO Mindstorms robots: simulator, PC and EV3 brick."""


@main.command()
def agents():
    """List the learning agents and where each comes from."""
    from brickrl.experiments.registry import AGENTS, agent_parameters

    for name, (_cls, description) in AGENTS.items():
        click.echo("{:<14} {}".format(name, description))
        click.echo("{:<14} parameters: {}".format("", ", ".join(agent_parameters(name))))


@main.command()
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0), help="Random seed.")
@click.option("--episodes", default=200, show_default=True, type=click.IntRange(min=10),
              help="Training episodes per agent.")
def demo(seed, episodes):
    """Train every agent on a small grid and print how fast each found the shortest path."""
    from brickrl.experiments.toy_demo import run_toy_demo

    results = run_toy_demo(seed=seed, episodes=episodes)
    click.echo("Toy grid 5x4 with walls, shortest path {} steps, seed {}, {} episodes each".format(
        results[0]["shortest_path"], seed, episodes))
    click.echo("{:<14} {:>22} {:>18} {:>12}".format("agent", "optimal after episode", "final greedy steps",
                                                   "table bytes"))
    for r in results:
        first = r["first_optimal_episode"]
        click.echo("{:<14} {:>22} {:>18} {:>12}".format(
            r["agent"], first if first is not None else "not within budget", r["final_greedy_steps"],
            r["table_bytes"]))


@main.command()
@click.option("--json", "as_json", is_flag=True, help="Print the figures as JSON.")
@click.option("--steps", default=30000, show_default=True, type=click.IntRange(min=1000),
              help="Steps per workload.")
def bench(as_json, steps):
    """Simulator speed: line-follow and beacon steps/s against Gymnasium CartPole."""
    import json

    from brickrl.sim.bench import measure

    figures = measure(steps)
    if as_json:
        click.echo(json.dumps(figures, indent=2))
        return
    ref = figures["cartpole_random_steps_per_s"]
    click.echo("{:<44} {:>12} {:>8}".format("workload", "steps/s", "x CartPole"))
    for label, key in (("CartPole-v1, random policy (reference)", "cartpole_random_steps_per_s"),
                       ("line-follow, linear Sarsa learning", "line_follow_linear_sarsa_steps_per_s"),
                       ("beacon, SOQ learning", "beacon_soq_steps_per_s")):
        click.echo("{:<44} {:>12,.0f} {:>8.2f}".format(label, figures[key], figures[key] / ref))
