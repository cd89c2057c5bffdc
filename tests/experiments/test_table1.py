"""Vamplew's Table 1 measures: the paper's rows, the sign of improvement, the paper protocol."""

import json

import pytest

from brickrl.experiments.papers import vamplew_table1 as table1
from brickrl.experiments.engines.batch_line_follow import supports
from brickrl.experiments.papers.reproduce import _decision, format_line, vamplew_line
from brickrl.experiments.runs.rows import EpisodeRow
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.rundir import read_rows
from brickrl.experiments.runs import schedule as test_schedule
from brickrl.experiments.runs.trainer import train


def test_table1_as_transcribed_gives_the_papers_figures():
    paper = table1.paper_rows()
    early = [r["on_track"] for r in paper if r["mode"] == "train" and r["episode"] < 12]
    assert (min(early), max(early), sum(early)) == (71, 514, 3176)
    assert table1.before_first_lap(paper, 2300) == {
        "train_lap_episode": 12, "train_lap_decisions": 2075, "on_track_before_train_lap": 3176,
        "decisions_before_train_lap": None, "test_lap_episode": 17, "test_lap_decisions": 1710,
        "test_lap_ratio": 1710 / 2300, "on_track_to_test_lap": 8803, "decisions_to_test_lap": None,
        "tests_to_test_lap": 4, "tests": 4}


def _signs(train_rows):
    """The training episodes the line follower's sign of improvement picks."""
    schedule = test_schedule.TestSchedule(_config("improvement"))
    return [r.episode for r in train_rows if schedule.feed(r).due()]


def _rows(table):
    return [EpisodeRow(r["episode"], r["mode"], 0.0, r["on_track"],
                       {"on_track_decisions": r["on_track"], "bends": r["bends"], "lap": r["lap"]}) for r in table]


def test_the_sign_of_improvement_tests_where_vamplew_did_and_three_times_more():
    train_rows = [r for r in _rows(table1.paper_rows()) if r.mode == "train"]
    signs = _signs(train_rows)
    assert signs == [1, 3, 4, 6, 8, 12, 17]
    assert {1, 4, 12, 17} <= set(signs)  # each of the paper's tests


def _config(test_after, seed=0, episodes=8):
    return RunConfig("line-follow", "linear-sarsa", episodes=episodes, seed=seed, test_after=test_after,
                     task_params={"max_steps": 600})


@pytest.mark.parametrize("seed", [0, 1])
def test_the_paper_protocol_tests_after_signs_only_and_the_same_seed_gives_the_same_run(tmp_path, seed):
    runs = {}
    for name, test_after in (("every", "every"), ("paper", "improvement"), ("again", "improvement")):
        train(_config(test_after, seed), str(tmp_path / name), show_progress=False)
        runs[name] = read_rows(str(tmp_path / name))
    tests = [r for r in runs["paper"] if r.mode == "test"]
    assert 0 < len(tests) < sum(1 for r in runs["every"] if r.mode == "test") == 8
    assert runs["paper"] == runs["again"]
    train_rows = [r for r in runs["paper"] if r.mode == "train"]
    assert [r.episode for r in tests] == _signs(train_rows)
    # Training is the same whichever tests run (a test does not learn, and has its own generators).
    assert [r for r in runs["every"] if r.mode == "train"] == train_rows


def test_a_resumed_paper_protocol_run_tests_where_the_unbroken_one_did(tmp_path):
    train(_config("improvement", 1, episodes=8), str(tmp_path / "whole"), show_progress=False)
    train(_config("improvement", 1, episodes=4), str(tmp_path / "part"), show_progress=False)
    train(_config("improvement", 1, episodes=8), str(tmp_path / "part"), resume=True, show_progress=False)
    assert read_rows(str(tmp_path / "part")) == read_rows(str(tmp_path / "whole"))


def test_what_the_paper_protocol_refuses():
    with pytest.raises(ValueError, match="test_every is for test_after=every"):
        RunConfig("line-follow", "linear-sarsa", test_every=2, test_after="improvement").check()
    with pytest.raises(ValueError, match="test_after must be one of"):
        RunConfig("line-follow", "linear-sarsa", test_after="sometimes").check()
    from brickrl.experiments.runs.run import Run

    with pytest.raises(ValueError, match="the beacon task"):
        Run(RunConfig("beacon", "soq", test_after="improvement"))
    assert supports(_config("every")) and not supports(_config("improvement"))


def test_vamplew_line_reports_table1_and_renders_from_its_json(tmp_path):
    result = vamplew_line(seeds=2, episodes=3, out_dir=str(tmp_path / "line"), workers=2, protocol="paper",
                          surface_margin=150.0)
    assert result["protocol"] == "paper" and result["task_options"] == {"surface_margin": 150.0}
    assert 1500 < result["floor_lap_decisions"] < 1510 and result["decision_ms"] == 30
    ms, floor = _decision({"timing": "ev3dev"})  # a drive command (6 ms) and two reads (1 ms each)
    assert ms == 38 and floor == pytest.approx(result["floor_lap_decisions"] * 30 / 38)
    paper = result["variants"]["paper"]
    assert paper["config"]["test_after"] == "improvement"
    assert paper["config"]["task_params"]["surface_margin"] == 150.0
    for table in paper["table1"]:
        assert set(table[0]) == {"episode", "mode", "decisions", "on_track", "bends", "lap"}
        assert [r["episode"] for r in table if r["mode"] == "train"] == [0, 1, 2]
        assert all(0 <= r["on_track"] <= r["decisions"] for r in table)
    assert set(paper["before_first_lap_stats"]) == set(table1.FIGURES)
    saved = json.loads(json.dumps(result))
    text = format_line(saved, 1)
    assert text == format_line(result, 1)
    assert "Table 1 beside seed 1 of paper (tests after signs of improvement)" in text and "3,176" in text and "1,507 decisions of 30 ms" in text
    with pytest.raises(ValueError, match="unknown protocol 'papers'"):
        vamplew_line(seeds=1, episodes=1, out_dir=str(tmp_path / "bad"), protocol="papers")
    with pytest.raises(ValueError, match="timing"):
        vamplew_line(seeds=1, episodes=1, out_dir=str(tmp_path / "bad"), timing="fast")
    assert not (tmp_path / "bad").exists()
