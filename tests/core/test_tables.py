from brickrl.core import BestActionTable, QTable, from_dict
from support import raises


def test_qtable_get_set_row_and_best_value():
    t = QTable(3, 4, initial=0.5)
    t.set(1, 2, 2.0)
    assert t.get(1, 2) == 2.0 and t.get(1, 3) == 0.5
    assert t.row(1) == [0.5, 0.5, 2.0, 0.5]
    assert t.best_value(1) == 2.0 and t.best_value(0) == 0.5


def test_best_action_table_starts_empty_and_tracks_tried_actions():
    t = BestActionTable(2, 10)
    assert t.best_action(0) is None and t.value(0) == 0.0
    t.set_best(0, 9, -1.5)
    t.mark_tried(0, 9)
    t.mark_tried(0, 2)
    assert t.best_action(0) == 9 and t.value(0) == -1.5
    assert t.is_tried(0, 9) and t.is_tried(0, 2) and not t.is_tried(1, 9)
    assert t.untried(0) == [0, 1, 3, 4, 5, 6, 7, 8]


def test_best_action_table_without_mask_tries_nothing():
    t = BestActionTable(2, 3, track_tried=False)
    t.mark_tried(0, 1)
    assert t.untried(0) == [0, 1, 2]


def test_packed_sizes_at_1000_states_by_8_actions():
    # The SOQ paper's storage argument: one value and one action per state, not eight values.
    assert QTable(1000, 8).nbytes() == 32000
    assert BestActionTable(1000, 8).nbytes() == 6000
    assert BestActionTable(1000, 8, track_tried=False).nbytes() == 5000


def test_round_trips():
    q = QTable(2, 3)
    q.set(1, 1, -0.25)
    assert from_dict(q.to_dict()).values == q.values
    b = BestActionTable(3, 4)
    b.set_best(2, 3, 1.25)
    b.mark_tried(2, 0)
    c = from_dict(b.to_dict())
    assert (list(c.actions), c.values, list(c.tried)) == (list(b.actions), b.values, list(b.tried))


def test_bad_sizes_and_dicts_are_refused():
    assert "n_states" in raises(ValueError, QTable, 0, 2)
    assert "n_actions" in raises(ValueError, BestActionTable, 2, 300)
    data = QTable(2, 2).to_dict()
    data["values"] = [0.0]
    assert "values" in raises(ValueError, from_dict, data)
    data = BestActionTable(2, 2).to_dict()
    data["actions"] = [7, 255]
    assert "action" in raises(ValueError, from_dict, data)
    data["version"] = 99
    assert "version" in raises(ValueError, from_dict, data)
    assert "type" in raises(ValueError, from_dict, {"values": []})
    assert "unknown" in raises(ValueError, from_dict, {"type": "Pickle"})


def test_qtable_tried_mask_is_optional_and_part_of_the_packed_form():
    t = QTable(2, 10, track_tried=True)
    t.mark_tried(1, 9)
    t.mark_tried(1, 0)
    assert t.is_tried(1, 9) and not t.is_tried(0, 9)
    assert t.untried(1) == [1, 2, 3, 4, 5, 6, 7, 8]
    assert (t.codes(), t.layout()["track_tried"], len(t.columns())) == ("fB", True, 2)
    assert QTable(1000, 8, track_tried=True).nbytes() == 33000
    bare = QTable(2, 10)
    bare.mark_tried(1, 9)
    assert bare.untried(1) == list(range(10)) and len(bare.tried) == 0
    # Without the mask the layout, packing and dict are those of stores made before it.
    assert bare.layout() == {"type": "QTable", "n_states": 2, "n_actions": 10}
    assert (bare.codes(), len(bare.columns())) == ("f", 1)
    assert sorted(bare.to_dict()) == ["initial", "n_actions", "n_states", "type", "values", "version"]
    c = from_dict(t.to_dict())
    assert c.track_tried and list(c.tried) == list(t.tried) and c.values == t.values


def test_qtable_tried_mask_dicts_are_checked():
    data = QTable(2, 3, track_tried=True).to_dict()
    data["tried"] = [0]
    assert "tried" in raises(ValueError, from_dict, data)
    del data["tried"]
    assert "tried" in raises(ValueError, from_dict, data)
    data = QTable(2, 3).to_dict()
    data["track_tried"] = "yes"
    assert "track_tried" in raises(ValueError, from_dict, data)
