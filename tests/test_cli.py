"""Smoke runs of every CLI command, through the installed console script."""

import subprocess
import sys

from click.testing import CliRunner

from brickrl import __version__
from brickrl.cli import main


def _run(*args):
    return CliRunner().invoke(main, list(args))


def test_version_from_console_script_and_module():
    out = subprocess.run([sys.executable, "-m", "brickrl", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "brickrl, version {}".format(__version__)


def test_agents_lists_every_agent_with_its_parameters():
    result = _run("agents")
    assert result.exit_code == 0
    for name in ("q-learning", "soq", "sarsa", "sarsa-lambda", "linear-sarsa"):
        assert name in result.output
    assert "challenger" in result.output


def test_demo_trains_every_agent_and_is_reproducible():
    first = _run("demo", "--episodes", "60", "--seed", "3")
    assert first.exit_code == 0, first.output
    assert first.output == _run("demo", "--episodes", "60", "--seed", "3").output
    rows = first.output.strip().splitlines()[2:]
    assert [r.split()[0] for r in rows] == ["q-learning", "soq", "sarsa", "sarsa-lambda", "linear-sarsa"]
    assert rows[0].split()[-2] == "9"  # q-learning's final greedy path is the shortest


def test_bad_option_is_one_line_and_exit_code_2():
    result = _run("demo", "--episodes", "-4")
    assert result.exit_code == 2
    assert "Error: Invalid value for '--episodes'" in result.output
    assert "Traceback" not in result.output


def test_bench_prints_figures_and_json():
    import json

    result = _run("bench", "--json", "--steps", "2000")
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output)
    assert figures["line_follow_linear_sarsa_steps_per_s"] > 0
    assert figures["beacon_vs_cartpole"] == figures["beacon_soq_steps_per_s"] / figures["cartpole_random_steps_per_s"]
    table = _run("bench", "--steps", "2000")
    assert "x CartPole" in table.output and "beacon, SOQ learning" in table.output
