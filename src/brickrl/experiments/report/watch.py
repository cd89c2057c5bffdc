"""What the live page shows, read from the files a run (or a sweep) already writes.

``RunFollower`` follows a run directory while the trainer writes it: the episode log
(``episodes.jsonl``) is read from where the last read stopped (a log replaced on
resume, found by its inode or a shorter size, is read again from the start under a
new ``gen``), ``status.json`` and the writer's lock say whether the run is running,
finished, interrupted or failed, and the newest trace (``traces.py``) becomes the
replay page's episode data (``replay.episode_data``: the path on the mat and the truth,
or a robot's readings and actions; the policy grid where the replay draws one), with
the reward lab's flags (``exploits.py``) for the line follower in the simulator.
``SweepFollower`` follows a results database: every run's state (the runs a sweep has
yet to start among them) and a curve per group.

Nothing here runs in the training loop: a follower is polled by the page's requests
(``watch_server.py``), at most every ``POLL_S``, and answers only what the page lacks.
A run directory may come from someone else: what it holds reaches the page as JSON
data only, and a line or trace that is not what brickrl writes is named, not shown.
"""

import hashlib
import json
import math
import os
import socket
import sqlite3
import threading
import time
import urllib.parse

from ..runs.lock import LOCK
from ..runs.rows import EpisodeRow
from ..runs.traces import list_traces, read_trace

POLL_S = 0.2
"""A follower reads its files at most this often, however many pages ask."""
TRACE_EVERY_S = 1.5
"""The newest recorded episode is read and sent at most this often (a run may end
several episodes a second; a trace of 4,000 steps costs about 40 ms to read and shape)."""
LAB_SHARE = 0.05
"""The reward lab's detectors may take at most this share of the server's time (about
80 ms per 4,000-step trace): traces wait their turn, so a run recording every episode
is checked behind its training."""
POLICY_EVERY_S = 2.0
"""The learned agent is reloaded from its store at most this often (when the store changed)."""


def settings_label(config, seed=True):
    """A run's settings in a few words: task, agent, the reward and parameters it sets,
    the engine or robot if not the default (and the seed)."""
    parts = [config.task, config.agent]
    if config.reward:
        parts.append("reward={}".format(config.reward))
    parts += ["{}={}".format(k, _value(v)) for k, v in sorted(config.params.items())]
    parts += ["task.{}={}".format(k, _value(v)) for k, v in sorted(config.task_params.items())]
    if config.engine != "scalar":
        parts.append("engine={}".format(config.engine))
    if config.robot:
        parts.append("robot={}".format(config.robot))
    if seed:
        parts.append("seed {}".format(config.seed))
    return " ".join(parts)


def _value(v):
    return v if isinstance(v, str) else json.dumps(v)


def state_tag(summary):
    """A short fingerprint of what a page has been shown (``summary``: JSON data): a
    page that sends back the tag of its last answer is answered again only when it changed."""
    return hashlib.sha1(json.dumps(summary, sort_keys=True).encode()).hexdigest()[:16]


def _finite(value):
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return value if number and math.isfinite(value) else None


def row_data(spec, row):
    """[episode, mode, return, steps, figure, success] of one row, for the page's curves:
    the figure is the task's test figure (lap progress, steps to the beacon, speed)."""
    flat = row.flat()
    try:
        figure = _finite(spec.test_figure(flat))
    except (KeyError, TypeError, ValueError):
        figure = None
    success = flat.get(spec.success) if spec.success else None
    success = None if success is None else bool(success)
    return [row.episode, row.mode, _finite(row.ret), row.steps, figure, success]


def _parse_row(line):
    """The EpisodeRow of one log line, or None if it is not one."""
    try:
        data = json.loads(line)
    except ValueError:
        return None
    if not isinstance(data, dict) or not isinstance(data.get("metrics"), dict) or data.get("mode") not in (
            "train", "test") or _finite(data.get("return")) is None or not all(
            isinstance(data.get(k), int) and not isinstance(data.get(k), bool) for k in ("episode", "steps")):
        return None
    data.pop("crc", None)
    return EpisodeRow.from_json(data)


class LogTail:
    """The rows of an episode log, read incrementally by byte offset.

    Attributes:
        rows: the rows read so far.
        gen: bumped whenever the log was replaced (a resume rewrites it) and read anew.
        bad: how many lines were not episode rows (skipped).
    """

    def __init__(self, path):
        self.path = path
        self.rows, self.gen, self.bad = [], 0, 0
        self._ino, self._offset, self._partial = None, 0, b""

    def poll(self):
        """Read what was appended since the last poll; returns whether anything changed."""
        try:
            st = os.stat(self.path)
        except FileNotFoundError:
            if self._ino is None:
                return False
            st = None
        if st is None or st.st_ino != self._ino or st.st_size < self._offset:
            self.rows, self.bad, self.gen = [], 0, self.gen + 1
            self._ino, self._offset, self._partial = (st.st_ino if st else None), 0, b""
            if st is None:
                return True
        if st.st_size == self._offset:
            return False
        with open(self.path, "rb") as f:
            f.seek(self._offset)
            data = f.read(st.st_size - self._offset)
        self._offset += len(data)
        lines = (self._partial + data).split(b"\n")
        self._partial = lines.pop()  # a line not yet ended: read again with the rest
        for line in lines:
            row = _parse_row(line.decode("utf-8", "replace")) if line.strip() else None
            if row is None:
                self.bad += bool(line.strip())
            else:
                self.rows.append(row)
        return True


def _writer_alive(lock):
    """Whether a writer's lock file names a live process (another host's: assumed alive)."""
    try:
        with open(lock, encoding="utf-8") as f:
            holder = json.load(f)
    except (OSError, ValueError):
        return os.path.exists(lock)  # just created, not yet written
    if not isinstance(holder, dict) or not isinstance(holder.get("pid"), int):
        return False
    if holder.get("host") != socket.gethostname():
        return True
    try:
        os.kill(holder["pid"], 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _recency(trace):
    """Orders (mode, episode) traces as they were played: an episode's test after its training."""
    mode, episode = trace
    return episode, mode == "test"


def resume_command(run_dir, config):
    return "brickrl train {} --agent {} --out {} --resume".format(config.task, config.agent, run_dir)


class RunFollower:
    """The live view of one run directory (which may not exist yet)."""

    kind = "run"

    def __init__(self, run_dir):
        self.run_dir = run_dir
        self.tail = LogTail(os.path.join(run_dir, "episodes.jsonl"))
        self.lock = threading.Lock()
        self.config = self.spec = None
        self._config_mtime = None
        self.error = None
        self._polled = 0.0
        self._run, self._store_mtime, self._policy_at = None, None, 0.0
        self._lab = None
        self.flags, self._checked, self._scale, self._lab_free_at = [], set(), 0.0, 0.0
        self._shown_at = 0.0
        self.trace = None  # {"key", "data", "outcome"} of the newest trace shown
        self.status = {"state": "waiting",
                       "text": "waiting for the run to start ({} has no run yet)".format(run_dir)}

    def _load_config(self):
        """Read ``config.json`` when it appears or changes (a resume may change the
        episodes); returns whether the run has one."""
        from ..runs.rundir import read_config
        from ..tasks import task_spec

        try:
            mtime = os.path.getmtime(os.path.join(self.run_dir, "config.json"))
        except OSError:
            return self.config is not None
        if mtime != self._config_mtime:
            self.config, _ = read_config(self.run_dir)
            self.spec = task_spec(self.config.task)
            self._config_mtime = mtime
        return True

    def poll(self):
        """Read what changed, at most every POLL_S."""
        with self.lock:
            if time.time() - self._polled < POLL_S:
                return
            self._polled = time.time()
            try:
                if not self._load_config():
                    return
                self.tail.poll()
                self._status()
                self._traces()
                self.error = None
            except (ValueError, OSError, TypeError, KeyError, IndexError) as e:
                # What a damaged or foreign file causes: named on the page, never a failed request.
                self.error = str(e) or type(e).__name__
                if self.config is None:
                    self.status = {"state": "failed", "text": "not a run brickrl can read (see below)"}

    def _status(self):
        from ..runs.rundir import read_json

        path = os.path.join(self.run_dir, "status.json")
        status = read_json(path, "the run's status") if os.path.isfile(path) else {"status": "running"}
        state, error = status.get("status"), status.get("error")
        if state == "complete":
            self.status = {"state": "finished", "text": "finished"}
        elif state == "failed" and isinstance(error, str) and error.startswith("interrupted"):
            self.status = {"state": "interrupted", "text": "interrupted (resume with {})".format(
                resume_command(self.run_dir, self.config))}
        elif state == "failed":
            self.status = {"state": "failed", "text": "failed: {}".format(error)}
        elif _writer_alive(os.path.join(self.run_dir, LOCK)):
            self.status = {"state": "running", "text": "running"}
        else:
            self.status = {"state": "interrupted", "text": "stopped without finishing (its process is gone; "
                           "resume with {})".format(resume_command(self.run_dir, self.config))}

    def _store_saved(self):
        """When the run's store was last written (None: not yet)."""
        store = [os.path.join(self.run_dir, "agent.store" + ext) for ext in ("", ".1", ".log")]
        return max((os.path.getmtime(p) for p in store if os.path.exists(p)), default=None)

    def _store_moved(self, mtime):
        """Whether the agent should be reloaded: its store changed, at most every POLICY_EVERY_S."""
        return mtime != self._store_mtime and time.time() - self._policy_at >= POLICY_EVERY_S

    def _loaded_run(self):
        """The run with its agent as last saved (reloaded when the store changed)."""
        from ..runs.trainer import load_trained

        mtime = self._store_saved()
        if self._run is None or self._store_moved(mtime):
            # Before the first save (a simulated run saves every 100,000 steps) the episode
            # is shown without a policy: the agent's values are not on disk yet.
            run = load_trained(self.run_dir, accept_loss=True, simulated=True, stored=mtime is not None)
            if self._run is not None:
                self._run.close()
            self._run, self._store_mtime, self._policy_at = run, mtime, time.time()
        return self._run

    def _traces(self):
        traces = list_traces(self.run_dir)
        if not traces or not self.spec.obs_names:
            return
        newest = max(traces, key=_recency)
        key = "{}-{}".format(*newest)
        stale = self.trace is None or self.trace["key"] != key or self.trace["policy_at"] != self._policy_at \
            or self._store_moved(self._store_saved())
        if stale and time.time() - self._shown_at >= TRACE_EVERY_S:
            self._shown_at = time.time()
            self._show(self._loaded_run(), newest, key)
        unchecked = [t for t in traces if t not in self._checked]
        if unchecked and time.time() >= self._lab_free_at and self._lab_ready():
            started = time.time()
            self._check(*max(unchecked, key=_recency))  # the newest first: the hack happening now
            self._lab_free_at = time.time() + (time.time() - started) / LAB_SHARE

    def _show(self, run, trace, key):
        from .replay import episode_data

        mode, episode = trace
        try:
            _, steps = read_trace(self.run_dir, episode, mode)
        except ValueError:
            return  # replaced while it was read (record "last"): the next poll shows the new one
        data, grid = episode_data(run, steps)
        data["policy"] = grid if self._store_mtime is not None else None
        self.trace = {"key": key, "episode": episode, "mode": mode, "outcome": self.spec.outcome(steps[-1]),
                      "data": data, "policy_at": self._policy_at}

    def _lab_ready(self):
        """Whether flags can be found: the line follower (a reward that can be replaced) in the simulator."""
        if not self.spec.reward_files or self.config.robot is not None:
            return False
        if self._lab is None:
            from .reward_lab import forward_pace
            from ..taskview import make_task

            task, _ = make_task(self.config.task, self.config.seed, self.config.task_params)
            self._lab = (task.track, forward_pace(self.config))
        return True

    def _check(self, mode, episode):
        from .exploits import find_exploits

        self._checked.add((mode, episode))
        try:
            _, steps = read_trace(self.run_dir, episode, mode)
        except ValueError:
            return
        # "Paid" is measured against the largest one-step reward of the episodes seen so far.
        self._scale = max([self._scale] + [s["reward"] for s in steps[1:]])
        track, pace = self._lab
        for flag in find_exploits(steps, track, pace, self._scale):
            self.flags.append({"episode": episode, "mode": mode, "kind": flag["kind"],
                               "explanation": flag["explanation"]})
        self.flags.sort(key=lambda f: (f["episode"], f["mode"]))

    def state(self, have):
        """The page's update: what it lacks given ``have`` ({"gen", "rows", "trace", "mat", "flags"})."""
        self.poll()
        with self.lock:
            out = {"kind": self.kind, "source": self.run_dir, "status": self.status, "error": self.error,
                   "gen": self.tail.gen, "bad_lines": self.tail.bad, "rows_total": len(self.tail.rows)}
            if have.get("flags") != len(self.flags):
                out["flags"] = self.flags
            if self.config is None:
                out["tag"] = state_tag([out["status"], out["error"], out["gen"], len(self.flags)])
                return out
            c = self.config
            out["run"] = {"task": c.task, "agent": c.agent, "seed": c.seed, "label": settings_label(c),
                          "episodes": c.episodes, "figure": self.spec.test_label,
                          "success": self.spec.success, "robot": c.robot, "engine": c.engine,
                          "reward": c.reward or self.spec.default_reward}
            start = have.get("rows", 0) if have.get("gen") == self.tail.gen else 0
            out["from"] = start
            out["rows"] = [row_data(self.spec, r) for r in self.tail.rows[start:]]
            if self.trace is not None:
                out["trace_key"] = "{}@{}".format(self.trace["key"], self.trace["policy_at"])
                if have.get("trace") != out["trace_key"]:
                    trace = {k: self.trace[k] for k in ("episode", "mode", "outcome", "data")}
                    mat = trace["data"]["mat"]
                    if mat is not None:  # the mat's image is sent once: the page keeps it by its key
                        out["mat_key"] = "{}x{}-{}".format(mat["width"], mat["height"], len(mat["png"]))
                        if have.get("mat") != out["mat_key"]:
                            out["mat_png"] = mat["png"]
                        trace["data"] = dict(trace["data"], mat={k: v for k, v in mat.items() if k != "png"})
                    out["trace"] = trace
            out["tag"] = state_tag([out["status"], out["error"], out["gen"], out["bad_lines"], out["rows_total"],
                                    out.get("trace_key"), len(self.flags), out["run"]])
            return out

    def close(self):
        with self.lock:
            if self._run is not None:
                self._run.close()
                self._run = None


STATES = ("queued", "running", "complete", "failed", "stopped")
"""A sweep's run: not started yet, training (its episodes so far), finished, failed, or left
unfinished by a sweep that is gone (killed)."""


class SweepFollower:
    """The live view of a results database: every run's state, a curve per group."""

    kind = "sweep"

    def __init__(self, db_path):
        self.db_path = db_path
        self.lock = threading.Lock()
        self.error = None
        self.version = 0
        self._conn = None
        self._signature = None
        self._runs = {}  # id -> {"row": run dict, "sig": (...), "rows": [row data]}
        self._polled = 0.0
        self._payload = {"runs": [], "groups": []}

    def _connect(self):
        if self._conn is None:
            if not os.path.isfile(self.db_path):
                return None
            uri = "file:{}?mode=ro".format(urllib.parse.quote(os.path.abspath(self.db_path)))
            self._conn = sqlite3.connect(uri, uri=True, check_same_thread=False, timeout=5.0)
        return self._conn

    def poll(self):
        with self.lock:
            if time.time() - self._polled < POLL_S:
                return
            self._polled = time.time()
            try:
                self.error = self._read()
            except (sqlite3.Error, ValueError, OSError) as e:
                self.error = "{}: {}".format(self.db_path, e)

    def _read(self):
        """Read what changed; returns what stops it (nothing: None)."""
        conn = self._connect()
        if conn is None:
            return "waiting for the results database {}".format(self.db_path)
        runs = conn.execute(
            "SELECT r.id, r.task, r.agent, r.seed, r.config, r.run_dir, r.status, r.error, r.started, "
            "(SELECT COUNT(*) FROM episodes e WHERE e.run_id = r.id), r.config_hash FROM runs r "
            "ORDER BY r.id").fetchall()
        queued = []
        if conn.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'queued'").fetchone():
            queued = conn.execute("SELECT config_hash, task, agent, seed, config FROM queued ORDER BY rowid").fetchall()
        sweeping = _writer_alive(self.db_path + ".lock")
        signature = (tuple((r[0], r[6], r[8], r[9]) for r in runs), tuple(q[0] for q in queued), sweeping)
        if signature == self._signature:
            return None
        for rid, task, agent, seed, config, run_dir, status, error, started, count, job_hash in runs:
            if status == "running" and job_hash and not sweeping:
                status, error = "stopped", "its sweep is gone (run the sweep again to run it)"
            sig = (status, started, count)
            known = self._runs.get(rid)
            if known is not None and known["sig"] == sig:
                continue
            spec, label = _read_config(task, agent, config)
            rows = []
            if spec is not None:
                query = ("SELECT episode, mode, return, steps, metrics FROM episodes WHERE run_id = ? "
                         "ORDER BY episode, mode")
                for e, m, r, s, x in conn.execute(query, (rid,)):
                    try:
                        metrics = json.loads(x)
                    except ValueError:
                        continue
                    if isinstance(metrics, dict):
                        rows.append(row_data(spec, EpisodeRow(e, m, r, s, metrics)))
            self._runs[rid] = {"sig": sig, "rows": rows, "run": {
                "id": rid, "task": task, "agent": agent, "seed": seed, "group": label, "status": status,
                "error": error, "run_dir": run_dir, "episodes": sum(1 for r in rows if r[1] == "train"),
                "last_return": next((r[2] for r in reversed(rows) if r[1] == "train"), None),
                "figure": spec.test_label if spec else None}}
        waiting = []
        for job_hash, task, agent, seed, config in queued:
            spec, label = _read_config(task, agent, config)
            waiting.append({"id": None, "task": task, "agent": agent, "seed": seed, "group": label,
                            "status": "queued" if sweeping else "stopped",
                            "error": None if sweeping else "its sweep is gone before it started",
                            "run_dir": None, "episodes": 0, "last_return": None,
                            "figure": spec.test_label if spec else None})
        self._signature = signature
        self.version += 1
        self._payload = {"runs": [v["run"] for _, v in sorted(self._runs.items())] + waiting,
                         "groups": self._groups(waiting)}
        return None

    def _groups(self, waiting):
        """Per group of settings (every seed): the mean training return and mean test
        figure by episode, over the runs that reached it."""
        groups = {}
        for v in [v for _, v in sorted(self._runs.items())] + [{"run": w, "rows": []} for w in waiting]:
            groups.setdefault(v["run"]["group"], []).append(v)
        out = []
        for name, members in groups.items():
            train, test = {}, {}
            for v in members:
                for episode, mode, ret, _, figure, _ in v["rows"]:
                    if mode == "train" and ret is not None:
                        train.setdefault(episode, []).append(ret)
                    elif mode == "test" and figure is not None:
                        test.setdefault(episode, []).append(figure)
            out.append({"name": name, "runs": len(members), "figure": members[0]["run"]["figure"],
                        "states": {s: sum(1 for v in members if v["run"]["status"] == s)
                                   for s in STATES},
                        "train": [[e, sum(r) / len(r)] for e, r in sorted(train.items())],
                        "test": [[e, sum(r) / len(r)] for e, r in sorted(test.items())]})
        return out

    def state(self, have):
        self.poll()
        with self.lock:
            out = {"kind": self.kind, "source": self.db_path, "error": self.error, "version": self.version,
                   "tag": state_tag([self.error, self.version])}
            if have.get("version") != self.version:
                out.update(self._payload)
            return out

    def close(self):
        with self.lock:
            if self._conn is not None:
                self._conn.close()
                self._conn = None


def _read_config(task, agent, config):
    """(TaskSpec, group label) of a database row's configuration; (None, a label saying
    so) when it is not one brickrl can read."""
    from ..runs.config import RunConfig
    from ..tasks import task_spec

    try:
        cfg = RunConfig.from_dict(json.loads(config))
        return task_spec(cfg.task), settings_label(cfg, seed=False)
    except (ValueError, TypeError, KeyError, AttributeError):
        return None, "{} {} (its configuration is unreadable)".format(task, agent)


def follower(source, kind=None):
    """The follower of ``source``: a results database (an SQLite file) or a run directory;
    ``kind`` ("run" or "sweep") says which for a source not yet written."""
    if kind is None and os.path.isfile(source):
        with open(source, "rb") as f:
            if f.read(16) != b"SQLite format 3\x00":
                raise ValueError("{} is neither a run directory nor a results database".format(source))
        kind = "sweep"
    return SweepFollower(source) if kind == "sweep" else RunFollower(source)
