"""The live page's data and server, without a browser: what it reads (incrementally), what it
says about a run's end, sweeps, robot and batched runs, and who may ask."""

import json
import os
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import pytest
from cli_support import one_line_error, run_cli

from brickrl.experiments.report import watch as watch_module
from brickrl.experiments.runs.rundir import atomic_json
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.trainer import train
from brickrl.experiments.report.watch import LogTail, RunFollower, SweepFollower, follower
from brickrl.experiments.report.watch_server import bind, new_token, serve

SMALL = {"max_steps": 200}


@pytest.fixture(autouse=True)
def no_poll_wait(monkeypatch):
    monkeypatch.setattr(watch_module, "POLL_S", 0.0)
    monkeypatch.setattr(watch_module, "POLICY_EVERY_S", 0.0)
    monkeypatch.setattr(watch_module, "TRACE_EVERY_S", 0.0)
    monkeypatch.setattr(watch_module, "LAB_SHARE", 1.0)


def _line(episode, mode="train"):
    return json.dumps({"episode": episode, "mode": mode, "return": 1.5, "steps": 10, "metrics": {}}) + "\n"


def test_the_log_is_read_from_where_the_last_read_stopped(tmp_path):
    log = tmp_path / "episodes.jsonl"
    tail = LogTail(str(log))
    assert not tail.poll() and tail.rows == []
    log.write_text(_line(0) + _line(1)[:20])  # the second line is being written
    assert tail.poll() and [r.episode for r in tail.rows] == [0] and tail.gen == 1
    with open(log, "a") as f:
        f.write(_line(1)[20:] + "not json\n" + _line(2).replace('"steps": 10', '"steps": 1.5'))
    assert tail.poll() and [r.episode for r in tail.rows] == [0, 1] and tail.bad == 2
    assert tail._offset == log.stat().st_size and not tail.poll()
    # A resume replaces the log (a new file, maybe shorter): it is read again, under a new gen.
    log.with_suffix(".tmp").write_text(_line(0))
    os.replace(log.with_suffix(".tmp"), log)
    assert tail.poll() and [r.episode for r in tail.rows] == [0] and tail.gen == 2 and tail.bad == 0


def test_a_run_followed_from_its_start_through_interruption_failure_and_resume(tmp_path):
    run = tmp_path / "run"
    f = RunFollower(str(run))
    state = f.state({})
    assert state["status"]["state"] == "waiting" and "run" not in state
    config = RunConfig("line-follow", "linear-sarsa", episodes=3, seed=2, task_params=SMALL)
    train(config, str(run), show_progress=False)
    state = f.state({})
    assert state["status"] == {"state": "finished", "text": "finished"}
    assert len(state["rows"]) == 6 and state["rows"][1][1] == "test" and state["run"]["figure"] == "lap progress"
    assert state["trace"]["mode"] == "test" and state["trace"]["episode"] == 2
    assert state["trace"]["data"]["policy"]["cells"] and state["mat_png"].startswith("data:image/png;base64,")
    # The page says what it has: only what it lacks comes back.
    again = f.state({"gen": state["gen"], "rows": 6, "trace": state["trace_key"], "mat": state["mat_key"]})
    assert again["rows"] == [] and "trace" not in again and "mat_png" not in again
    gen = state["gen"]
    atomic_json(str(run / "status.json"), {"status": "failed", "error": "interrupted (resume with --resume)"})
    status = f.state({})["status"]
    assert status["state"] == "interrupted" and status["text"] == (
        "interrupted (resume with brickrl train line-follow --agent linear-sarsa --out {} --resume)".format(run))
    atomic_json(str(run / "status.json"), {"status": "failed", "error": "ValueError: the reward failed"})
    assert f.state({})["status"]["text"] == "failed: ValueError: the reward failed"
    atomic_json(str(run / "status.json"), {"status": "running"})  # a process killed: its lock names no one alive
    (run / "writer.lock").write_text(json.dumps({"pid": 2 ** 22 + 12345, "host": socket.gethostname()}))
    assert f.state({})["status"]["text"].startswith("stopped without finishing (its process is gone; resume with")
    (run / "writer.lock").unlink()
    train(RunConfig("line-follow", "linear-sarsa", episodes=5, seed=2, task_params=SMALL), str(run), resume=True,
          show_progress=False)
    state = f.state({"gen": gen, "rows": 6})
    assert state["gen"] > gen and state["from"] == 0 and len(state["rows"]) == 10
    assert state["status"]["state"] == "finished" and state["trace"]["episode"] == 4


def test_a_watched_run_traces_each_test_as_it_ends_and_its_files_end_the_same(tmp_path):
    """With the default record="last", a watched run's mat shows each greedy test as it ends
    (the one before replaced); the run's files at its end are an unwatched run's."""
    from brickrl.experiments.runs.traces import list_traces

    config = RunConfig("line-follow", "linear-sarsa", episodes=4, test_every=2, seed=2, task_params=SMALL)
    seen = {"watched": [], "alone": []}
    for name in seen:
        train(config, str(tmp_path / name), show_progress=False, watched=name == "watched",
              on_rows=lambda rows, name=name: seen[name].append(list_traces(str(tmp_path / name))))
    assert seen == {"watched": [[], [("test", 1)], [("test", 1)], [("test", 3)]], "alone": [[], [], [], [("test", 3)]]}
    for name in ("episodes.jsonl", os.path.join("traces", "test-0003.jsonl.gz")):
        assert (tmp_path / "watched" / name).read_bytes() == (tmp_path / "alone" / name).read_bytes()


def test_a_watched_run_shows_its_tests_on_the_mat_before_its_first_save(tmp_path):
    """Before the store's first save the page shows each test as it ends, without a policy
    and without an error; the policy appears once the agent is saved."""
    run = tmp_path / "run"
    follower = RunFollower(str(run))
    seen = []
    config = RunConfig("line-follow", "linear-sarsa", episodes=4, test_every=2, seed=2, task_params=SMALL)

    def look(rows):
        state = follower.state({})
        seen.append((state["error"], state.get("trace", {}).get("episode"),
                     bool(state.get("trace", {}).get("data", {}).get("policy"))))

    train(config, str(run), show_progress=False, watched=True, on_rows=look)
    assert seen == [(None, None, False), (None, 1, False), (None, 1, False), (None, 3, False)]
    final = follower.state({})
    assert final["status"]["state"] == "finished" and final["trace"]["data"]["policy"]["cells"]


def test_the_reward_labs_flags_appear_for_a_hack(tmp_path, monkeypatch):
    """Vamplew's on-track reward, linear Sarsa as in the paper: the lab's detectors flag it."""
    from brickrl.experiments.papers.reproduce import PAPER_AGENT
    from brickrl.experiments.report.reward_lab import lab

    run = tmp_path / "hack"
    train(RunConfig("line-follow", "linear-sarsa", episodes=4, seed=0, params=PAPER_AGENT, reward="on-track",
                    record="all", task_params={"max_steps": 1500}), str(run), show_progress=False)
    f = RunFollower(str(run))
    monkeypatch.setattr(watch_module, "LAB_SHARE", 0.05)
    f.state({})
    f.state({})
    assert f._checked == {("test", 3)}  # the newest first; the next waits its share of the server's time
    monkeypatch.setattr(watch_module, "LAB_SHARE", 1.0)
    for _ in range(8):
        flags = f.state({})["flags"]
    expected = {(e["episode"], e["mode"], f["kind"]) for e in lab(str(run))["episodes"] for f in e["flags"]}
    assert expected, "the on-track runs of this budget should be flagged"
    found = {(f["episode"], f["mode"], f["kind"]) for f in flags}
    assert found & expected and all(isinstance(f["explanation"], str) and f["explanation"] for f in flags)


def test_a_batched_run_and_a_heuristic_run(tmp_path):
    batch = tmp_path / "batch"
    train(RunConfig("line-follow", "linear-sarsa", episodes=2, engine="batch", task_params=SMALL), str(batch),
          show_progress=False)
    state = RunFollower(str(batch)).state({})
    assert state["status"]["state"] == "finished" and len(state["rows"]) == 4 and state["run"]["engine"] == "batch"
    beacon = tmp_path / "beacon"
    train(RunConfig("beacon", "heuristic", episodes=2), str(beacon), show_progress=False)
    state = RunFollower(str(beacon)).state({})
    assert state["run"]["figure"] == "steps to beacon" and state["trace"]["data"]["policy"] is None
    assert state["trace"]["data"]["beacon"] is not None


def test_a_robot_run_shows_its_readings_and_actions_without_a_mat(tmp_path, monkeypatch):
    from brickrl.sim import LineFollowSim

    token = "watch-token-123"
    monkeypatch.setenv("BRICKRL_TOKEN", token)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen([sys.executable, "-m", "brickrl", "serve", "--sim", "line-follow", "--host",
                               "127.0.0.1", "--port", str(port)], stdout=subprocess.PIPE, text=True)
    try:
        assert "serving" in server.stdout.readline()
        cal = tmp_path / "cal.json"
        cal.write_text(json.dumps(LineFollowSim().calibration.to_dict()))
        run = tmp_path / "robot"
        result = run_cli("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 2, "--robot",
                         "remote:127.0.0.1:{}".format(port), "--out", run, "--param",
                         "task.calibration={}".format(cal), "--param", "task.max_steps=120")
        assert result.exit_code == 0, result.output
    finally:
        server.terminate()
        server.wait(10)
    state = RunFollower(str(run)).state({})
    data = state["trace"]["data"]
    assert state["status"]["state"] == "finished" and state["run"]["robot"].startswith("remote:")
    assert data["mat"] is None and "x" not in data["steps"] and len(data["steps"]["obs"]) > 1
    assert data["policy"] is not None and state["flags"] == [] and "mat_png" not in state
    assert all(r[4] is None for r in state["rows"])  # no truth: no lap progress


def test_a_sweeps_runs_and_a_curve_per_group(tmp_path):
    from brickrl.experiments.runs.sweep import run_sweep

    spec = tmp_path / "spec.toml"
    spec.write_text('task = "line-follow"\nepisodes = 3\nseeds = 2\nengine = "scalar"\n'
                    'task_params = { max_steps = 150 }\n'
                    '[[run]]\nagent = "linear-sarsa"\nparams = { alpha = [0.05, 0.1] }\n')
    db = tmp_path / "results.db"
    f = follower(str(db), "sweep")
    assert isinstance(f, SweepFollower) and "waiting" in f.state({})["error"]
    run_sweep(str(spec), str(db), workers=1)
    state = f.state({})
    assert [r["status"] for r in state["runs"]] == ["complete"] * 4 and state["error"] is None
    assert sorted(g["name"] for g in state["groups"]) == ["line-follow linear-sarsa alpha=0.05 task.max_steps=150",
                                                         "line-follow linear-sarsa alpha=0.1 task.max_steps=150"]
    assert all(g["runs"] == 2 and [e for e, _ in g["train"]] == [0, 1, 2] for g in state["groups"])
    assert "runs" not in f.state({"version": state["version"]})


SLOW_REWARD = """import time


def reward(obs, action, next_obs):
    time.sleep(0.0005)  # a run of a few seconds: long enough to be seen running
    return 1.0 if min(next_obs) < 0.0 else 0.0
"""


def _slow_sweep(tmp_path, episodes):
    """Two runs of a few seconds each."""
    (tmp_path / "slow.py").write_text(SLOW_REWARD)
    spec = tmp_path / "spec.toml"
    spec.write_text('task = "line-follow"\nepisodes = {}\nseeds = 1\nengine = "scalar"\nreward = "slow.py:reward"\n'
                    'task_params = {{ max_steps = 150 }}\n[[run]]\nagent = "linear-sarsa"\n'
                    'params = {{ alpha = [0.05, 0.1] }}\n'.format(episodes))
    return spec


def _sweep_states(f):
    state = f.state({})
    return [(r["status"], r["episodes"]) for r in state.get("runs", [])], state


def test_a_sweeps_runs_show_queued_running_with_their_episodes_then_complete(tmp_path):
    """A real ``brickrl sweep`` (one worker: its runs played in its own process), followed as it runs."""
    spec = _slow_sweep(tmp_path, 30)
    db = tmp_path / "results.db"
    sweep = subprocess.Popen([sys.executable, "-m", "brickrl", "sweep", str(spec), "--db", str(db), "--workers", "1"],
                             cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    f = SweepFollower(str(db))
    seen = set()
    while sweep.poll() is None:
        runs, _ = _sweep_states(f)
        seen.update(runs)
        time.sleep(0.05)
    assert sweep.returncode == 0, sweep.stderr.read()
    runs, state = _sweep_states(f)
    assert runs == [("complete", 30)] * 2 and state["error"] is None
    assert ("queued", 0) in seen and any(s == "running" and 0 < n < 30 for s, n in seen), seen
    assert all(g["states"] == {"queued": 0, "running": 0, "complete": 1, "failed": 0, "stopped": 0}
               for g in state["groups"])
    # Seen from the database: nothing is left queued once the sweep ends.
    from brickrl.experiments.runs.results import ResultsDB

    conn = ResultsDB(str(db)).conn
    assert conn.execute("SELECT COUNT(*) FROM queued").fetchone() == (0,)


@pytest.mark.parametrize("stop", ["SIGINT", "SIGKILL"])
def test_a_sweep_stopped_midway_leaves_no_run_looking_running(tmp_path, stop):
    """Ctrl-C: the run it was playing is failed as interrupted (and the sweep run again plays
    it); killed: the page says its sweep is gone."""
    import signal

    spec = _slow_sweep(tmp_path, 15)
    db = tmp_path / "results.db"
    sweep = subprocess.Popen([sys.executable, "-m", "brickrl", "sweep", str(spec), "--db", str(db), "--workers", "1"],
                             cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    f = SweepFollower(str(db))
    deadline = time.time() + 60
    while time.time() < deadline and sweep.poll() is None:
        runs, _ = _sweep_states(f)
        if runs and runs[0][0] == "running" and runs[0][1] >= 3:
            break
        time.sleep(0.05)
    assert runs[0][0] == "running" and runs[1] == ("queued", 0), runs
    sweep.send_signal(getattr(signal, stop))
    sweep.wait(60)
    time.sleep(0.3)
    runs, state = _sweep_states(f)
    if stop == "SIGINT":
        assert [s for s, _ in runs] == ["failed"] and state["runs"][0]["error"].startswith("interrupted"), runs
    else:
        assert [s for s, _ in runs] == ["stopped", "stopped"], runs
        assert "its sweep is gone" in state["runs"][0]["error"] and runs[0][1] >= 3
        return
    # Run again, the sweep plays both runs whole.
    again = subprocess.run([sys.executable, "-m", "brickrl", "sweep", str(spec), "--db", str(db), "--workers", "1"],
                           cwd=tmp_path, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    time.sleep(0.3)
    assert _sweep_states(f)[0] == [("complete", 15)] * 2


def _get(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            return response.status, response.headers, response.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def _serving(tmp_path, host):
    run = tmp_path / "run"
    train(RunConfig("beacon", "q-learning", episodes=1), str(run), show_progress=False)
    sock = bind(host)
    token = new_token(host)
    thread = threading.Thread(target=serve, args=(sock, follower(str(run)), token), daemon=True)
    thread.start()
    return "http://{}:{}/".format(host, sock.getsockname()[1]), token


def test_localhost_serves_the_page_and_json_only(tmp_path):
    base, token = _serving(tmp_path, "127.0.0.1")
    assert token is None
    status, headers, body = _get(base)
    assert status == 200 and b'<script src="watch_page.js">' in body
    assert "script-src 'self'" in headers["Content-Security-Policy"] and headers["X-Content-Type-Options"] == "nosniff"
    status, headers, body = _get(base + "api/state?gen=x&rows=-1")
    assert status == 200 and headers["Content-Type"] == "application/json" and json.loads(body)["kind"] == "run"
    assert _get(base + "../../etc/passwd")[0] == 404 and _get(base + "watch.py")[0] == 404


def test_another_address_needs_the_token(tmp_path):
    base, token = _serving(tmp_path, "127.0.0.2")
    assert token and len(token) >= 20
    for path in ("", "api/state", "watch_page.js", token[:-1] + "/", token + "x/api/state", "x" + token + "/"):
        assert _get(base + path)[0] == 403, path
    assert _get(base + token + "/")[0] == 200 and json.loads(_get(base + token + "/api/state")[2])["kind"] == "run"
    status, headers, _ = _get(base + token)
    assert status == 200  # redirected to the token's folder, where the page's relative addresses work


def test_a_page_that_has_everything_is_answered_when_the_run_changes(tmp_path, monkeypatch):
    from brickrl.experiments.report import watch_server

    monkeypatch.setattr(watch_server, "HOLD_S", 3.0)
    base, _ = _serving(tmp_path, "127.0.0.1")
    first = json.loads(_get(base + "api/state")[2])  # no tag: answered at once
    query = "api/state?gen={gen}&rows={rows_total}&trace={trace_key}&mat={mat_key}&flags=0&tag={tag}".format(**first)
    asked = time.monotonic()
    held = json.loads(_get(base + query)[2])  # nothing changed: held, then answered as it is
    assert 2.9 <= time.monotonic() - asked and held["tag"] == first["tag"] and held["rows"] == []

    def appended_after(delay_s, wait_ms):
        def append():
            time.sleep(delay_s)
            with open(tmp_path / "run" / "episodes.jsonl", "a") as f:
                f.write(_line(first["rows_total"] + len(appended)))
            appended.append(time.monotonic())

        thread = threading.Thread(target=append)
        asked = time.monotonic()
        thread.start()
        answer = json.loads(_get(base + query.replace("tag=", "wait={}&tag=".format(wait_ms)))[2])
        thread.join()
        return answer, time.monotonic() - asked, time.monotonic() - appended[-1]

    appended = []
    answer, _, since_change = appended_after(0.5, 0)
    assert answer["tag"] != first["tag"] and len(answer["rows"]) == 1 and since_change < 0.6
    answer, waited, _ = appended_after(0.1, 1500)  # a change within the page's gap: answered at its end
    assert len(answer["rows"]) == 2 and 1.5 <= waited < 2.5


def test_user_mistakes_are_one_line(tmp_path):
    one_line_error(run_cli("watch", tmp_path / "missing"), "nothing to watch at")
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    one_line_error(run_cli("watch", text), "neither a run directory nor a results database")
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        one_line_error(run_cli("watch", tmp_path, "--port", busy.getsockname()[1]), "cannot serve the page")
    one_line_error(run_cli("watch", tmp_path, "--host", "no-such-host.invalid"), "cannot serve the page")
    one_line_error(run_cli("train", "beacon", "--agent", "q-learning", "--out", tmp_path / "r", "--watch-host",
                           "0.0.0.0"), "--watch-host is for --watch")
    assert not (tmp_path / "r").exists()
    parent = tmp_path / "lesson5"
    for name in ("q", "sarsa"):
        (parent / name).mkdir(parents=True)
        (parent / name / "config.json").write_text("{}")
    one_line_error(run_cli("watch", parent), "holds no run of its own, but run directories inside it (q, sarsa)")


def test_train_watch_prints_the_address_and_stops_its_server(tmp_path):
    """``train --watch`` as a process: the page's server is a child, gone when the command ends."""
    run = tmp_path / "run"
    started = time.time()
    proc = subprocess.Popen([sys.executable, "-m", "brickrl", "train", "beacon", "--agent", "q-learning",
                             "--episodes", "2", "--out", str(run), "--watch"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    said = next(line for line in proc.stdout if line.startswith("Run: "))  # the result, before the page lingers
    said_at = time.time()
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert said == "Run: {}\n".format(run) and time.time() - said_at >= 3  # then it lingered for open pages
    url = next(line.split(" at ", 1)[1] for line in stderr.splitlines() if line.startswith("Watch the learning"))
    assert url.startswith("http://127.0.0.1:") and time.time() - started >= 5
    with pytest.raises(OSError):
        urllib.request.urlopen(url, timeout=2)


def _rewrite_trace(run_dir, episode, mode, change):
    import gzip

    from brickrl.experiments.runs.traces import trace_path

    path = trace_path(str(run_dir), episode, mode)
    with gzip.open(path, "rt") as f:
        lines = [json.loads(line) for line in f]
    with gzip.open(path, "wt") as f:
        f.write("".join(json.dumps(line) + "\n" for line in change(lines)))


def test_damaged_traces_are_named_and_numbers_json_cannot_hold_are_sent_as_null(tmp_path):
    base, _ = _serving(tmp_path, "127.0.0.1")
    run = tmp_path / "run"
    # A reward of NaN (a reward file's bug) in the trace: the page still gets JSON.
    _rewrite_trace(run, 0, "test", lambda lines: [lines[0], lines[1][:2] + [float("nan")] + lines[1][3:]] + lines[2:])
    status, _, body = _get(base + "api/state")
    data = json.loads(body)
    assert status == 200 and data["trace"]["data"]["steps"]["ret"][0] is None and data["error"] is None
    # A truth field that is not a number: the page names the trouble, and the request still answers.
    f = RunFollower(str(run))
    _rewrite_trace(run, 0, "test", lambda lines: [lines[0]] + [line[:3] + ["<b>x</b>"] * (len(line) - 3)
                                                               for line in lines[1:]])
    state = f.state({})
    assert "is not a number" in state["error"] and state["status"]["state"] == "finished" and "trace" not in state
