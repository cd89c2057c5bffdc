"""The figures of the agents, simulator and storage pages follow what they measure: the
derived values compute what their pages say, the core-speed table divides by its
reference, and the toy-grid challenger study gives its file's seeds again
(``tools/figures.py``, ``tools/figure_views.py``)."""

import os

import pytest

from tools.figure_views import DERIVED, core_speed
from tools.figures import FIGURES_DIR, _grid_challenger, inline_value, load

from .docpages import ROOT


def _text(agent, minutes, full, paper):
    return {"agent": agent, "minutes": minutes, "full_minutes": full, "paper_minutes": paper}


def test_the_lejos_refresh_distance_is_the_farthest_seed_of_any_file():
    off = DERIVED["lejos-off"]
    small = {"runs": [{"lejos_text": [_text("soq", 0.87, 1.07, 1), _text("q-learning", 5.0, 7.7, 8)]}]}
    large = {"runs": [{"lejos_text": [_text("soq", 1.02, 1.05, 1)]}, {"lejos_text": [_text("soq", 1.01, 1.2, 1)]}]}
    assert off(["soq", "minutes"], small, large) == pytest.approx(13)
    assert off(["soq", "minutes"], large) == pytest.approx(2)
    assert off(["soq", "full_minutes"], large) == pytest.approx(20)
    assert off(["q-learning", "minutes"], small) == pytest.approx(37.5)


def test_where_the_untried_values_lie_is_read_from_the_checkpoint_named():
    untried = DERIVED["coverage-untried"]
    result = {"distance_bins": 40, "untried": [
        {"never_by_distance": {"0": 3, "30": 1}, "untried_by_visits": {"1": 5, "5-19": 7}},
        {"never_by_distance": {"0": 2, "17": 1, "4": 6}, "untried_by_visits": {"1": 4, "2-4": 6, "20+": 1}}]}
    assert [untried(["1", key], result) for key in ("bins", "distance", "few", "all")] == [18, 45.0, 10, 11]
    assert [untried(["0", key], result) for key in ("bins", "few", "all")] == [31, 5, 12]


def test_a_wrong_derived_argument_is_one_error_naming_the_figure():
    doc = {"figure": "soq-table-coverage", "result": {"distance_bins": 40, "untried": []}}
    with pytest.raises(ValueError, match="derived figure =coverage-untried:0:bins of soq-table-coverage failed"):
        inline_value([doc], "=coverage-untried:0:bins")


def test_the_core_speed_table_divides_each_interpreter_by_its_own_reference():
    ref = "rng draws (reference)"
    doc = {"result": {"reference": ref, "order": [ref, "soq 1000x8"], "micropython": {ref: 200.0, "soq 1000x8": 50.0},
                      "cpython": {"soq 1000x8": 300.0, ref: 1000.0}}}
    rows = core_speed(doc).split("\n")[2:]
    assert rows == ["| rng draws (reference) | 1,000 | 200 | 1.00 | 1.00 |", "| soq 1000x8 | 300 | 50 | 0.30 | 0.25 |"]
    doc["result"]["micropython"] = None  # no micropython executable: CPython's column only
    assert core_speed(doc).split("\n")[3] == "| soq 1000x8 | 300 | - | 0.30 | - |"


def test_the_grid_challenger_study_gives_its_files_first_seeds_again():
    kept = load("grid-challenger", os.path.join(ROOT, FIGURES_DIR))["result"]
    again = _grid_challenger(seeds=2)
    assert again["shortest_path"] == kept["shortest_path"]
    for label, row in again["rows"].items():
        assert row["per_seed"] == kept["rows"][label]["per_seed"][:2], label
        assert row["shortest"] == sum(row["per_seed"])
