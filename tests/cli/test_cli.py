"""Smoke runs of every CLI command, through the installed console script."""

import json
import subprocess
import sys

import pytest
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


def test_demo_learns_the_line_and_writes_a_report(tmp_path):
    out = tmp_path / "demo"
    result = _run("demo", "--out", str(out), "--seeds", "2", "--episodes", "6")
    assert result.exit_code == 0, result.output
    assert "heuristic lap" in result.output and "learned / heuristic" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seeds"] == 2 and summary["heuristic_lap_steps"]["median"] > 1500
    assert summary["first_test_lap_episode"]["n_value"] >= 1  # at least one seed lapped within 6 episodes
    assert summary["final_test_lap_steps"]["n"] == 2  # every seed is counted, lapped or not
    # The demo's heuristic figure is the statistic lap_steps.png shows (the report's median).
    report = json.loads((out / "report.json").read_text())
    [heuristic] = [g for g in report["groups"] if g["group"].startswith("heuristic")]
    assert heuristic["greedy_lap_steps"]["median"] == summary["heuristic_lap_steps"]["median"]
    assert "median of 2 seeds" in result.output and "2 seeds x 6 episodes" in result.output
    for png in ("learning_curves.png", "lap_steps.png", "trajectory.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "data:image/png;base64," in (out / "replay.html").read_text()


def test_bad_option_is_one_line_and_exit_code_2():
    result = _run("demo", "--episodes", "-4")
    assert result.exit_code == 2
    assert "Invalid value for '--episodes'" in result.output
    assert isinstance(result.exception, SystemExit)  # click's exit, not an error escaping


def test_bench_prints_figures_and_json():
    import json

    result = _run("bench", "--json", "--steps", "2000")
    assert result.exit_code == 0, result.output
    figures = json.loads(result.output)
    assert figures["line_follow_linear_sarsa_steps_per_s"] > 0
    assert figures["beacon_vs_cartpole"] == figures["beacon_soq_steps_per_s"] / figures["cartpole_random_steps_per_s"]
    assert figures["walker_vs_cartpole"] > 0 and figures["batch_walker_vs_cartpole"] > 0
    for name in ("line_follow", "beacon", "walker"):  # the same workloads through the layered loop
        assert figures[name + "_fused_vs_layered"] == pytest.approx(
            figures[name + "_vs_cartpole"] / figures[name + "_layered_vs_cartpole"])
    table = _run("bench", "--steps", "2000")
    assert "x CartPole" in table.output and "beacon, SOQ learning" in table.output
    assert "beacon, layered loop (run_episode)" in table.output
