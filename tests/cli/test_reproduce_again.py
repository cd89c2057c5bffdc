"""A reproduction run again into its folder: the runs its database holds complete are
skipped, the others run, and its report is of its own runs alone."""

import json

from cli_support import run_process

from brickrl.experiments.runs.results import ResultsDB


def _ran(*args):
    done = run_process(*args)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def _runs(db_path):
    db = ResultsDB(str(db_path))
    try:
        return [(r["config"], r["status"]) for r in db.runs()]
    finally:
        db.close()


def test_vamplew_line_again_skips_what_is_complete_and_adds_another_protocol(tmp_path):
    line = ("reproduce", "vamplew-line", "--seeds", 1, "--episodes", 1, "--json", "--out", tmp_path / "line")
    first = _ran(*line)
    db = tmp_path / "line" / "results.db"
    ran = _runs(db)
    assert len(ran) == 5 and {s for _, s in ran} == {"complete"}  # the heuristic and 4 variants
    again = _ran(*line)
    assert _runs(db) == ran
    assert "5 of 5 runs are already complete in" in again.stderr
    assert json.loads(again.stdout) == json.loads(first.stdout)
    paper = _ran(*line, "--protocol", "paper")
    assert "1 of 5 runs are already complete in" in paper.stderr  # the heuristic's
    added = _runs(db)[len(ran):]
    # The heuristic's run is the same under both protocols: only the 4 variants run again.
    assert len(added) == 4 and {c["test_after"] for c, _ in added} == {"improvement"}
    report = json.loads((tmp_path / "line" / "report.json").read_text())
    assert sum(g["runs"] for g in report["groups"]) == 5
    assert json.loads(paper.stdout)["protocol"] == "paper"


def test_soq_beacon_again_runs_only_the_seeds_it_lacks(tmp_path):
    beacon = ("reproduce", "soq-beacon", "--episodes", 20, "--json", "--out", tmp_path / "beacon")
    _ran(*beacon, "--seeds", 1)
    db = tmp_path / "beacon" / "results.db"
    ran = _runs(db)
    two = _ran(*beacon, "--seeds", 2)
    added = _runs(db)[len(ran):]
    assert _runs(db)[:len(ran)] == ran and len(added) == len(ran) and {c["seed"] for c, _ in added} == {1}
    assert json.loads(two.stdout)["seeds"] == 2
