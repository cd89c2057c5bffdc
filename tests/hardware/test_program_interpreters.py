"""The exported Pybricks program under the brick's own MicroPython (the v1.11 32-bit core
of LEGO's EV3 MicroPython) and today's, against the fake Pybricks modules: a whole
training run with saves and a journal compaction, a SIGKILL part-way, and a resume that
continues exactly as the run that was never killed (issue 12's goal)."""

import json
import os
import shutil
import signal
import subprocess
import time

import pytest
from hwkit import FAKE_LIBS, FAKES
from interpreters import micropython, micropython_v111

from brickrl.core import Random
from brickrl.core.serialize import from_dict
from brickrl.core.store import Store
from brickrl.experiments.runconfig import RunConfig
from brickrl.experiments.trainer import train
from brickrl.hardware.export import export

EPISODES = 50
STEPS = 30
PRETRAINED = 2
CALIBRATE = [[1, ["center"], 300], [1, ["center"], 0]]  # on the paper, then on the line
MICROPYTHONS = {"v1.11-32bit": micropython_v111, "micropython": micropython}


def _episodes(n, first):
    """Button presses for episodes ``first``..``first + n - 1``: each starts with the robot
    put down a little off the line (a different place each time, so that it visits many
    states and the journal grows), runs ``STEPS`` steps and is stopped; then quit."""
    script = []
    for i in range(first, first + n):
        script += [[2, ["center"], (i * 7) % 41 - 20], [STEPS, ["center"]]]
    return script + [[2, ["down"]]]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A line-follow linear Sarsa run pretrained in the simulator (2 episodes)."""
    out = tmp_path_factory.mktemp("runs") / "pre"
    train(RunConfig("line-follow", "linear-sarsa", episodes=PRETRAINED, seed=3, task_params={"max_steps": 300}),
          str(out), show_progress=False)
    return out


def _start(exe, folder, script, name):
    path = folder.parent / (name + ".json")
    path.write_text(json.dumps({"buttons": script}))
    env = dict(os.environ, FAKE_BRICK_SCRIPT=str(path), FAKE_BRICK_LOG=str(folder.parent / (name + ".log")),
               MICROPYPATH=":".join([".", FAKES, FAKE_LIBS]))
    return subprocess.Popen([exe, "main.py"], cwd=str(folder), env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _finish(proc):
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, out
    return out


def _rows(folder):
    path = folder / "episodes.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _stored(folder):
    """What the folder's store holds, read by CPython: the agent, the generator, the recovery."""
    config = json.loads((folder / "program.json").read_text())
    rng = Random(config["seed"])
    agent = from_dict(json.loads((folder / "agent.json").read_text()), rng)
    recovery = Store(str(folder / "agent.store"), agent, rng, strategy="journal").open()
    return agent, rng, recovery


@pytest.mark.parametrize("name", sorted(MICROPYTHONS))
def test_pybricks_program_trains_compacts_survives_sigkill_and_resumes_exactly(run_dir, tmp_path, name):
    exe = MICROPYTHONS[name]()
    straight, killed = tmp_path / "a" / "brick", tmp_path / "b" / "brick"
    for folder in (straight, killed):
        export(str(run_dir), "pybricks", str(folder))

    # The run that is never interrupted.
    _finish(_start(exe, straight, CALIBRATE + _episodes(EPISODES, PRETRAINED + 1), "straight"))
    rows = _rows(straight)
    assert [r["episode"] for r in rows] == list(range(PRETRAINED + 1, PRETRAINED + EPISODES + 1))
    assert all(r["saved_bytes"] > 0 and r["steps"] == STEPS and r["overruns"] == 0 for r in rows)
    snapshots = [r["episode"] for r in rows if r["snapshot"]]
    assert snapshots, "no journal compaction in {} episodes".format(EPISODES)
    agent, rng, recovery = _stored(straight)
    assert recovery.clean() and agent.episodes == PRETRAINED + EPISODES

    # The same run, killed part-way (wherever the kill lands: mid-episode or mid-save).
    proc = _start(exe, killed, CALIBRATE + _episodes(EPISODES, PRETRAINED + 1), "killed")
    deadline = time.monotonic() + 300
    while len(_rows(killed)) < EPISODES // 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before the kill"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    done, _, _ = _stored(killed)
    resumed_at = done.episodes
    assert PRETRAINED + EPISODES // 2 <= resumed_at < PRETRAINED + EPISODES

    _finish(_start(exe, killed, _episodes(PRETRAINED + EPISODES - resumed_at, resumed_at + 1), "resumed"))
    again = [r for r in _rows(killed) if r["episode"] > resumed_at]
    assert [(r["episode"], r["return"], r["steps"]) for r in again] == \
        [(r["episode"], r["return"], r["steps"]) for r in rows if r["episode"] > resumed_at]
    agent2, rng2, recovery2 = _stored(killed)
    assert recovery2.clean()
    assert agent2.to_dict() == agent.to_dict() and rng2.getstate() == rng.getstate()
    log = (killed.parent / "resumed.log").read_text()
    assert "resumed at episode {}".format(resumed_at) in log
    shutil.rmtree(str(tmp_path / "a"))
