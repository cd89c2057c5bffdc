"""A reproduction run again into its folder: the runs its database holds complete are
skipped, the others run, and its report is of its own runs alone."""

import json

from cli_support import run_process

from brickrl.experiments.runs.results import ResultsDB


def _runs(db_path):
    db = ResultsDB(str(db_path))
    try:
        return [(r["config"], r["status"]) for r in db.runs()]
    finally:
        db.close()


def test_vamplew_line_again_skips_what_is_complete_and_adds_another_protocol(tmp_path):
    line = ("reproduce", "vamplew-line", "--seeds", 1, "--episodes", 1, "--json", "--out", tmp_path / "line")
    code, first = run_process(*line)
    assert code == 0, first
    db = tmp_path / "line" / "results.db"
    ran = _runs(db)
    assert len(ran) == 5 and {s for _, s in ran} == {"complete"}  # the heuristic and 4 variants
    code, again = run_process(*line)
    assert code == 0, again
    assert _runs(db) == ran and json.loads(again) == json.loads(first)
    code, paper = run_process(*line, "--protocol", "paper")
    assert code == 0, paper
    added = _runs(db)[len(ran):]
    # The heuristic's run is the same under both protocols: only the 4 variants run again.
    assert len(added) == 4 and {c["test_after"] for c, _ in added} == {"improvement"}
    report = json.loads((tmp_path / "line" / "report.json").read_text())
    assert sum(g["runs"] for g in report["groups"]) == 5
    assert json.loads(paper)["protocol"] == "paper"


def test_soq_beacon_again_runs_only_the_seeds_it_lacks(tmp_path):
    beacon = ("reproduce", "soq-beacon", "--episodes", 20, "--json", "--out", tmp_path / "beacon")
    code, one = run_process(*beacon, "--seeds", 1)
    assert code == 0, one
    db = tmp_path / "beacon" / "results.db"
    ran = _runs(db)
    code, two = run_process(*beacon, "--seeds", 2)
    assert code == 0, two
    added = _runs(db)[len(ran):]
    assert _runs(db)[:len(ran)] == ran and len(added) == len(ran) and {c["seed"] for c, _ in added} == {1}
    assert json.loads(two)["seeds"] == 2
