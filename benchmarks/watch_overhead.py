"""What watching costs and how live the page is: the measured goals of the live page.

Three measurements, each printed as figures (no pass or fail here):

- ``overhead``: ``brickrl train line-follow --agent linear-sarsa`` as a process, in
  ``rounds`` rounds of three runs (their order rotated): unwatched; served, with
  ``brickrl watch RUN_DIR`` (the server ``train --watch`` starts as its child) serving
  but no browser; and watched, with headless Chromium too, the page open and polling
  before training starts.
  Training speed is the run's steps over its training seconds (``summary.json``) and
  over the CPU seconds of its process (``os.wait4``: what the trainer itself spent, which
  other load on a shared machine changes less); the figures are served / unwatched and
  watched / unwatched per round (each against the unwatched run of its own round), their
  median, quartiles and range. Every run starts after the same pause (``SETTLE_S``). Also printed: the CPU seconds the server and the browser
  each used per second of the watched runs (what the page takes from a machine whose
  cores are all busy), and how many answers the page got and their size.
- ``latency``: a paced run (a reward file that sleeps, about 10 episodes/s) watched as
  above; a thread notes when each line reaches ``episodes.jsonl`` (polled every 5 ms),
  the DevTools protocol when the page first shows it (polled every 20 ms): seconds per
  episode, median and max.
- ``sweep``: a results database of ``runs`` runs (30 episodes each, 10 groups), written
  with ``ResultsDB``; with the page open, runs are finished one at a time: seconds from
  the commit to the page's table showing it, and the page's own fetch-and-draw time.

Usage: python benchmarks/watch_overhead.py [--rounds 9] [--episodes 150] [--runs 200] [--only NAME]
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "experiments"))
from cdp import Browser  # noqa: E402

from brickrl.experiments.runs.results import ResultsDB  # noqa: E402
from brickrl.experiments.runs.config import RunConfig  # noqa: E402

SLOW_REWARD = """import time


def reward(obs, action, next_obs):
    time.sleep(0.0005)
    return 1.0 if min(next_obs) < 0.0 else 0.0
"""
SETTLE_S = 3.0
"""A browser's first seconds go to starting up: the page is watched from after them."""
STATE = "JSON.parse(document.getElementById('state').value || '{}')"


def brickrl(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "brickrl"] + [str(a) for a in args], stdin=subprocess.DEVNULL,
                            **kwargs)


def cpu_seconds(root):
    """User and system CPU seconds of process ``root`` and all its descendants (from /proc)."""
    ticks = os.sysconf("SC_CLK_TCK")
    parents, cpu = {}, {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/{}/stat".format(pid)) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents[int(pid)] = int(fields[1])
        cpu[int(pid)] = (int(fields[11]) + int(fields[12])) / ticks
    tree, grew = {root}, True
    while grew:
        more = {p for p, parent in parents.items() if parent in tree} - tree
        tree |= more
        grew = bool(more)
    return sum(cpu.get(p, 0.0) for p in tree)


class Watched:
    """``brickrl watch RUN_DIR`` and Chromium on its page, up before the run starts."""

    def __init__(self, run_dir):
        os.makedirs(run_dir, exist_ok=True)
        self.server = brickrl("watch", run_dir, stdout=subprocess.PIPE, text=True)
        line = self.server.stdout.readline()
        self.browser = Browser(line.split(" at ", 1)[1].split()[0])
        self.browser.wait_for("document.getElementById('status').textContent.includes('waiting')")
        self.browser.evaluate("performance.setResourceTimingBufferSize(100000)")
        time.sleep(SETTLE_S)
        self.browser.evaluate("performance.clearResourceTimings()")
        self.cpu0 = self.cpu()

    def cpu(self):
        """(server, browser) CPU seconds so far."""
        return cpu_seconds(self.server.pid), cpu_seconds(self.browser.process.pid)

    def answers(self):
        """The sizes in bytes of the page's answers since it settled."""
        return self.browser.evaluate("performance.getEntriesByType('resource').filter(e => "
                                     "e.name.includes('api/state')).map(e => e.encodedBodySize)")

    def close(self):
        self.browser.close()
        self.server.terminate()
        self.server.wait(10)


def train_speed(run_dir, episodes, extra=()):
    """(steps per training second, steps per CPU second of the process, wall seconds) of
    one ``brickrl train`` process."""
    started = time.time()
    process = brickrl("train", "line-follow", "--agent", "linear-sarsa", "--episodes", episodes, "--seed", 1,
                      "--out", run_dir, *extra, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    assert process.returncode == 0
    with open(os.path.join(run_dir, "summary.json")) as f:
        seconds = json.load(f)["seconds"]
    with open(os.path.join(run_dir, "episodes.jsonl")) as f:
        steps = sum(json.loads(line)["steps"] for line in f)
    return steps / seconds, steps / (usage.ru_utime + usage.ru_stime), time.time() - started


CONDITIONS = ("unwatched", "served", "watched")
"""No page; the page's server alone (``--watch`` with no browser on it); the server and a browser polling."""


def spread(values):
    """'median M (quartiles Q1-Q3, min-max A-B)' of ``values``."""
    q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else values * 3
    return "median {:.3f} (quartiles {:.3f}-{:.3f}, range {:.3f}-{:.3f})".format(
        statistics.median(values), q1, q3, min(values), max(values))


def overhead(tmp, rounds, episodes):
    speeds = {c: [] for c in CONDITIONS}
    server_cpu = browser_cpu = page_wall = 0.0
    answers = []
    print("overhead: line-follow linear-sarsa, {} episodes per run, {} rounds of the {} conditions (order "
          "rotated); load average {:.1f}".format(episodes, rounds, len(CONDITIONS), os.getloadavg()[0]))
    for k in range(rounds):
        for condition in CONDITIONS[k % 3:] + CONDITIONS[:k % 3]:
            run_dir = os.path.join(tmp, "{}-{}".format(condition, k))
            page = None
            if condition == "served":
                os.makedirs(run_dir)
                page = brickrl("watch", run_dir, stdout=subprocess.PIPE, text=True)
                page.stdout.readline()
            elif condition == "watched":
                page = Watched(run_dir)  # it waits SETTLE_S itself
            if condition != "watched":
                time.sleep(SETTLE_S)  # every run starts after the same pause (the last run's files written out)
            *speed, seconds = train_speed(run_dir, episodes)
            speeds[condition].append(speed)
            if condition == "watched":
                server, browser = page.cpu()
                server_cpu += server - page.cpu0[0]
                browser_cpu += browser - page.cpu0[1]
                page_wall += seconds
                answers += page.answers()
                page.close()
            elif page is not None:
                page.terminate()
                page.wait(10)
        print("  round {}: steps per training second {}; per CPU second of the trainer {}".format(k + 1, ", ".join(
            "{} {:,.0f}".format(c, speeds[c][-1][0]) for c in CONDITIONS), ", ".join(
            "{} {:,.0f}".format(c, speeds[c][-1][1]) for c in CONDITIONS)))
    for i, name in ((0, "wall clock"), (1, "trainer CPU")):
        for condition in CONDITIONS[1:]:
            ratios = [a[i] / b[i] for a, b in zip(speeds[condition], speeds["unwatched"])]
            print("  training speed {} / unwatched, {}: {}".format(condition, name, spread(ratios)))
    print("  while watched runs trained, per second: the server {:.4f} CPU s, the browser {:.4f} CPU s; {:.2f} "
          "answers, {:,.0f} bytes each on average ({:,} at most)".format(
              server_cpu / page_wall, browser_cpu / page_wall, len(answers) / page_wall,
              sum(answers) / max(1, len(answers)), max(answers, default=0)))


def latency(tmp, episodes):
    run_dir = os.path.join(tmp, "paced")
    reward = os.path.join(tmp, "slow.py")
    with open(reward, "w") as f:
        f.write(SLOW_REWARD)
    page = Watched(run_dir)
    written, stop = {}, threading.Event()

    def note_lines():
        path = os.path.join(run_dir, "episodes.jsonl")
        while not stop.is_set():
            try:
                with open(path, "rb") as f:
                    n = f.read().count(b"\n")
            except OSError:
                n = 0
            for i in range(len(written) + 1, n + 1):
                written[i] = time.time()
            time.sleep(0.005)

    threading.Thread(target=note_lines, daemon=True).start()
    train = brickrl("train", "line-follow", "--agent", "linear-sarsa", "--episodes", episodes, "--out", run_dir,
                    "--reward", reward + ":reward", "--param", "task.max_steps=150", stdout=subprocess.DEVNULL)
    shown = {}
    while train.poll() is None or len(shown) < 2 * episodes:
        n = page.browser.evaluate(STATE + ".rows || 0")
        for i in range(len(shown) + 1, n + 1):
            shown[i] = time.time()
        time.sleep(0.02)
    stop.set()
    page.close()
    delays = [shown[i] - written[i] for i in shown if i in written]
    print("latency: a finished episode on the page after {:.2f} s median, {:.2f} s max ({} rows)".format(
        statistics.median(delays), max(delays), len(delays)))


def sweep(tmp, runs):
    db_path = os.path.join(tmp, "results.db")
    db = ResultsDB(db_path)
    metrics = {"progress": 0.5, "best_progress": 0.5, "bends": 2, "lap": False, "on_track_decisions": 100,
               "truncated": False}

    def add(i, finish=True):
        config = RunConfig("line-follow", "linear-sarsa", episodes=30, seed=i // 10, params={"alpha": 0.01 * (i % 10 + 1)})
        run_id = db.start_run("line-follow", "linear-sarsa", config.seed, config.to_dict(),
                              os.path.join(tmp, "runs", str(i)), "hash-{}".format(i))
        rows = [(e, m, float(e + i % 10), 400 + e, metrics) for e in range(30) for m in ("train", "test")]
        db.add_episodes(run_id, rows)
        if finish:
            db.finish_run(run_id, {"train_episodes": 30})
        return run_id

    for i in range(runs):
        add(i)
    server = brickrl("watch", db_path, stdout=subprocess.PIPE, text=True)
    browser = Browser(server.stdout.readline().split(" at ", 1)[1].split()[0])
    count = "document.querySelectorAll('#runs tr').length"
    browser.wait_for("{} === {}".format(count, runs), timeout=60)
    delays, draws = [], []
    for k in range(10):
        committed = time.time()
        add(runs + k)
        browser.wait_for("{} === {}".format(count, runs + k + 1), timeout=30, every=0.01)
        delays.append(time.time() - committed)
        draws.append(float(browser.evaluate("document.getElementById('state').dataset.lastMs")))
        time.sleep(0.3)
    browser.close()
    server.terminate()
    server.wait(10)
    db.close()
    print("sweep of {} runs: a finished run on the page after {:.2f} s median, {:.2f} s max; the page's fetch and "
          "draw {:.0f} ms median, {:.0f} ms max".format(runs, statistics.median(delays), max(delays),
                                                         statistics.median(draws), max(draws)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--episodes", type=int, default=150)
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--only", choices=("overhead", "latency", "sweep"), default=None,
                        help="Run one of the three measurements.")
    args = parser.parse_args()
    tmp = tempfile.mkdtemp(prefix="brickrl-bench-watch-")
    try:
        if args.only in (None, "overhead"):
            overhead(tmp, args.rounds, args.episodes)
        if args.only in (None, "latency"):
            latency(tmp, 30)
        if args.only in (None, "sweep"):
            sweep(tmp, args.runs)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
