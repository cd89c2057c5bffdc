"""Training into a folder that already holds a run: refused with how to go on; a
finished run resumed is left as it was; ``--restart`` starts afresh, safely."""

import hashlib
import json

from brickrl.experiments.runs.lock import lock_dir
from brickrl.experiments.runs.rundir import read_rows
from cli_support import one_line_error, run_cli

TRAIN = ("train", "line-follow", "--agent", "sarsa", "--param", "task.max_steps=80")


def _files(run):
    return {str(p.relative_to(run)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(run.rglob("*")) if p.is_file()}


def test_a_second_train_says_how_to_resume_or_restart_and_restart_starts_afresh(tmp_path):
    run = tmp_path / "run"
    assert run_cli(*TRAIN, "--episodes", 3, "--out", run).exit_code == 0
    before = _files(run)
    one_line_error(run_cli(*TRAIN, "--episodes", 3, "--out", run),
                   "already holds a run (complete, 3 training episodes); continue it with --resume, or start it "
                   "afresh with --restart")
    # Resumed, a finished run says so and changes nothing.
    result = run_cli(*TRAIN, "--episodes", 3, "--out", run, "--resume")
    assert result.exit_code == 0 and "is complete (3 training episodes); nothing was changed" in result.output
    assert _files(run) == before
    one_line_error(run_cli(*TRAIN, "--episodes", 2, "--out", run, "--resume"), "cannot undo them")
    assert _files(run) == before
    # A restart that cannot be set up (an unknown agent option) leaves the old run whole.
    one_line_error(run_cli(*TRAIN, "--episodes", 2, "--out", run, "--restart", "--param", "no_such=1"), "no_such")
    assert _files(run) == before
    # While another writer holds it, nothing is deleted.
    with lock_dir(str(run)):
        one_line_error(run_cli(*TRAIN, "--episodes", 2, "--out", run, "--restart"), "is being written by")
    assert _files(run) == before
    result = run_cli(*TRAIN, "--episodes", 2, "--seed", 4, "--out", run, "--restart")
    assert result.exit_code == 0, result.output
    assert json.loads((run / "config.json").read_text())["seed"] == 4
    assert len([r for r in read_rows(str(run)) if r.mode == "train"]) == 2
    one_line_error(run_cli(*TRAIN, "--out", run, "--restart", "--resume"), "give one of them")


def test_restart_never_deletes_what_brickrl_did_not_write(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "config.json").write_text("{}")
    (folder / "thesis.tex").write_text("years of work")
    one_line_error(run_cli(*TRAIN, "--episodes", 1, "--out", folder, "--restart"), "thesis.tex")
    assert (folder / "thesis.tex").read_text() == "years of work" and (folder / "config.json").exists()


def test_a_folder_left_with_part_of_a_run_but_no_settings_is_not_trained_into_blindly(tmp_path):
    run = tmp_path / "run"
    assert run_cli(*TRAIN, "--episodes", 2, "--out", run).exit_code == 0
    (run / "config.json").unlink()  # as a restart cut short between its deletions leaves it
    one_line_error(run_cli(*TRAIN, "--episodes", 2, "--out", run), "holds part of a run but no config.json")
    assert run_cli(*TRAIN, "--episodes", 2, "--out", run, "--restart").exit_code == 0


def test_a_folder_of_someone_elses_files_is_named_as_not_a_run(tmp_path):
    folder = tmp_path / "foreign"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    one_line_error(run_cli(*TRAIN, "--episodes", 1, "--out", folder),
                   "is not a run directory: it holds other files (notes.txt); give another --out")
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]


def test_a_run_of_another_task_is_named_not_offered_a_resume(tmp_path):
    run = tmp_path / "run"
    assert run_cli("train", "wall-follow", "--agent", "q-learning", "--episodes", 1, "--out", run).exit_code == 0
    one_line_error(run_cli("train", "edge-follow", "--agent", "q-learning", "--episodes", 1, "--out", run),
                   "holds a run of wall-follow with q-learning (complete, 1 training episode), not of edge-follow "
                   "with q-learning: give another --out, or --restart to delete it")
