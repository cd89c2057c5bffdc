"""The live page in a real browser (headless Chromium over the DevTools protocol, ``cdp.py``)
while real ``brickrl`` processes train: the curve grows, the run's end is said, a resumed
run is followed, and hostile strings (the run's path, its reward file's name, a sweep's
folder) are shown as text: no element or handler is added."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from cdp import CHROMIUM, Browser  # noqa: E402

pytestmark = pytest.mark.skipif(not os.path.exists(CHROMIUM),
                                reason="Debian's chromium is not installed (apt-get install chromium)")

HOSTILE = '<img src=x onerror="window.pwned=1">"\'><svg onload="window.pwned=2"><b>&amp; \u2028'
"""Made to break out of HTML text and attributes; no "/" or ":" (a folder's and a reward spec's separators)."""
ALLOWED = {"html", "head", "meta", "title", "style", "body", "h1", "h2", "div", "span", "section", "canvas", "ul",
           "li", "table", "thead", "tbody", "tr", "th", "td", "output", "script"}
SLOW_REWARD = """import time


def reward(obs, action, next_obs):
    time.sleep(0.0005)  # slow enough for a page to watch the curve grow
    return 1.0 if min(next_obs) < 0.0 else 0.0
"""
PAGE = """(() => {
  const all = [...document.querySelectorAll("*")];
  return {state: JSON.parse(document.getElementById("state").value || "{}"),
          status: document.getElementById("status").textContent,
          title: document.getElementById("title").textContent,
          source: document.getElementById("source").textContent,
          cells: [...document.querySelectorAll("#runs td")].map(td => td.textContent),
          pwned: window.pwned === undefined ? null : window.pwned,
          foreign: all.map(e => e.tagName.toLowerCase()).filter(t => !%s.includes(t)),
          handlers: all.filter(e => [...e.attributes].some(a => a.name.startsWith("on"))).length,
          scripts: document.scripts.length};
})()""" % json.dumps(sorted(ALLOWED))


def _brickrl(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "brickrl"] + [str(a) for a in args], stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def _address(process, prefix):
    """The page's address, from the line a command prints (stderr for train/sweep, stdout for watch)."""
    stream = process.stdout if prefix == "Watching" else process.stderr
    deadline = time.time() + 60
    while time.time() < deadline:
        line = stream.readline()
        if line.startswith(prefix):
            return re.search(r"(http://\S+)", line).group(1)
        assert line or process.poll() is None, "{} ended: {}".format(process.args, process.stderr.read())
    raise AssertionError("no address printed")


@pytest.fixture(scope="module")
def chromium():
    """One browser for the module (starting one takes seconds); each test opens its page in it."""
    with Browser("about:blank") as browser:
        yield browser


def _open(browser, url):
    browser.call("Page.navigate", session=True, url=url)
    browser.wait_for("location.href === {} && document.readyState === 'complete'".format(json.dumps(url)))
    return browser


def _stop(process):
    """Ctrl-C: ends a lingering page (the command's result stands) or a ``brickrl watch``."""
    if process is not None and process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            return process.wait(30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode if process is not None else None


def _page(browser):
    return browser.evaluate(PAGE)


def _no_injection(page):
    assert page["pwned"] is None and page["foreign"] == [] and page["handlers"] == 0 and page["scripts"] == 1, page


def test_the_curve_grows_and_the_run_finishes_with_hostile_names_as_text(tmp_path, chromium):
    folder = tmp_path / HOSTILE
    folder.mkdir()
    reward = folder / "slow.py"
    reward.write_text(SLOW_REWARD)
    run = folder / "run"
    train = _brickrl("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 40, "--out", run,
                     "--reward", "{}:reward".format(reward), "--param", "task.max_steps=150", "--watch")
    try:
        url = _address(train, "Watch the learning at")
        browser = _open(chromium, url)
        browser.wait_for("document.getElementById('state').value")
        seen = []
        while True:
            page = _page(browser)
            rows = page["state"].get("rows", 0)
            if page["status"] == "running" and (not seen or rows > seen[-1]):
                seen.append(rows)
            if page["status"] != "running" and page["state"].get("kind"):
                if rows == 80 or train.poll() is not None:
                    break
            time.sleep(0.1)
        assert page["status"].startswith("finished") and rows == 80, page
        assert len(seen) >= 3 and seen == sorted(seen), seen  # the curve grew while it ran
        _no_injection(page)
        assert HOSTILE in page["title"] and page["source"] == str(run)
        assert page["state"]["errors"] == [] and not [line for line in browser.console if "exception" in line]
        # The curve is drawn: its canvas holds the training line's blue.
        blue = browser.evaluate("""(() => { const c = document.getElementById("curve-return");
            const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data; let n = 0;
            for (let i = 0; i < d.length; i += 4) if (d[i + 2] > 150 && d[i] < 80) n++; return n; })()""")
        assert blue > 50
        assert _stop(train) == 0, train.stderr.read()
    finally:
        _stop(train)


def _status(browser, prefix, timeout=60):
    return browser.wait_for("document.getElementById('status').textContent.startsWith({0}) && "
                            "document.getElementById('status').textContent".format(json.dumps(prefix)), timeout)


def _rows(browser):
    return _page(browser)["state"]["rows"]


def test_one_page_follows_a_run_resumed_interrupted_and_resumed_again(tmp_path, chromium):
    """``brickrl watch RUN_DIR`` started before the run: one page through three processes."""
    reward = tmp_path / "slow.py"
    reward.write_text(SLOW_REWARD)
    run = tmp_path / "run"
    run.mkdir()
    settings = ["line-follow", "--agent", "linear-sarsa", "--out", run, "--param", "task.max_steps=150"]
    watch = _brickrl("watch", run)
    train = None
    try:
        browser = _open(chromium, _address(watch, "Watching"))
        assert "waiting for the run" in _status(browser, "waiting")
        train = _brickrl("train", *settings, "--episodes", 500, "--time-limit", 2, "--reward",
                         "{}:reward".format(reward))
        assert train.wait(120) == 0, train.stderr.read()
        _status(browser, "finished")
        first = _rows(browser)
        gen = _page(browser)["state"]["gen"]
        # Resumed for more episodes: the log is rewritten, and the page reads it anew.
        train = _brickrl("train", *settings, "--episodes", first // 2 + 300, "--time-limit", 600, "--resume")
        browser.wait_for("JSON.parse(document.getElementById('state').value).rows >= {}".format(first + 6),
                         timeout=120)
        assert _page(browser)["status"] == "running"
        train.send_signal(signal.SIGINT)
        train.wait(60)
        assert _status(browser, "interrupted") == (
            "interrupted (resume with brickrl train line-follow --agent linear-sarsa --out {} --resume)".format(run))
        interrupted = _rows(browser)
        train = _brickrl("train", *settings, "--episodes", interrupted // 2 + 4, "--resume")
        assert train.wait(120) == 0, train.stderr.read()
        _status(browser, "finished")
        browser.wait_for("JSON.parse(document.getElementById('state').value).rows >= {}".format(interrupted), 30)
        page = _page(browser)
        with open(run / "episodes.jsonl") as f:
            assert page["state"]["rows"] == len(f.readlines()) == 2 * (interrupted // 2 + 4)
        assert page["state"]["gen"] >= gen + 2 and page["state"]["errors"] == []  # two resumes, read anew
        _no_injection(page)
    finally:
        _stop(watch)
        _stop(train)


RUN_STATES = """[...document.querySelectorAll("#runs tr")].map(tr => {
  const td = tr.querySelectorAll("td"); return [td[3].textContent, Number(td[4].textContent)]; })"""


def test_a_sweeps_page_shows_its_runs_queued_running_and_complete_with_a_hostile_folder(tmp_path, chromium):
    """A real ``brickrl sweep --watch`` on two local workers: the page's table shows runs
    waiting their turn, runs training with their episodes so far, then every run complete."""
    (tmp_path / "slow.py").write_text(SLOW_REWARD)
    spec = tmp_path / "spec.toml"
    spec.write_text('task = "line-follow"\nepisodes = 30\nseeds = 2\nengine = "scalar"\nreward = "slow.py:reward"\n'
                    'task_params = { max_steps = 150 }\n'
                    '[[run]]\nagent = "linear-sarsa"\nparams = { alpha = [0.05, 0.1] }\n')
    out = tmp_path / HOSTILE
    db = tmp_path / "results.db"
    sweep = _brickrl("sweep", spec, "--db", db, "--out", out, "--workers", 2, "--watch", cwd=tmp_path)
    try:
        browser = _open(chromium, _address(sweep, "Watch the learning at"))
        seen = set()
        deadline = time.time() + 180
        while time.time() < deadline:
            states = browser.evaluate(RUN_STATES)
            seen.update(map(tuple, states))
            if len(states) == 4 and all(s == "complete" for s, _ in states):
                break
            time.sleep(0.1)
        assert sorted(map(tuple, states)) == [("complete", 30)] * 4, seen
        assert ("queued", 0) in seen and any(s == "running" and 0 < n < 30 for s, n in seen), seen
        page = _page(browser)
        _no_injection(page)
        assert sum(1 for cell in page["cells"] if cell.startswith(str(out))) == 4
        legend = browser.evaluate("[...document.querySelectorAll('#group-legend span')].map(s => s.textContent)")
        assert sorted(legend) == [
            "line-follow linear-sarsa reward=slow.py:reward alpha={} task.max_steps=150 (2 runs: 2 complete, "
            "0 running)".format(a) for a in ("0.05", "0.1")]
        assert _stop(sweep) == 0, sweep.stderr.read()
    finally:
        _stop(sweep)


def test_a_robot_runs_page_shows_its_readings_and_actions_with_hostile_names_as_text(tmp_path, chromium):
    """``brickrl train --robot remote:...`` against ``brickrl serve --sim`` (the brick's
    server on a simulator), watched: no mat, the last episode's sensor readings and actions."""
    import socket

    from brickrl.sim import LineFollowSim

    token = "watch-token-123"
    env = dict(os.environ, BRICKRL_TOKEN=token)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    folder = tmp_path / HOSTILE
    folder.mkdir()
    cal = folder / "cal.json"
    cal.write_text(json.dumps(LineFollowSim().calibration.to_dict()))
    server = _brickrl("serve", "--sim", "line-follow", "--host", "127.0.0.1", "--port", port, env=env)
    train = None
    try:
        assert "serving" in server.stdout.readline()
        train = _brickrl("train", "line-follow", "--agent", "linear-sarsa", "--episodes", 3, "--robot",
                         "remote:127.0.0.1:{}".format(port), "--out", folder / "robot", "--param",
                         "task.calibration={}".format(cal), "--param", "task.max_steps=120", "--watch", env=env)
        browser = _open(chromium, _address(train, "Watch the learning at"))
        _status(browser, "finished", timeout=120)
        browser.wait_for("document.getElementById('episode-title').textContent.includes('test 3')", 30)
        page = _page(browser)
        _no_injection(page)
        assert HOSTILE in page["title"] and "robot=remote:127.0.0.1:{}".format(port) in page["title"]
        assert page["source"] == str(folder / "robot") and page["state"]["rows"] == 6
        shown = browser.evaluate("""(() => {
          const charts = [...document.querySelectorAll("#charts > div")].map(d => {
            const c = d.querySelector("canvas"), px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
            let ink = 0; for (let i = 3; i < px.length; i += 4) if (px[i] > 0) ink++;
            return [d.querySelector(".sub").textContent, ink]; });
          return {charts: charts, mat: document.getElementById("mat").hidden,
                  actions: [...document.querySelectorAll("#actions span")].map(s => s.textContent),
                  sub: document.getElementById("episode-sub").textContent}; })()""")
        labels = [label for label, _ in shown["charts"]]
        assert shown["mat"] is True and labels[:3] == ["sensors: left, right", "action",
                                                       "return (cumulative reward)"], shown
        assert all(ink > 100 for _, ink in shown["charts"][:3]), shown  # each is drawn
        assert not any(label.startswith("truth") for label in labels)  # a robot has no truth to show
        assert len(shown["actions"]) >= 2 and "steps" in shown["sub"], shown
        assert page["state"]["errors"] == [] and not [line for line in browser.console if "exception" in line]
        assert _stop(train) == 0, train.stderr.read()
    finally:
        _stop(train)
        server.terminate()
        server.wait(10)


def test_hostile_run_files_and_database_rows_show_as_text(tmp_path, chromium):
    """A run directory and a results database are anyone's: every field the page shows
    holds HOSTILE, and the page adds no element for it."""
    from brickrl.experiments.runs.results import ResultsDB
    from brickrl.experiments.runs.config import RunConfig
    from brickrl.experiments.runs.rundir import atomic_json
    from brickrl.experiments.runs.trainer import train

    run = tmp_path / HOSTILE
    train(RunConfig("line-follow", "linear-sarsa", episodes=2, task_params={"max_steps": 150}), str(run),
          show_progress=False)
    atomic_json(str(run / "status.json"), {"status": "failed", "error": HOSTILE})
    with open(run / "episodes.jsonl", "a") as f:
        f.write(HOSTILE + "\n")
        f.write(json.dumps({"episode": 2, "mode": "train", "return": 1.0, "steps": 3,
                            "metrics": {"progress": HOSTILE, "lap": HOSTILE, HOSTILE: HOSTILE}}) + "\n")
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "config.json").write_text(json.dumps({"task": HOSTILE, "agent": HOSTILE}))
    db_path = tmp_path / "results.db"
    db = ResultsDB(str(db_path))
    run_id = db.start_run(HOSTILE, HOSTILE, 0, {"task": HOSTILE, "agent": HOSTILE, HOSTILE: HOSTILE})
    db.add_episodes(run_id, [(0, "train", 1.0, 3, {HOSTILE: HOSTILE})])
    db.fail_run(run_id, HOSTILE)
    good = db.start_run("beacon", "q-learning", 1, RunConfig("beacon", "q-learning", seed=1).to_dict(), HOSTILE)
    db.add_episodes(good, [(0, "train", 2.0, 5, {"arrived": HOSTILE, "crashed": False})])
    db.queue_runs([(HOSTILE, HOSTILE, 3, {"task": HOSTILE, HOSTILE: HOSTILE}, HOSTILE)])  # its sweep is gone
    db.close()
    for source, ready, shown in (
            (run, "failed: ", lambda page: page["status"] == "failed: " + HOSTILE and HOSTILE in page["source"]),
            (damaged, "not a run brickrl can read", lambda page: '<img src=x onerror="window.pwned=1">' in
             browser.evaluate("document.getElementById('error').textContent")),
            (db_path, "running", lambda page: page["cells"].count(HOSTILE) == 2 and sum(
                HOSTILE in cell for cell in page["cells"]) == 4 and "stopped" in page["cells"])):
        watch = _brickrl("watch", source)
        try:
            browser = _open(chromium, _address(watch, "Watching"))
            _status(browser, ready)
            page = _page(browser)
            assert shown(page), page
            _no_injection(page)
            assert page["state"]["errors"] == [], page
        finally:
            _stop(watch)


def test_a_hidden_page_asks_rarely_and_at_once_when_shown_again(tmp_path, chromium):
    from brickrl.experiments.runs.config import RunConfig
    from brickrl.experiments.runs.trainer import train

    run = tmp_path / "run"
    train(RunConfig("beacon", "q-learning", episodes=2), str(run), show_progress=False)
    watch = _brickrl("watch", run)
    try:
        browser = _open(chromium, _address(watch, "Watching"))
        _status(browser, "finished")
        browser.evaluate("""(() => { const f = window.fetch; window.asked = [];
            window.fetch = (url, options) => { asked.push(new URL(url, location.href).searchParams.get("wait"));
                                               return f(url, options); };
            Object.defineProperty(document, "hidden", {configurable: true, get: () => true}); })()""")
        browser.evaluate("asking.abort(), poll()")  # the page's next question, while hidden
        assert int(browser.evaluate("asked[asked.length - 1]")) >= 9000
        browser.evaluate("""Object.defineProperty(document, "hidden", {configurable: true, get: () => false}),
                            document.dispatchEvent(new Event("visibilitychange"))""")
        assert browser.evaluate("asked.length") == 2 and int(browser.evaluate("asked[1]")) <= 1000
        assert _page(browser)["state"]["errors"] == []
    finally:
        _stop(watch)
