"""Mistakes whose one line used to mislead, each made with ``brickrl`` started as a process."""

import json

from cli_support import one_line_process_error, run_process

from brickrl.experiments.registry import agent_names


def test_a_missing_agent_is_named_and_an_unknown_task_comes_first(tmp_path):
    done = run_process("train", "edge-follow", "--episodes", 2, cwd=tmp_path)
    one_line_process_error(done, "train needs --agent: one of " + ", ".join(agent_names()))
    one_line_process_error(run_process("train", "edgefollow", cwd=tmp_path),
                           "unknown task 'edgefollow' (did you mean 'edge-follow'?)")
    assert list(tmp_path.iterdir()) == []


def test_an_out_folder_that_is_a_file(tmp_path):
    (tmp_path / "my_reward.py").write_text("def reward(obs, action, nxt):\n    return 1.0\n")
    train = ("train", "beacon", "--agent", "soq", "--episodes", 1, "--out")
    one_line_process_error(run_process(*train, "my_reward.py", cwd=tmp_path),
                           "--out my_reward.py is a file, not a folder")
    one_line_process_error(run_process(*train, "my_reward.py/run", cwd=tmp_path),
                           "my_reward.py/run: a folder on that path is a file")
    one_line_process_error(run_process("reproduce", "soq-storage", "--out", "my_reward.py", cwd=tmp_path),
                           "--out my_reward.py is a file, not a folder")
    one_line_process_error(run_process("export", "run", "--target", "pybricks", "--out", "my_reward.py",
                                       cwd=tmp_path), "--out my_reward.py is a file, not a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my_reward.py"]


def test_a_file_where_a_run_directory_goes(tmp_path):
    done = run_process("train", "beacon", "--agent", "soq", "--episodes", 1, "--out", "run",
                       "--db", "results.db", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    commands = (("replay", "results.db", "--out", "r.html"), ("evaluate", "results.db"),
                ("reward-lab", "results.db"), ("export", "results.db", "--target", "pybricks", "--out", "e"))
    for command in commands:
        one_line_process_error(run_process(*command, cwd=tmp_path),
                               "results.db is a file; {} takes a run directory".format(command[0]))
    assert not (tmp_path / "r.html").exists() and not (tmp_path / "e").exists()


def test_a_reward_returning_numpy_numbers_trains(tmp_path):
    (tmp_path / "np_reward.py").write_text(
        "import numpy\n\n"
        "def reward(obs, action, nxt):\n"
        "    return numpy.float32(1.0) if action == 0 else numpy.int64(-1)\n\n"
        "def bad(obs, action, nxt):\n"
        "    return numpy.float32('nan')\n")
    train = ("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 2, "--out")
    done = run_process(*train, "run", "--reward", "np_reward.py:reward", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["train_episodes"] == 2
    one_line_process_error(run_process(*train, "bad", "--reward", "np_reward.py:bad", cwd=tmp_path),
                           "not a finite number")


def test_the_reward_lab_on_a_truth_rewarded_run_names_a_reward_to_give(tmp_path):
    done = run_process("train", "edge-follow", "--agent", "linear-sarsa", "--episodes", 1, "--reward", "progress",
                       "--record", "all", "--out", "run", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    one_line_process_error(run_process("reward-lab", "run", cwd=tmp_path),
                           "the lab re-scores the readings' rewards (forward-on-edge, on-edge): give one, e.g. "
                           "--reward forward-on-edge")
