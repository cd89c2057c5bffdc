"""The classroom tasks' exported brick programs (``brickrl export``) on the interpreters
bricks run, against the fake brick: ``main.py`` under LEGO's EV3 MicroPython (the
v1.11 32-bit core) over the fake Pybricks modules, and the ev3dev folder under CPython
3.5.3 over the real python-ev3dev2 on a fake sysfs. Each compiles, imports, calibrates
where the task needs it, learns two episodes and quits; a sensor missing from its port
is one line naming it, its port and the task, exit code 2."""

import json
import os
import subprocess
import tempfile

import pytest
from hwkit import FAKE_LIBS, FAKES, HERE
from interpreters import micropython_v111, python35

from brickrl.core.tasks import names, record
from brickrl.experiments.export import export
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.trainer import train

HARNESS = os.path.join(FAKES, "ev3dev_harness.py")
CALIBRATE = [[1, ["center"], 300], [1, ["center"], 0]]  # on the paper, then on the line
STEPS = 25
TASKS = ("edge-follow", "wall-follow")
TARGETS = ("pybricks", "ev3dev")


def _cases(tasks):
    return [pytest.param(task, target, marks=pytest.mark.skipif(task not in names(), reason="{} is not on this "
                                                                                            "branch".format(task)))
            for task in tasks for target in TARGETS]


CASES = _cases(TASKS)


@pytest.fixture(scope="module")
def ev3dev2_source(tmp_path_factory):
    import shutil

    import ev3dev2

    out = tmp_path_factory.mktemp("ev3dev2src")
    shutil.copytree(os.path.dirname(ev3dev2.__file__), str(out / "ev3dev2"),
                    ignore=shutil.ignore_patterns("__pycache__"))
    return str(out)


def _folder(task, target, tmp_path, agent="linear-sarsa", **params):
    run = tmp_path / "run"
    train(RunConfig(task, agent, episodes=1, seed=2, task_params=dict({"max_steps": 40}, **params)), str(run),
          show_progress=False)
    out = tmp_path / "brick"
    export(str(run), target, str(out))
    return out


def _start(target, folder, script, source, unplugged="", wall_mm="250", drift="0"):
    path = folder.parent / "script.json"
    path.write_text(json.dumps({"buttons": script}))
    env = dict(os.environ, FAKE_BRICK_SCRIPT=str(path), FAKE_BRICK_LOG=str(folder.parent / "brick.log"),
               FAKE_BRICK_UNPLUGGED=unplugged, FAKE_BRICK_GYRO_DRIFT=drift,
               MICROPYPATH=":".join([".", FAKES, FAKE_LIBS]), PYTHONPATH=":".join([source or "", FAKES, HERE]))
    if wall_mm is not None:
        env["FAKE_BRICK_WALL_MM"] = wall_mm
    if target == "pybricks":
        args = [micropython_v111(), "main.py"]
    else:
        sysfs = tempfile.mkdtemp(dir=str(folder.parent))  # a fresh tree for each run
        args = [python35(), HARNESS, str(folder), os.path.join(sysfs, "class")]
    return subprocess.run(args, cwd=str(folder), env=env, capture_output=True, text=True, timeout=600)


def _with_agent(cases, agent):
    return [pytest.param(*c.values, agent, marks=c.marks) for c in cases]


@pytest.mark.parametrize("task, target, agent", _with_agent(CASES, "linear-sarsa") +
                         _with_agent(_cases(("wall-follow",)), "q-learning"))
def test_the_exported_program_learns_two_episodes(task, target, agent, tmp_path, ev3dev2_source):
    # (q-learning: the wall follower's tabular state bins the reading alone, parts of 7 and 1 bins)
    folder = _folder(task, target, tmp_path, agent)
    script = list(CALIBRATE) if record(task)["calibration"] else []
    for _ in range(2):
        script += [[2, ["center"]], [STEPS, ["center"]]]
    done = _start(target, folder, script + [[2, ["down"]]], ev3dev2_source)
    assert done.returncode == 0, done.stdout + done.stderr
    rows = [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines()]
    assert [r["episode"] for r in rows] == [2, 3] and all(r["saved_bytes"] > 0 for r in rows)
    assert all(0 < r["steps"] <= STEPS for r in rows)


@pytest.mark.parametrize("task, target", CASES)
def test_a_sensor_missing_from_its_port_is_one_line_and_exit_2(task, target, tmp_path, ev3dev2_source):
    folder = _folder(task, target, tmp_path)
    ports = record(task)["ports"]
    group = "ultrasonic" if "ultrasonic" in ports else "lights"
    role, port = sorted(ports[group].items())[0]
    unplugged = "S" + port[2:] if target == "pybricks" else port
    done = _start(target, folder, [], ev3dev2_source, unplugged=unplugged)
    what = {"ultrasonic": "ultrasonic", "lights": "colour"}[group]
    line = "brickrl {}: no EV3 {} sensor {!r} on port {}: plug it in there, or give its port".format(
        task, what, role, port)
    shown = done.stdout + done.stderr  # (the v1.11 core prints to stderr)
    assert done.returncode == 2 and line in shown.splitlines(), shown
    assert "Traceback" not in shown


@pytest.mark.parametrize("task, target", _cases(("wall-follow",)))
def test_an_ultrasonic_that_never_hears_an_echo_ends_each_episode_with_a_warning(task, target, tmp_path,
                                                                                 ev3dev2_source):
    from brickrl.core.readings import ULTRASONIC_LOST

    folder = _folder(task, target, tmp_path, max_steps=400)
    script = [[2, ["center"]], [60, ["down"]]]  # "down" is no stop: the episode has to end by itself
    done = _start(target, folder, script, ev3dev2_source, wall_mm=None)  # no wall: nothing echoes
    shown = done.stdout + done.stderr
    assert done.returncode == 0, shown
    rows = [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines()]
    assert rows[0]["steps"] == ULTRASONIC_LOST - 1 and not rows[0]["stopped"]  # the first read is the reset's
    assert "ultrasonic sensor 'front' read nothing {} times in a row: episode ended".format(ULTRASONIC_LOST) in shown


@pytest.mark.parametrize("task, target", _cases(("wall-follow",)))
def test_the_gyro_is_read_reset_at_each_start_and_a_drifting_one_warned_about(task, target, tmp_path,
                                                                              ev3dev2_source):
    folder = _folder(task, target, tmp_path, gyro=True)
    script = [[2, ["center"]], [STEPS, ["center"]], [2, ["down"]]]
    still = _start(target, folder, script, ev3dev2_source)
    assert still.returncode == 0 and "drifts" not in still.stdout + still.stderr, still.stdout + still.stderr
    drifting = _start(target, folder, script, ev3dev2_source, drift="5")
    shown = drifting.stdout + drifting.stderr
    assert drifting.returncode == 0, shown
    assert "gyro 'body' reads 5 deg/s at rest just after its reset: it drifts" in shown
    rows = [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines()]
    assert len(rows) == 2 and all(r["steps"] == STEPS for r in rows)
