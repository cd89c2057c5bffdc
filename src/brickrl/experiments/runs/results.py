"""The results database: every run and every episode, in one SQLite file.

Standard-library ``sqlite3`` in WAL mode, so that readers never block the workers and
parallel workers can write to one file: each write is one short ``BEGIN IMMEDIATE``
transaction, and a busy database is waited for (``busy_timeout``), never skipped. A
run is inserted as ``running`` before its first episode and becomes ``complete``
only with its summary, in the same transaction as its last episode rows; a run that
raises becomes ``failed`` with its error, so nothing half-done looks complete. Episode
rows come in batches (the trainer commits them at its store saves, ``trainer.SAVE_STEPS``),
one transaction each: the run directory's log is the record a resumed run starts from,
and the database is its copy, rewritten from the log on resume. A sweep's run has the
hash of its configuration (``config_hash``), so that a sweep run again finds it. While
a sweep runs, the runs it has yet to start are listed in ``queued`` (for its live page),
each removed as it starts, all when the sweep ends.
"""

import contextlib
import json
import sqlite3
import time

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    task TEXT NOT NULL,
    agent TEXT NOT NULL,
    seed INTEGER NOT NULL,
    config TEXT NOT NULL,
    run_dir TEXT,
    status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'failed')),
    started REAL NOT NULL,
    finished REAL,
    error TEXT,
    summary TEXT,
    config_hash TEXT
);
CREATE TABLE IF NOT EXISTS episodes (
    run_id INTEGER NOT NULL REFERENCES runs(id),
    episode INTEGER NOT NULL,
    mode TEXT NOT NULL CHECK (mode IN ('train', 'test')),
    return REAL NOT NULL,
    steps INTEGER NOT NULL,
    metrics TEXT NOT NULL,
    PRIMARY KEY (run_id, episode, mode)
);
CREATE TABLE IF NOT EXISTS queued (
    config_hash TEXT PRIMARY KEY,
    task TEXT NOT NULL,
    agent TEXT NOT NULL,
    seed INTEGER NOT NULL,
    config TEXT NOT NULL
);
"""


class ResultsDB:
    """A connection to a results file (created if missing).

    Args:
        path: the SQLite file.
        timeout_s: how long a writer waits for another to finish.
    """

    def __init__(self, path, timeout_s=60.0):
        self.path = str(path)
        with self._named():
            self.conn = sqlite3.connect(self.path, timeout=timeout_s, isolation_level=None)
            self.conn.execute("PRAGMA busy_timeout = {}".format(int(timeout_s * 1000)))
            self.conn.execute("PRAGMA journal_mode = WAL")
            # Under WAL a commit survives a crash of the process; NORMAL risks only the last
            # commits on a power cut, which the run directory's log (synced) brings back on resume.
            self.conn.execute("PRAGMA synchronous = NORMAL")
            self.conn.execute("PRAGMA foreign_keys = ON")
        self._write(self._schema)

    @contextlib.contextmanager
    def _named(self):
        """SQLite's errors ("database or disk is full", "disk I/O error") naming the file."""
        try:
            yield
        except sqlite3.Error as e:
            if self.path in str(e):
                raise
            raise type(e)("results database {}: {}".format(self.path, e)) from None

    @staticmethod
    def _schema(c):
        for statement in SCHEMA.split(";"):
            if statement.strip():
                c.execute(statement)
        # A database made before runs had a configuration hash gets the column.
        if "config_hash" not in [row[1] for row in c.execute("PRAGMA table_info(runs)")]:
            c.execute("ALTER TABLE runs ADD COLUMN config_hash TEXT")

    def _write(self, body):
        c = self.conn
        with self._named():
            c.execute("BEGIN IMMEDIATE")
            try:
                result = body(c)
            except BaseException:
                if c.in_transaction:
                    c.execute("ROLLBACK")
                raise
            c.execute("COMMIT")
        return result

    def start_run(self, task, agent, seed, config, run_dir=None, config_hash=None):
        """Insert a run as running; returns its id. A run directory, or a configuration
        hash, is one run: starting it again (a resumed or repeated run) reuses its row,
        and its episodes are recorded afresh."""

        def body(c):
            row = None
            if config_hash:
                row = c.execute("SELECT id FROM runs WHERE config_hash = ?", (config_hash,)).fetchone()
            if row is None and run_dir:
                row = c.execute("SELECT id FROM runs WHERE run_dir = ?", (run_dir,)).fetchone()
            values = (task, agent, seed, json.dumps(config, sort_keys=True), time.time(), run_dir, config_hash)
            if config_hash:
                c.execute("DELETE FROM queued WHERE config_hash = ?", (config_hash,))
            if row is None:
                return c.execute("INSERT INTO runs (task, agent, seed, config, started, run_dir, config_hash, status) "
                                 "VALUES (?, ?, ?, ?, ?, ?, ?, 'running')", values).lastrowid
            c.execute("DELETE FROM episodes WHERE run_id = ?", (row[0],))
            c.execute("UPDATE runs SET task = ?, agent = ?, seed = ?, config = ?, started = ?, run_dir = ?, "
                      "config_hash = ?, status = 'running', finished = NULL, error = NULL, summary = NULL "
                      "WHERE id = ?", values + (row[0],))
            return row[0]

        return self._write(body)

    @staticmethod
    def _insert(c, run_id, rows):
        data = [(run_id, e, m, float(r), int(s), json.dumps(x, sort_keys=True)) for e, m, r, s, x in rows]
        c.executemany("INSERT OR REPLACE INTO episodes (run_id, episode, mode, return, steps, metrics) "
                      "VALUES (?, ?, ?, ?, ?, ?)", data)

    def add_episodes(self, run_id, rows):
        """Record episodes, in one transaction: (episode, mode, return, steps, metrics dict) tuples."""
        self._write(lambda c: self._insert(c, run_id, rows))

    def finish_run(self, run_id, summary, rows=()):
        """Mark a run complete with its summary, recording its last episode ``rows`` in the same transaction."""

        def body(c):
            self._insert(c, run_id, rows)
            c.execute("UPDATE runs SET status = 'complete', finished = ?, summary = ? WHERE id = ?",
                      (time.time(), json.dumps(summary, sort_keys=True), run_id))

        self._write(body)

    def fail_run(self, run_id, error, rows=()):
        """Mark a run failed with its error, recording the episode ``rows`` it had not yet recorded."""

        def body(c):
            self._insert(c, run_id, rows)
            c.execute("UPDATE runs SET status = 'failed', finished = ?, error = ? WHERE id = ?",
                      (time.time(), str(error), run_id))

        self._write(body)

    def queue_runs(self, runs):
        """List the runs a sweep is about to start, ``(task, agent, seed, config, config_hash)``
        tuples, in place of any list an earlier sweep left."""

        def body(c):
            c.execute("DELETE FROM queued")
            c.executemany("INSERT OR REPLACE INTO queued (task, agent, seed, config, config_hash) "
                          "VALUES (?, ?, ?, ?, ?)", [(t, a, s, json.dumps(x, sort_keys=True), h) for t, a, s, x, h in runs])

        self._write(body)

    def clear_queue(self):
        """The sweep has ended: the runs it did not start are no longer queued."""
        self._write(lambda c: c.execute("DELETE FROM queued"))

    def runs(self, status=None):
        """All runs as dicts (config and summary decoded), oldest first."""
        query = "SELECT id, task, agent, seed, config, run_dir, status, error, summary, config_hash FROM runs"
        args = ()
        if status:
            query += " WHERE status = ?"
            args = (status,)
        out = []
        for row in self.conn.execute(query + " ORDER BY id", args):
            rid, task, agent, seed, config, run_dir, st, error, summary, config_hash = row
            out.append({"id": rid, "task": task, "agent": agent, "seed": seed, "config": json.loads(config),
                        "run_dir": run_dir, "status": st, "error": error, "config_hash": config_hash,
                        "summary": json.loads(summary) if summary else None})
        return out

    def by_hash(self):
        """{config_hash: (status, run_dir)} of the runs that have one."""
        return {h: (st, d) for h, st, d in self.conn.execute(
            "SELECT config_hash, status, run_dir FROM runs WHERE config_hash IS NOT NULL")}

    def episodes(self, run_id, mode=None):
        """A run's episodes as dicts, in order."""
        query = "SELECT episode, mode, return, steps, metrics FROM episodes WHERE run_id = ?"
        args = [run_id]
        if mode:
            query += " AND mode = ?"
            args.append(mode)
        return [{"episode": e, "mode": m, "return": r, "steps": s, **json.loads(x)}
                for e, m, r, s, x in self.conn.execute(query + " ORDER BY episode, mode", args)]

    def close(self):
        self.conn.close()


class Recorder:
    """What a worker records instead of writing a database: the same calls as
    ``ResultsDB``'s (``start_run``, ``add_episodes``, ``finish_run``, ``fail_run``),
    kept in memory for the client to write; each ``start_run`` is a new run (a batch
    records several, a run started again records afresh)."""

    def __init__(self):
        self.rows = {}

    def start_run(self, *args, **kwargs):
        run_id = len(self.rows) + 1
        self.rows[run_id] = {}
        return run_id

    def add_episodes(self, run_id, rows):
        for row in rows:
            self.rows[run_id][(row[0], row[1])] = row

    def finish_run(self, run_id, summary, rows=()):
        self.add_episodes(run_id, rows)

    def fail_run(self, run_id, error, rows=()):
        self.add_episodes(run_id, rows)

    def episodes(self, run_id=None):
        """The rows of run ``run_id`` (default: the last started), in order."""
        rows = self.rows[run_id or len(self.rows)] if self.rows else {}
        return sorted(rows.values(), key=lambda r: (r[0], r[1]))
