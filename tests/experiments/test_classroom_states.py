"""What the classroom tasks' agents learn over: wall-follow's tabular state is the
reading alone (and the heading with the gyro), the previous reading binned only when
asked; linear agents still see both readings; and an exported program keeps the
same state."""

import json

import pytest

from brickrl.core.encoding import encoding_spec
from brickrl.experiments.export import export
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.trainer import train


def _view(agent, **params):
    return Run(RunConfig("wall-follow", agent, episodes=1, task_params=params)).view


def test_wall_follow_s_tabular_state_is_the_reading_alone():
    view = _view("q-learning")
    assert view.size == 7
    assert view.encode([0.0, 0.45]) == view.encode([0.0, -0.45]) != view.encode([0.3, -0.45])
    assert _view("q-learning", previous_bins=7).size == 49
    with_gyro = _view("sarsa", gyro=True)
    assert with_gyro.size == 49 and with_gyro.encode([0.0, 0.4, 0.3]) != with_gyro.encode([0.0, 0.4, -0.3])


def test_linear_agents_see_both_readings():
    view = _view("linear-sarsa")
    assert view.size == 2 and view.encode([0.1, -0.2]) == [0.1, -0.2]


def test_previous_bins_is_for_tabular_runs_only():
    with pytest.raises(ValueError, match="previous_bins is for tabular runs"):
        _view("linear-sarsa", previous_bins=7)


def test_per_reading_bins_are_one_count_per_reading():
    spec = encoding_spec({"bins": 5}, True, n_features=2, bins=[5, 1])
    assert spec["size"] == 5 and [p["bins"] for p in spec["index"]["parts"]] == [5, 1]
    with pytest.raises(ValueError, match="one count per reading"):
        encoding_spec({"bins": 5}, True, n_features=3, bins=[5, 1])


def test_the_exported_program_keeps_the_reading_alone_state(tmp_path):
    run = tmp_path / "run"
    train(RunConfig("wall-follow", "q-learning", episodes=1, seed=1, task_params={"max_steps": 20}), str(run),
          show_progress=False)
    export(str(run), "pybricks", str(tmp_path / "brick"))
    program = json.loads((tmp_path / "brick" / "program.json").read_text())
    assert program["encoding"]["size"] == 7
    assert [p["bins"] for p in program["encoding"]["index"]["parts"]] == [7, 1]
