"""The classroom robot's sensor faults on the PC's robot paths, as a user meets them:
``brickrl calibrate`` and ``brickrl train`` started as processes against a fake
stock-firmware EV3 and, over the remote link, against an exported ``serve.py`` on the
fake ev3dev brick. A sensor missing from its port is one line naming it and its port
(exit code 2) before anything moves, and one that stops answering mid-run leaves a run
marked failed; an ultrasonic sensor that never hears an echo ends each episode after
``ULTRASONIC_LOST`` readings with a warning; a gyro drifting at rest after its reset
is warned about at each start. (The exported brick programs meet the same faults in
test_classroom_programs.py, the simulator in tests/sim/test_classroom_sims.py.)"""

import importlib.util
import json
import os
import subprocess
import sys
import threading

import pytest
from linkkit import TOKEN, start_entry

from brickrl.core.readings import ULTRASONIC_LOST
from brickrl.core.tasks import record

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("fakestock", os.path.join(HERE, "fakes", "fakestock.py"))
fakestock = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fakestock)

LOST_WARNING = "ultrasonic sensor 'front' read nothing {} times in a row: episode ended".format(ULTRASONIC_LOST)
DRIFT_WARNING = "gyro 'body' reads 5 deg/s at rest just after its reset: it drifts"


class Sensors:
    """The Education set's ultrasonic and gyro as the test sets them (cm None: no echo)."""

    def __init__(self, cm=25.0, rate=0):
        self.cm, self.rate = cm, rate

    def ultrasonic(self, role):
        return self.cm

    def gyro(self, role):
        return 0, self.rate

    def reset_gyro(self, role):
        pass


def _brickrl(args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "brickrl"] + args, capture_output=True, text=True, env=env,
                          timeout=timeout)


def _fake(task, unplugged=None, sensors=None):
    devices = fakestock.devices_for(record(task)["ports"])
    if unplugged:
        devices[int(unplugged[2:]) - 1] = (fakestock.NONE, None)
    return fakestock.FakeStockBrick(devices, task=task, sensors=sensors)


def _robot(fake):
    return "ev3:wifi:127.0.0.1:{}".format(fake.port)


def _rows(run):
    return [json.loads(line) for line in (run / "episodes.jsonl").read_text().splitlines()]


@pytest.mark.parametrize("task, port, role, device", [
    ("wall-follow", "in4", "ultrasonic:front", "ultrasonic"),
    ("wall-follow", "in1", "touch:front", "touch"),
    ("edge-follow", "in3", "light:front", "colour"),
])
def test_on_a_stock_ev3_a_missing_sensor_is_one_line_before_anything_moves(task, port, role, device, tmp_path):
    fake = _fake(task, unplugged=port)
    try:
        if record(task)["calibration"]:
            done = _brickrl(["calibrate", "--task", task, "--robot", _robot(fake), "--out", str(tmp_path / "c.json")])
        else:
            done = _brickrl(["train", task, "--agent", "q-learning", "--episodes", "1", "--robot", _robot(fake),
                             "--out", str(tmp_path / "run")])
    finally:
        fake.close()
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: {} robot: port {} ({}) has no EV3 {}".format(
        task, port, role, device)), done.stderr
    assert "nothing connected" in lines[0] and "Traceback" not in done.stdout + done.stderr
    assert fake.runs == [] and fake.errors == []


def test_on_a_stock_ev3_an_ultrasonic_unplugged_mid_run_fails_the_run_in_one_line(tmp_path):
    sensors = Sensors()
    fake = _fake("wall-follow", sensors=sensors)
    unplug = threading.Timer(2.0, lambda: setattr(sensors, "cm", float("nan")))  # READY_SI's "no value"
    unplug.start()
    try:
        run = tmp_path / "run"
        done = _brickrl(["train", "wall-follow", "--agent", "q-learning", "--episodes", "3", "--robot", _robot(fake),
                         "--param", "task.max_steps=400", "--out", str(run)])
    finally:
        unplug.cancel()
        fake.close()
    assert done.returncode == 2 and done.stderr.strip() == \
        "Error: no reading from the ultrasonic sensor 'front' on in4 (unplugged?)", done.stderr
    assert json.loads((run / "status.json").read_text())["status"] == "failed"
    assert not fake.moving()


def test_on_a_stock_ev3_an_ultrasonic_that_hears_nothing_ends_each_episode_with_a_warning(tmp_path):
    fake = _fake("wall-follow", sensors=Sensors(cm=None))
    try:
        run = tmp_path / "run"
        done = _brickrl(["train", "wall-follow", "--agent", "q-learning", "--episodes", "1", "--robot", _robot(fake),
                         "--param", "task.max_steps=400", "--out", str(run)])
    finally:
        fake.close()
    assert done.returncode == 0, done.stdout + done.stderr
    rows = _rows(run)
    assert [r["mode"] for r in rows] == ["train", "test"]
    assert all(r["steps"] == ULTRASONIC_LOST - 1 for r in rows)  # the reset's reading is the first of them
    assert [line for line in done.stderr.splitlines() if line.startswith(LOST_WARNING)] == \
        [done.stderr.splitlines()[0]] * 2


def test_on_a_stock_ev3_a_drifting_gyro_is_warned_about_at_each_start(tmp_path):
    fake = _fake("wall-follow", sensors=Sensors(rate=5))
    try:
        run = tmp_path / "run"
        done = _brickrl(["train", "wall-follow", "--agent", "q-learning", "--episodes", "1", "--robot", _robot(fake),
                         "--param", "task.gyro=true", "--param", "task.max_steps=5", "--out", str(run)])
    finally:
        fake.close()
    assert done.returncode == 0, done.stdout + done.stderr
    assert all(r["steps"] == 5 for r in _rows(run))  # a warning, not an end: the heading still reads
    assert sum(1 for line in done.stderr.splitlines() if line.startswith(DRIFT_WARNING)) == 2


@pytest.fixture(scope="module")
def ev3dev_folder(tmp_path_factory):
    """An exported ev3dev folder, for its ``serve.py`` (which serves any task's robot)."""
    from brickrl.experiments.export import export
    from brickrl.experiments.runs.config import RunConfig
    from brickrl.experiments.runs.trainer import train

    run = tmp_path_factory.mktemp("runs") / "run"
    train(RunConfig("wall-follow", "q-learning", episodes=1, seed=1, task_params={"max_steps": 20}), str(run),
          show_progress=False)
    out = tmp_path_factory.mktemp("brick") / "ev3"
    export(str(run), "ev3dev", str(out))
    return out


@pytest.mark.parametrize("fault", ["no wall", "drifting gyro"])
def test_over_the_remote_link_the_pc_meets_the_brick_s_faults_as_on_the_stock_path(fault, ev3dev_folder, tmp_path,
                                                                                   monkeypatch):
    # serve.py on the fake ev3dev brick: with no wall nothing echoes; or its gyro drifts 5 deg/s.
    if fault == "no wall":
        monkeypatch.delenv("FAKE_BRICK_WALL_MM", raising=False)
        params, steps, warning = ["--param", "task.max_steps=400"], ULTRASONIC_LOST - 1, LOST_WARNING
    else:
        monkeypatch.setenv("FAKE_BRICK_WALL_MM", "250")
        monkeypatch.setenv("FAKE_BRICK_GYRO_DRIFT", "5")
        params, steps, warning = ["--param", "task.gyro=true", "--param", "task.max_steps=5"], 5, DRIFT_WARNING
    script = tmp_path / "buttons.json"  # a person pressing centre to start each episode
    script.write_text(json.dumps({"buttons": [[1, ["center"]]] + [[60, ["center"]]] * 3}))
    monkeypatch.setenv("FAKE_BRICK_SCRIPT", str(script))
    server = start_entry("serve.py", ev3dev_folder, tmp_path, extra=["--task", "wall-follow"])
    try:
        run = tmp_path / "run"
        done = _brickrl(["train", "wall-follow", "--agent", "q-learning", "--episodes", "1", "--robot",
                         "remote:127.0.0.1:{}".format(server.port), "--out", str(run)] + params,
                        env=dict(os.environ, BRICKRL_TOKEN=TOKEN))
    finally:
        server.stop()
    assert done.returncode == 0, done.stdout + done.stderr
    assert [r["steps"] for r in _rows(run)] == [steps, steps]
    assert sum(1 for line in done.stderr.splitlines() if line.startswith(warning)) == 2, done.stderr
