"""The sentences the pages generate from figure files follow the figures: the beacon
verdict flips when the medians do, and Table 1's readings say where the paper's figure
falls (``tools/figure_views.py``)."""

from tools.figure_views import DERIVED, line_readings


def _stats(median, q1=None, q3=None):
    q1 = median if q1 is None else q1
    q3 = median if q3 is None else q3
    return {"n": 10, "n_value": 10, "n_missing": 0, "median": median, "q1": q1, "q3": q3, "ci_low": q1,
            "ci_high": q3}


def _beacon(q, untried, soq, seeds=10, episodes=1000):
    agents = {name: {"arrival_at_equal_time": st, "paper_saves": {"arrival_at_equal_time": st}}
              for name, st in (("q-learning", q), ("q-learning-untried", untried), ("soq", soq))}
    return {"seeds": seeds, "episodes": episodes, "agents": agents}


def test_the_beacon_verdict_follows_the_medians():
    verdict, claim = DERIVED["beacon-verdict"], DERIVED["beacon-claim"]
    soq_ahead = _beacon(_stats(0.6, 0.5, 0.7), _stats(0.45, 0.4, 0.5), _stats(0.65, 0.62, 0.8))
    q_ahead = _beacon(_stats(0.6, 0.57, 0.72), _stats(0.7, 0.5, 0.8), _stats(0.5, 0.38, 0.62), 12, 3000)
    assert verdict([], soq_ahead) == "SOQ is ahead, though the quartiles overlap"
    assert verdict([], q_ahead) == "Q-learning with untried-first exploration is ahead, though the quartiles overlap"
    assert verdict([], _beacon(_stats(0.9), _stats(0.9), _stats(0.2))) == "both Q-learnings are ahead"
    assert verdict(["paper-saves"], _beacon(_stats(0.5), _stats(0.5), _stats(0.5))) == "SOQ and Q-learning are level"
    assert claim([], soq_ahead, q_ahead) == "holds at 10 seeds x 1,000 episodes only (it depends on the budget)"
    assert claim([], q_ahead, q_ahead) == "holds at no budget measured"
    assert claim(["paper-saves"], soq_ahead) == "holds at every budget measured"


def _line(paper_on_track, paper_all, on_track, every):
    before = {"train_lap_episode": 12, "on_track_before_train_lap": 3176, "test_lap_episode": 17,
              "on_track_to_test_lap": paper_on_track, "decisions_to_test_lap": paper_all,
              "test_lap_decisions": 1710, "test_lap_ratio": 0.74}
    stats = dict((k, _stats(5)) for k in ("train_lap_episode", "test_lap_episode", "test_lap_ratio"))
    stats.update(on_track_before_train_lap=_stats(3000, 2000, 4000), decisions_before_train_lap=_stats(9000, 8000, 12000),
                 on_track_to_test_lap=on_track, decisions_to_test_lap=every, test_lap_decisions=_stats(1700))
    rows = [{"episode": 0, "mode": "train", "decisions": 300, "on_track": 71, "bends": 0, "lap": False}]
    return {"paper": {"before_first_lap": before, "table1": rows},
            "variants": {"paper": {"before_first_lap_stats": stats, "table1": [rows]}}}


def test_table1_readings_say_where_the_paper_falls():
    within, pace = DERIVED["readings-within"], DERIVED["pace"]
    keys = ["on_track_to_test_lap", "decisions_to_test_lap"]
    slow = _line(8803, 8803, _stats(3118, 2586, 4196), _stats(4684, 4097, 6915))
    assert within(keys, slow) == "neither reading"
    assert pace(keys[:1], slow) == "faster than"
    matched = _line(8803, 8803, _stats(8000, 6000, 9000), _stats(12000, 10000, 15000))
    assert within(keys, matched) == "the on-track reading only"
    assert pace(keys[:1], matched) == "at the pace of"
    table = line_readings({"result": slow})
    assert "| **decisions up to it** (training episodes up to and including that one) | 8,803 | 3,118 [2,586-4,196] | no |" \
        in table
    assert "| decisions before it | 3,176 | 3,000 [2,000-4,000] | yes | 9,000 [8,000-12,000] | no |" in table


def test_a_figure_that_needs_torch_refuses_before_any_figure_runs(monkeypatch, tmp_path, capsys):
    import importlib.util

    from tools import figures

    ran = []
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    monkeypatch.setattr(figures.Figure, "compute", lambda self: ran.append(self.name))
    assert figures.main(["demo", "sb3-line", "--dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: figure sb3-line needs torch and stable_baselines3: pip install torch") and \
        err.count("\n") == 1
    assert ran == [] and list(tmp_path.iterdir()) == []
