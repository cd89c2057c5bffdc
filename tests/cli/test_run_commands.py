"""Every experiment command on a tiny budget, and the bad inputs users make."""

import json

from cli_support import one_line_error, run_cli

from brickrl.experiments.runs.results import ResultsDB


def test_tasks_and_agents():
    assert "line-follow" in run_cli("tasks").output and "beacon" in run_cli("tasks").output
    robots = run_cli("tasks").output.split("simulated robots")[1]
    assert "vamplew    for reproducing Vamplew" in robots and "roverbot   for classes (the default)" in robots
    assert "heuristic" in run_cli("agents").output


def test_train_evaluate_report(tmp_path):
    run = tmp_path / "run"
    result = run_cli("train", "beacon", "--agent", "soq", "--episodes", 3, "--seed", 2, "--out", run,
                  "--param", "alpha=0.3", "--param", "task.heading_bins=9", "--db", tmp_path / "r.db")
    assert result.exit_code == 0, result.output
    assert json.loads((run / "config.json").read_text())["task_params"] == {"heading_bins": 9}
    more = run_cli("train", "beacon", "--agent", "soq", "--episodes", 5, "--seed", 2, "--out", run,
                "--param", "alpha=0.3", "--param", "task.heading_bins=9", "--resume")
    assert more.exit_code == 0, more.output
    assert json.loads((run / "summary.json").read_text())["train_episodes"] == 5
    evaluated = run_cli("evaluate", run, "--episodes", 2)
    assert evaluated.exit_code == 0 and json.loads(evaluated.output)["episodes"] == 2
    reported = run_cli("report", tmp_path / "r.db", "--out", tmp_path / "rep")
    assert reported.exit_code == 0 and (tmp_path / "rep" / "learning_curves.png").exists()


def test_sweep_command(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('task = "beacon"\nepisodes = 2\nseeds = 2\n[[run]]\nagent = "q-learning"\n')
    result = run_cli("sweep", spec, "--db", tmp_path / "r.db", "--workers", 1)
    assert result.exit_code == 0 and "2 runs: 2 complete, 0 failed" in result.output
    # Run again into the same database: nothing is run twice, and it says so.
    again = run_cli("sweep", spec, "--db", tmp_path / "r.db", "--workers", 1)
    assert again.exit_code == 0 and "2 already complete in the database, skipped" in again.output
    db = ResultsDB(str(tmp_path / "r.db"))
    assert len(db.runs()) == 2
    db.close()
    reported = run_cli("report", tmp_path / "r.db", "--out", tmp_path / "rep")
    assert reported.exit_code == 0
    [group] = json.loads((tmp_path / "rep" / "report.json").read_text())["groups"]
    assert group["seeds"] == 2 and group["runs"] == 2


def test_reproduce_command(tmp_path):
    result = run_cli("reproduce", "soq-storage", "--seeds", 1, "--episodes", 3, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["table_bytes"]["soq"] == 6012
    one_line_error(run_cli("reproduce", "vamplew-lin"), "did you mean 'vamplew-line'")


def test_reproduce_vamplew_line_protocol_timing_and_table1_options(tmp_path):
    result = run_cli("reproduce", "vamplew-line", "--seeds", 1, "--episodes", 2, "--protocol", "paper",
                     "--timing", "pybricks", "--table1", 0, "--out", tmp_path / "line")
    assert result.exit_code == 0, result.output
    assert "tests after signs of improvement (paper); robot=vamplew, surface_margin=50.0, timing=pybricks" \
        in result.output
    assert "Table 1 beside seed 0 of paper (tests after signs of improvement)" in result.output
    line = ("reproduce", "vamplew-line", "--seeds", 1, "--episodes", 1, "--out", tmp_path / "bad")
    one_line_error(run_cli(*line, "--protocol", "vamplew"), "unknown protocol 'vamplew'")
    one_line_error(run_cli(*line, "--timing", "ev3"), "did you mean 'ev3dev'")
    one_line_error(run_cli(*line, "--surface-margin", 20), "task option surface_margin must be in [50.0, 500.0]")
    one_line_error(run_cli(*line, "--table1", 1), "--table1 1 is not one of the 1 seeds")
    one_line_error(run_cli(*line, "--robot", "vampire"), "did you mean 'vamplew'")
    one_line_error(run_cli("reproduce", "soq-storage", "--protocol", "paper"), "--protocol is for vamplew-line")
    assert not (tmp_path / "bad").exists()


def test_bad_names_values_and_files(tmp_path):
    one_line_error(run_cli("train", "bacon", "--agent", "soq"), "did you mean 'beacon'")
    one_line_error(run_cli("train", "beacon", "--agent", "sqo", "--out", tmp_path / "a"), "did you mean 'soq'")
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--param", "gama=0.9", "--out", tmp_path / "b"),
                    "did you mean 'gamma'")
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--param", "gamma=1.5", "--out", tmp_path / "c"),
                    "gamma must be in [0, 1], got 1.5")
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--param", "alpha", "--out", tmp_path / "d"),
                    "key=value")
    one_line_error(run_cli("evaluate", tmp_path / "missing"), "run directory not found")
    one_line_error(run_cli("sweep", tmp_path / "missing.toml", "--db", tmp_path / "r.db"), "not found")
    bad = tmp_path / "bad.toml"
    bad.write_text("task = [")
    one_line_error(run_cli("sweep", bad, "--db", tmp_path / "r.db"), "not valid TOML")
    one_line_error(run_cli("report", tmp_path / "missing", "--out", tmp_path / "rep"), "no results database")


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
        one_line_error(run_cli("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 1,
                             "--reward", "{}:reward".format(path), "--out", out), message)
        assert not (out / "summary.json").exists()
        if (out / "status.json").exists():
            assert json.loads((out / "status.json").read_text())["status"] == "failed"
    one_line_error(run_cli("train", "line-follow", "--agent", "soq", "--reward", tmp_path / "none.py:f"),
                    "reward file not found")
    one_line_error(run_cli("train", "line-follow", "--agent", "soq", "--reward", "staying-alive"),
                    "unknown reward of task line-follow")


def test_a_good_reward_file_trains(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text("def reward(obs, action, nxt):\n    return 1.0 if action == 0 else -0.1\n")
    result = run_cli("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 2,
                  "--reward", "{}:reward".format(path), "--out", tmp_path / "run")
    assert result.exit_code == 0, result.output


def test_walker_task_through_the_cli(tmp_path):
    result = run_cli("train", "walker", "--agent", "linear-sarsa", "--episodes", 2, "--param", "task.encoders=true",
                  "--out", tmp_path / "w")
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "w" / "summary.json").read_text())["test_speed_mm_s"] is not None
    one_line_error(run_cli("train", "walker", "--agent", "soq", "--out", tmp_path / "x"), "continuous")
    assert not (tmp_path / "x").exists()


def test_resume_reads_the_run_s_own_settings(tmp_path):
    run = tmp_path / "run"
    first = run_cli("train", "beacon", "--agent", "soq", "--episodes", 2, "--seed", 4, "--param", "alpha=0.3",
                 "--param", "task.heading_bins=9", "--reward", "arrival", "--out", run)
    assert first.exit_code == 0, first.output
    more = run_cli("train", "beacon", "--agent", "soq", "--episodes", 3, "--out", run, "--resume")
    assert more.exit_code == 0, more.output
    config = json.loads((run / "config.json").read_text())
    assert (config["seed"], config["params"], config["task_params"], config["episodes"]) == (
        4, {"alpha": 0.3}, {"heading_bins": 9}, 3)
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--episodes", 4, "--out", run, "--resume",
                         "--param", "alpha=0.5"), "other settings (params")


def test_more_mistakes_get_one_line(tmp_path):
    one_line_error(run_cli("train", "line-follow", "--agent", "soq", "--reward", "forward-on-trak"),
                    "did you mean 'forward-on-track'")
    one_line_error(run_cli("train", "line-follow", "--agent", "soq", "--reward", "mine.py"), "file.py:function")
    one_line_error(run_cli("train", "beacon", "--agent", "heuristic", "--param", "alpha=0.1"), "no agent parameters")
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--param", "epsilon=abc"), "epsilon must be")
    one_line_error(run_cli("train", "beacon", "--agent", "soq", "--db", tmp_path / "no" / "such" / "r.db"),
                    "unable to open database")
    one_line_error(run_cli("reproduce", "soq-beacon", "--episodes", 3, "--out", tmp_path / "b"), "at least 20")
    one_line_error(run_cli("demo", "--seeds", 0), "Invalid value for '--seeds'")
    one_line_error(run_cli("bogus"), "No such command 'bogus'")
