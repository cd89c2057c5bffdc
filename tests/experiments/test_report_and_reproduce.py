import json

import pytest

from brickrl.experiments.report.plots import report
from brickrl.experiments.papers.reproduce import (
    format_beacon,
    format_line,
    format_storage,
    soq_beacon,
    soq_storage,
    vamplew_line,
)
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.trainer import train

PNG = b"\x89PNG\r\n\x1a\n"


def test_report_from_a_run_directory(tmp_path):
    train(RunConfig("beacon", "soq", episodes=3), str(tmp_path / "run"), show_progress=False)
    summary = report(str(tmp_path / "run"), str(tmp_path / "out"))
    assert summary["groups"][0]["group"].startswith("soq")
    assert (tmp_path / "out" / "learning_curves.png").read_bytes()[:8] == PNG


def test_report_refuses_what_is_not_results(tmp_path):
    with pytest.raises(ValueError, match="no results database or run directory"):
        report(str(tmp_path / "nothing"), str(tmp_path / "out"))
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(ValueError, match="neither a run directory nor a results database"):
        report(str(tmp_path / "notes.txt"), str(tmp_path / "out"))


def test_vamplew_line_reproduction_on_a_small_budget(tmp_path):
    result = vamplew_line(seeds=2, episodes=4, out_dir=str(tmp_path / "line"), workers=2)
    assert set(result["variants"]) == {"paper", "paper-on-track", "traces", "tiles"}
    assert 1500 < result["heuristic_lap_steps"] < 2700
    paper = result["variants"]["paper"]
    assert len(paper["per_seed"]) == 2 and paper["stats"]["first_test_lap_episode"]["n"] >= 1
    json.dumps(result)  # JSON-ready
    text = format_line(result)
    assert "paper-on-track" in text and "x heuristic" in text
    assert (tmp_path / "line" / "lap_steps.png").read_bytes()[:8] == PNG
    # Again into the same folder, with fewer seeds: every run is complete there, skipped.
    fewer = vamplew_line(seeds=1, episodes=4, out_dir=str(tmp_path / "line"), workers=2)
    assert fewer["variants"]["paper"]["per_seed"] == paper["per_seed"][:1]
    assert sum(g["runs"] for g in fewer["report"]["groups"]) == 5


def test_soq_beacon_and_storage_reproductions_on_a_small_budget(tmp_path):
    result = soq_beacon(seeds=2, episodes=20, out_dir=str(tmp_path / "beacon"), workers=2, test_every=5,
                        window=2)
    agents = result["agents"]
    assert agents["heuristic"]["greedy_arrival_rate"]["median"] == 1.0
    assert (agents["q-learning"]["table_bytes"], agents["soq"]["table_bytes"]) == (1002 * 8 * 4, 1002 * 6)
    assert agents["q-learning"]["flash_minutes_per_episode"] > 5 * agents["soq"]["flash_minutes_per_episode"]
    assert "steps to beacon" in format_beacon(result)
    storage = soq_storage(seeds=1, episodes=4, out_dir=str(tmp_path / "storage"))
    assert storage["table_bytes"] == {"q-learning": 32064, "soq": 6012}
    assert json.loads((tmp_path / "storage" / "soq-storage.json").read_text())["episodes"] == 4
    assert "journal" in format_storage(storage)


def test_many_groups_keep_their_panels_and_groups_without_a_lap_are_shown(tmp_path, monkeypatch):
    """Nine groups: every panel stays as tall as with one, the legend overlaps no panel,
    and lap_steps.png lists every group, those that never lapped included."""
    import matplotlib.pyplot as plt

    from brickrl.experiments.runs.results import ResultsDB

    db = ResultsDB(str(tmp_path / "r.db"))
    for alpha in (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45):
        for seed in (0, 1):
            train(RunConfig("line-follow", "sarsa", episodes=2, seed=seed, params={"alpha": alpha},
                            task_params={"max_steps": 100}), None, db, show_progress=False)
    db.close()
    figures = []
    monkeypatch.setattr(plt, "close", lambda fig=None: figures.append(fig))
    summary = report(str(tmp_path / "r.db"), str(tmp_path / "out"))
    curves, laps = figures
    renderer = curves.canvas.get_renderer()
    panels = [ax for ax in curves.axes if ax.axison]
    [legend] = [ax.get_legend() for ax in curves.axes if ax.get_legend()]
    assert len(panels) == 2 and all(ax.get_position().height * curves.get_figheight() > 3.0 for ax in panels)
    legend_box = legend.get_window_extent(renderer)
    assert not any(legend_box.overlaps(ax.get_window_extent(renderer)) for ax in panels)
    assert len(legend.get_texts()) == 9
    # No group lapped within 100 steps: all nine are on the chart, labelled as such, with their n.
    assert [g["greedy_lap_steps"]["n"] for g in summary["groups"]] == [2] * 9
    labels = [t.get_text() for t in laps.axes[0].get_yticklabels()]
    assert len(labels) == 9 and all(label.endswith("(0 of 2 succeeded)") for label in labels)
    assert sum("no seed's final test succeeded (2 seeds)" in t.get_text() for t in laps.axes[0].texts) == 9
    assert (tmp_path / "out" / "lap_steps.png").read_bytes()[:8] == PNG


def test_a_beacon_report_counts_only_seeds_whose_final_test_arrived_and_keeps_each_runs_arrival_rate(
        tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from brickrl.experiments.runs.results import ResultsDB
    from brickrl.experiments.runs.rundir import read_rows

    db = ResultsDB(str(tmp_path / "r.db"))
    runs = {}
    for seed in (0, 1, 2):
        run = str(tmp_path / "s{}".format(seed))
        runs[seed] = train(RunConfig("beacon", "q-learning", episodes=30, seed=seed, test_every=3,
                                     params={"initial": -5.0}), run, db, show_progress=False)
        runs[seed]["final"] = [r for r in read_rows(run) if r.mode == "test"][-1].metrics["arrived"]
    db.close()
    figures = []
    monkeypatch.setattr(plt, "close", lambda fig=None: figures.append(fig))
    summary = report(str(tmp_path / "r.db"), str(tmp_path / "out"))
    [group] = summary["groups"]
    # Each run's summary figures are in report.json, as the lesson reads them.
    assert [s["test_arrival_rate"] for s in group["per_seed"]] == [runs[s]["test_arrival_rate"] for s in (0, 1, 2)]
    succeeded = sum(1 for s in (0, 1, 2) if runs[s]["final"])
    # These seeds arrived in some greedy tests but not in their final one: they did not succeed.
    assert succeeded < sum(1 for s in (0, 1, 2) if runs[s]["test_arrival_rate"] > 0)
    assert group["greedy_arrived_steps"]["n_value"] == succeeded
    curves, bars = figures
    [label] = [t.get_text() for t in bars.axes[0].get_yticklabels()]
    assert label.endswith("({} of 3 succeeded)".format(succeeded))
    test_axis = [ax for ax in curves.axes if ax.get_title().endswith("greedy test")][0]
    assert test_axis.get_xlabel() == "training episode the test followed"
    assert list(test_axis.lines[0].get_xdata()) == [3, 6, 9, 12, 15, 18, 21, 24, 27, 30]


def test_a_greedy_test_that_went_backwards_is_plotted_below_zero():
    """The curves show the turned-round hack (lesson 4's backwards tests), capped only above."""
    from brickrl.experiments.tasks import task_spec

    for task in ("line-follow", "edge-follow"):
        figure = task_spec(task).test_figure
        assert figure({"progress": -1.1}) == -1.1 and figure({"progress": 2.5}) == 1.0
    assert task_spec("wall-follow").test_figure({"rounds": -0.25}) == -0.25
