"""Every experiment command on a tiny budget, and the bad inputs users make."""

import json

from click.testing import CliRunner

from brickrl.cli import main


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _one_line_error(result, text):
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and text in lines[0], result.output


def test_tasks_and_agents():
    assert "line-follow" in _run("tasks").output and "beacon" in _run("tasks").output
    assert "heuristic" in _run("agents").output


def test_train_evaluate_report(tmp_path):
    run = tmp_path / "run"
    result = _run("train", "beacon", "--agent", "soq", "--episodes", 3, "--seed", 2, "--out", run,
                  "--param", "alpha=0.3", "--param", "task.heading_bins=9", "--db", tmp_path / "r.db")
    assert result.exit_code == 0, result.output
    assert json.loads((run / "config.json").read_text())["task_params"] == {"heading_bins": 9}
    more = _run("train", "beacon", "--agent", "soq", "--episodes", 5, "--seed", 2, "--out", run,
                "--param", "alpha=0.3", "--param", "task.heading_bins=9", "--resume")
    assert more.exit_code == 0, more.output
    assert json.loads((run / "summary.json").read_text())["train_episodes"] == 5
    evaluated = _run("evaluate", run, "--episodes", 2)
    assert evaluated.exit_code == 0 and json.loads(evaluated.output)["episodes"] == 2
    reported = _run("report", tmp_path / "r.db", "--out", tmp_path / "rep")
    assert reported.exit_code == 0 and (tmp_path / "rep" / "learning_curves.png").exists()


def test_sweep_command(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('task = "beacon"\nepisodes = 2\nseeds = 2\n[[run]]\nagent = "q-learning"\n')
    result = _run("sweep", spec, "--db", tmp_path / "r.db", "--workers", 1)
    assert result.exit_code == 0 and "2 runs: 2 complete, 0 failed" in result.output


def test_reproduce_command(tmp_path):
    result = _run("reproduce", "soq-storage", "--seeds", 1, "--episodes", 3, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["table_bytes"]["soq"] == 6012
    _one_line_error(_run("reproduce", "vamplew-lin"), "did you mean 'vamplew-line'")


def test_bad_names_values_and_files(tmp_path):
    _one_line_error(_run("train", "bacon", "--agent", "soq"), "did you mean 'beacon'")
    _one_line_error(_run("train", "beacon", "--agent", "sqo", "--out", tmp_path / "a"), "did you mean 'soq'")
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--param", "gama=0.9", "--out", tmp_path / "b"),
                    "did you mean 'gamma'")
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--param", "gamma=1.5", "--out", tmp_path / "c"),
                    "gamma must be in [0, 1], got 1.5")
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--param", "alpha", "--out", tmp_path / "d"),
                    "key=value")
    _one_line_error(_run("evaluate", tmp_path / "missing"), "run directory not found")
    _one_line_error(_run("sweep", tmp_path / "missing.toml", "--db", tmp_path / "r.db"), "not found")
    bad = tmp_path / "bad.toml"
    bad.write_text("task = [")
    _one_line_error(_run("sweep", bad, "--db", tmp_path / "r.db"), "not valid TOML")
    _one_line_error(_run("report", tmp_path / "missing", "--out", tmp_path / "rep"), "no results database")


def test_bad_reward_functions_fail_cleanly_and_leave_no_complete_result(tmp_path):
    cases = {
        "syntax.py": ("def reward(:\n", "failed to import"),
        "raises.py": ("def reward(obs, a, nxt):\n    return 1 / 0\n", "raised ZeroDivisionError"),
        "nan.py": ("def reward(obs, a, nxt):\n    return float('nan')\n", "returned nan"),
        "text.py": ("def reward(obs, a, nxt):\n    return 'good'\n", "returned 'good'"),
        "other.py": ("def something(obs, a, nxt):\n    return 1\n", "has no function 'reward'"),
    }
    for name, (source, message) in cases.items():
        path = tmp_path / name
        path.write_text(source)
        out = tmp_path / ("run-" + name)
        _one_line_error(_run("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 1,
                             "--reward", "{}:reward".format(path), "--out", out), message)
        assert not (out / "summary.json").exists()
        if (out / "status.json").exists():
            assert json.loads((out / "status.json").read_text())["status"] == "failed"
    _one_line_error(_run("train", "line-follow", "--agent", "soq", "--reward", tmp_path / "none.py:f"),
                    "reward file not found")
    _one_line_error(_run("train", "line-follow", "--agent", "soq", "--reward", "staying-alive"),
                    "unknown reward of task line-follow")


def test_a_good_reward_file_trains(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text("def reward(obs, action, nxt):\n    return 1.0 if action == 0 else -0.1\n")
    result = _run("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 2,
                  "--reward", "{}:reward".format(path), "--out", tmp_path / "run")
    assert result.exit_code == 0, result.output


def test_walker_task_through_the_cli(tmp_path):
    result = _run("train", "walker", "--agent", "linear-sarsa", "--episodes", 2, "--param", "task.encoders=true",
                  "--out", tmp_path / "w")
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "w" / "summary.json").read_text())["test_speed_mm_s"] is not None
    _one_line_error(_run("train", "walker", "--agent", "soq", "--out", tmp_path / "x"), "continuous")
    assert not (tmp_path / "x").exists()


def test_resume_reads_the_run_s_own_settings(tmp_path):
    run = tmp_path / "run"
    first = _run("train", "beacon", "--agent", "soq", "--episodes", 2, "--seed", 4, "--param", "alpha=0.3",
                 "--param", "task.heading_bins=9", "--reward", "arrival", "--out", run)
    assert first.exit_code == 0, first.output
    more = _run("train", "beacon", "--agent", "soq", "--episodes", 3, "--out", run, "--resume")
    assert more.exit_code == 0, more.output
    config = json.loads((run / "config.json").read_text())
    assert (config["seed"], config["params"], config["task_params"], config["episodes"]) == (
        4, {"alpha": 0.3}, {"heading_bins": 9}, 3)
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--episodes", 4, "--out", run, "--resume",
                         "--param", "alpha=0.5"), "other settings (params")


def test_more_mistakes_get_one_line(tmp_path):
    _one_line_error(_run("train", "line-follow", "--agent", "soq", "--reward", "forward-on-trak"),
                    "did you mean 'forward-on-track'")
    _one_line_error(_run("train", "line-follow", "--agent", "soq", "--reward", "mine.py"), "file.py:function")
    _one_line_error(_run("train", "beacon", "--agent", "heuristic", "--param", "alpha=0.1"), "no agent parameters")
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--param", "epsilon=abc"), "epsilon must be")
    _one_line_error(_run("train", "beacon", "--agent", "soq", "--db", tmp_path / "no" / "such" / "r.db"),
                    "unable to open database")
    _one_line_error(_run("reproduce", "soq-beacon", "--episodes", 3, "--out", tmp_path / "b"), "at least 10")
    _one_line_error(_run("demo", "--seeds", 0), "Invalid value for '--seeds'")
    _one_line_error(_run("bogus"), "No such command 'bogus'")
