"""Sweeps under faults, as processes: a killed local sweep leaves no process behind; a
Dask worker lost for good is one line naming it and what is kept; a cluster without
workers is said to be waited for."""

import os
import signal
import subprocess
import sys
import time
import uuid

import pytest

from brickrl.experiments.runs.results import ResultsDB

BRICKRL = os.path.join(os.path.dirname(sys.executable), "brickrl")
LONG = 'task = "beacon"\nepisodes = 100000\nseeds = 2\nengine = "scalar"\n[[run]]\nagent = "soq"\n'
LEFT_WITHIN_S = 5.0


def _marked(mark):
    """Pids of the processes whose environment carries ``mark`` (the sweep's, wherever
    they were reparented)."""
    pids = []
    for name in os.listdir("/proc"):
        if name.isdigit() and int(name) != os.getpid():
            try:
                with open("/proc/{}/environ".format(name), "rb") as f:
                    if mark.encode() in f.read():
                        pids.append(int(name))
            except OSError:
                pass
    return pids


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT", "SIGKILL"])
def test_a_killed_local_sweep_leaves_no_process_behind(tmp_path, sig):
    spec = tmp_path / "spec.toml"
    spec.write_text(LONG)
    mark = uuid.uuid4().hex
    env = dict(os.environ, BRICKRL_TEST_MARK=mark)
    sweep = subprocess.Popen([BRICKRL, "sweep", str(spec), "--db", str(tmp_path / "r.db"), "--workers", "2"],
                             env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while len(_marked(mark)) < 4 and time.time() < deadline:  # the sweep, two workers, the resource tracker
            time.sleep(0.2)
        assert len(_marked(mark)) >= 3, "the sweep's workers never started"
        sweep.send_signal(getattr(signal, sig))
        sweep.wait(timeout=60)
        deadline = time.time() + LEFT_WITHIN_S
        while _marked(mark) and time.time() < deadline:
            time.sleep(0.1)
        assert _marked(mark) == [], "processes left {:.0f} s after the sweep's {}".format(LEFT_WITHIN_S, sig)
    finally:
        for pid in _marked(mark):
            os.kill(pid, signal.SIGKILL)


def test_a_terminals_ctrl_c_stops_a_sweep_in_one_line_and_keeps_its_database(tmp_path):
    """A terminal's Ctrl-C reaches the sweep and its workers (one process group): the workers
    ignore it, the client stops the sweep, fails the runs it was playing as interrupted and
    says in one line that the same command runs the rest (exit 130)."""
    spec = tmp_path / "spec.toml"
    spec.write_text(LONG)
    db = tmp_path / "r.db"
    mark = uuid.uuid4().hex
    sweep = subprocess.Popen([BRICKRL, "sweep", str(spec), "--db", str(db), "--workers", "2"],
                             env=dict(os.environ, BRICKRL_TEST_MARK=mark), stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.time() + 120
        while len(_marked(mark)) < 4 and time.time() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)  # the workers are inside their runs
        os.killpg(sweep.pid, signal.SIGINT)
        _, stderr = sweep.communicate(timeout=60)
    finally:
        for pid in _marked(mark):
            os.kill(pid, signal.SIGKILL)
    assert sweep.returncode == 130, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert lines == ["Interrupted (Ctrl-C): the runs that finished are kept in {}; the same command runs the "
                     "rest".format(db)], stderr
    db_rows = ResultsDB(str(db))
    try:
        assert [r["status"] for r in db_rows.runs()] == ["failed", "failed"]
        assert all(r["error"].startswith("interrupted") for r in db_rows.runs())
    finally:
        db_rows.close()


KILLER = "import os\ndef reward(obs, action, next_obs):\n    os._exit(1)\n"


def test_a_dask_worker_lost_for_good_is_one_line(tmp_path):
    pytest.importorskip("dask.distributed")
    (tmp_path / "killer.py").write_text(KILLER)
    spec = tmp_path / "spec.toml"
    spec.write_text('task = "line-follow"\nepisodes = 1\nseeds = 1\nreward = "killer.py:reward"\n'
                    'task_params = { max_steps = 50 }\n[[run]]\nagent = "sarsa"\n')
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0")
    done = subprocess.run([BRICKRL, "sweep", str(spec), "--db", str(tmp_path / "r.db"), "--scheduler",
                           "local-cluster", "--workers", "1"], cwd=str(tmp_path), env=env, capture_output=True,
                          text=True, timeout=300)
    errors = [line for line in done.stderr.splitlines() if line.startswith("Error:")]
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert len(errors) == 1 and "was lost for good running line-follow sarsa seed 0 (KilledWorker)" in errors[0]
    assert "kept: 0 of the 1 runs to do" in errors[0] and str(tmp_path / "r.db") in errors[0]
    db = ResultsDB(str(tmp_path / "r.db"))
    try:
        assert db.runs(status="complete") == []
    finally:
        db.close()


def test_a_dask_scheduler_without_workers_is_said_to_be_waited_for(tmp_path):
    pytest.importorskip("dask.distributed")
    scheduler_file = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen([os.path.join(os.path.dirname(sys.executable), "dask"), "scheduler",
                                  "--scheduler-file", str(scheduler_file), "--port", "0", "--no-dashboard"],
                                 cwd=str(tmp_path), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    sweep = None
    try:
        deadline = time.time() + 60
        while not scheduler_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        import json

        address = json.loads(scheduler_file.read_text())["address"]
        spec = tmp_path / "spec.toml"
        spec.write_text('task = "beacon"\nepisodes = 1\n[[run]]\nagent = "soq"\n')
        sweep = subprocess.Popen([BRICKRL, "sweep", str(spec), "--db", str(tmp_path / "r.db"), "--scheduler", address],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        line = sweep.stderr.readline()
        assert "has no workers: waiting for one" in line and address in line
    finally:
        for process in (sweep, scheduler):
            if process is not None:
                process.terminate()
                process.wait(timeout=30)
