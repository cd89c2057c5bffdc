"""A run directory's files: created, checked, resumed, read; never left looking complete.

A run directory holds ``config.json``, ``episodes.jsonl`` (one line per episode),
the agent's store (``agent.store*``), ``status.json`` (running, complete or failed),
``traces/`` (``traces.py``) and, only when the run is complete, ``summary.json``. JSON
files are written to a temporary name, synced and renamed, so a crash leaves the old
file or the new one.
"""

import json
import os

from .rows import EpisodeRow
from .runconfig import RunConfig, resumable


def atomic_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=2, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def check_dir(run_dir, config, resume):
    """Refuse a run directory that cannot take this run; changes nothing."""
    config_path = os.path.join(run_dir, "config.json")
    if not resume:
        if os.path.exists(config_path):
            raise ValueError("{} already holds a run; use --resume to continue it, or another --out".format(run_dir))
        return
    if not os.path.isfile(config_path):
        raise ValueError("no run to resume in {} (no config.json)".format(run_dir))
    with open(config_path) as f:
        saved = RunConfig.from_dict(json.load(f)).to_dict()
    wanted = config.to_dict()
    changed = sorted(k for k in wanted if k not in resumable() and saved.get(k) != wanted[k])
    if changed:
        raise ValueError("{} holds a run with other settings ({}: {}); it cannot be resumed as this one".format(
            run_dir, ", ".join(changed), ", ".join("{!r} not {!r}".format(saved.get(k), wanted[k]) for k in changed)))


def prepare_dir(run_dir, config, resume):
    """Create a run directory, or open one to resume; returns the episode rows so far."""
    config_path = os.path.join(run_dir, "config.json")
    if resume:
        # Until it completes again, the run must not look complete.
        if os.path.exists(os.path.join(run_dir, "summary.json")):
            os.remove(os.path.join(run_dir, "summary.json"))
        atomic_json(os.path.join(run_dir, "status.json"), {"status": "running"})
        atomic_json(config_path, config.to_dict())
        return read_rows(run_dir)
    os.makedirs(run_dir, exist_ok=True)
    atomic_json(os.path.join(run_dir, "status.json"), {"status": "running"})
    atomic_json(config_path, config.to_dict())
    return []


def _lines(rows):
    return "".join(json.dumps(row.to_json(), sort_keys=True) + "\n" for row in rows)


def append_rows(run_dir, rows):
    with open(os.path.join(run_dir, "episodes.jsonl"), "a") as f:
        f.write(_lines(rows))
        f.flush()


def write_rows(run_dir, rows):
    """Replace the log with ``rows`` (dropping a torn last line), atomically."""
    path = os.path.join(run_dir, "episodes.jsonl")
    with open(path + ".tmp", "w") as f:
        f.write(_lines(rows))
        f.flush()
        os.fsync(f.fileno())
    os.replace(path + ".tmp", path)


def read_rows(run_dir):
    """The ``EpisodeRow``s of a run directory; a torn last line (a crash) is dropped."""
    path = os.path.join(run_dir, "episodes.jsonl")
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for line in f:
            try:
                d = json.loads(line)
            except ValueError:
                break
            rows.append(EpisodeRow.from_json(d))
    return rows


def load_run(run_dir):
    """(config, status, summary or None) of a run directory."""
    config_path = os.path.join(run_dir, "config.json")
    if not os.path.isdir(run_dir):
        raise ValueError("run directory not found: {}".format(run_dir))
    if not os.path.isfile(config_path):
        raise ValueError("{} is not a brickrl run (no config.json)".format(run_dir))
    with open(config_path) as f:
        config = RunConfig.from_dict(json.load(f))
    status = {"status": "unknown"}
    if os.path.isfile(os.path.join(run_dir, "status.json")):
        with open(os.path.join(run_dir, "status.json")) as f:
            status = json.load(f)
    summary = None
    if os.path.isfile(os.path.join(run_dir, "summary.json")):
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    return config, status, summary
