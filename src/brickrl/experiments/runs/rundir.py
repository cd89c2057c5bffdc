"""A run directory's files: created, checked, resumed, read; never left looking complete.

A run directory holds ``config.json`` (the ``RunConfig``, plus the run's ``identity``,
also kept in its store, and the sha256 of its pinned reward ``reward.py``, if any),
``episodes.jsonl`` (one line per episode, with a CRC-32 of it), the agent's store (``agent.store*``),
``status.json`` (running, complete or failed), ``traces/`` (``traces.py``), while a
writer works ``writer.lock`` (``lock.py``) and, only when the run is complete,
``summary.json``. JSON files are written to a temporary name, synced and renamed, so
a crash leaves the old file or the new one.

A run directory may come from someone else, so everything read here is checked: any
damage is a ``ValueError`` of one line naming the file and what is wrong with it.
Before anything is opened, brickrl's files in it must be regular files (no symbolic
links, which could lead reads or writes outside it, no named pipes, devices or
folders, ``check_files``) of bounded sizes, and a complete run's log must agree with
its summary (``check_summary``), so that a cut, zeroed or grown log is never reported
as another run's figures.
"""

import contextlib
import errno
import hashlib
import json
import math
import os
import shutil
import stat
import uuid
import zlib

from .lock import LOCK
from .rows import EpisodeRow
from .config import RunConfig, resumable
from .schedule import TestSchedule
from ..tasks import task_spec

STATUSES = ("running", "complete", "failed")
META = ("identity", "reward_sha256")
"""``config.json``'s keys beside the ``RunConfig``'s."""


MAX_JSON_BYTES = 16 << 20
"""The largest ``config.json``, ``status.json`` or ``summary.json`` read."""
MAX_STORE_BYTES = 64 << 20
"""The largest store file opened (a beacon SOQ table is 32 KB, a linear agent's less)."""
MAX_LINE_BYTES = 1 << 20
"""The longest log line read (a row is a few hundred bytes)."""
NAMES = ("config.json", "status.json", "summary.json", "episodes.jsonl", "agent.store", "reward.py", "writer.lock")
"""The beginnings of the names brickrl keeps in a run directory (beside ``traces/``)."""


class RunDamaged(ValueError):
    """A file of a run directory is not what brickrl wrote."""


def _kind(mode):
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe"),
                       (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def check_files(run_dir):
    """Refuse a run directory whose brickrl files are not regular files in it (a symbolic
    link could lead a read or a write outside it; a named pipe or device would hang or
    never end) or whose store files exceed ``MAX_STORE_BYTES``; ``traces`` must be a
    folder holding regular files. Looks with ``lstat``, following nothing."""
    try:
        names = os.listdir(run_dir)
    except OSError as e:
        raise RunDamaged("{}: cannot be listed: {}".format(run_dir, e.strerror or e)) from None
    for name in names:
        path = os.path.join(run_dir, name)
        if name == "traces":
            st = os.lstat(path)
            if not stat.S_ISDIR(st.st_mode):
                raise RunDamaged("{} is {}, not a folder of traces".format(path, _kind(st.st_mode)))
            for trace in os.listdir(path):
                _regular(os.path.join(path, trace))
        elif name.startswith(NAMES):
            st = _regular(path)
            if name.startswith("agent.store") and st.st_size > MAX_STORE_BYTES:
                raise RunDamaged("{}: {} bytes, more than a store holds ({} at most)".format(
                    path, st.st_size, MAX_STORE_BYTES))


def _regular(path):
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISREG(st.st_mode):
        raise RunDamaged("{} is {}; a run directory holds only regular files".format(path, _kind(st.st_mode)))
    return st


def open_regular(path, limit=None):
    """A binary file object of ``path``, opened only if it is a regular file (not
    through a symbolic link, not blocking on a named pipe) of at most ``limit`` bytes."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as e:
        if e.errno == errno.ELOOP:
            raise RunDamaged("{} is a symbolic link; a run directory holds only regular files".format(path)) from None
        raise RunDamaged("{}: cannot be read: {}".format(path, e.strerror or e)) from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        raise RunDamaged("{} is {}; a run directory holds only regular files".format(path, _kind(st.st_mode)))
    if limit is not None and st.st_size > limit:
        os.close(fd)
        raise RunDamaged("{}: {} bytes, more than brickrl writes there ({} at most)".format(path, st.st_size, limit))
    return os.fdopen(fd, "rb")


@contextlib.contextmanager
def writing(path, tmp=None):
    """A write's OSError naming ``path`` (a full disk says only "No space left on
    device"); ``tmp``, a temporary file of it, is removed if the write fails."""
    try:
        yield
    except OSError as e:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)
        if e.filename:
            raise
        raise OSError(e.errno, e.strerror, path) from None


def atomic_json(path, data):
    tmp = path + ".tmp"
    with writing(path, tmp):
        with open(tmp, "w") as f:
            json.dump(data, f, indent=2, sort_keys=True)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)


def _text(path, limit=MAX_JSON_BYTES):
    try:
        with open_regular(path, limit) as f:
            data = f.read()
    except OSError as e:
        raise RunDamaged("{}: cannot be read: {}".format(path, e.strerror or e)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise RunDamaged("{}: not UTF-8 text (byte 0x{:02x} at {})".format(path, data[e.start], e.start)) from None


def read_json(path, what="a JSON object"):
    """The JSON object in ``path``; RunDamaged naming the file otherwise."""
    try:
        data = json.loads(_text(path))
    except ValueError as e:
        if isinstance(e, RunDamaged):
            raise
        raise RunDamaged("{}: not valid JSON ({})".format(path, e)) from None
    if not isinstance(data, dict):
        raise RunDamaged("{}: should hold {}, holds {}".format(path, what, json.dumps(data)[:40]))
    return data


def read_config(run_dir):
    """(RunConfig, meta) of ``config.json``; meta holds the keys of ``META`` it has."""
    path = os.path.join(run_dir, "config.json")
    data = read_json(path, "a run configuration")
    try:
        config = RunConfig.from_dict(data).check()
        task_spec(config.task).resolve(config.task_params)  # each option in its documented range
    except (ValueError, TypeError) as e:
        raise RunDamaged("{}: {}".format(path, e)) from None
    meta = {k: data[k] for k in META if k in data}
    for k, v in meta.items():
        if not isinstance(v, str):
            raise RunDamaged("{}: {} must be a string, got {!r}".format(path, k, v))
    check_identity(run_dir, data, meta.get("identity"))
    return config, meta


def check_dir(run_dir, config, resume):
    """Refuse a run directory that cannot take this run; changes nothing."""
    config_path = os.path.join(run_dir, "config.json")
    if os.path.isdir(run_dir):
        check_files(run_dir)
    if not resume:
        if os.path.exists(config_path):
            raise ValueError("{} already holds a run; use --resume to continue it, or another --out".format(run_dir))
        return
    if not os.path.isfile(config_path):
        raise ValueError("no run to resume in {} (no config.json)".format(run_dir))
    saved = read_config(run_dir)[0].to_dict()
    wanted = config.to_dict()
    changed = sorted(k for k in wanted if k not in resumable() and saved.get(k) != wanted[k])
    if changed:
        raise ValueError("{} holds a run with other settings ({}: {}); it cannot be resumed as this one".format(
            run_dir, ", ".join(changed), ", ".join("{!r} not {!r}".format(saved.get(k), wanted[k]) for k in changed)))


def settings_hash(data):
    """A hash of the settings a run cannot change on resume (``resumable`` ones excluded),
    over the ``RunConfig`` keys that ``data`` (a config dict as written) holds: a setting
    added in a later version, absent from an older run's file, does not change it."""
    fields = set(RunConfig.__dataclass_fields__) - set(resumable())
    data = {k: v for k, v in data.items() if k in fields}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def new_identity(config):
    """A run's identity: unique (so that a store copied from another run is recognised)
    and bound to its settings (so that a config.json changed after training is)."""
    return "{}-{}".format(uuid.uuid4().hex, settings_hash(config.to_dict()))


def check_identity(run_dir, data, identity):
    """Refuse a ``config.json`` (``data``, as read) whose settings are not those its
    identity was made from."""
    if identity is not None and identity.rsplit("-", 1)[-1] != settings_hash(data):
        raise RunDamaged("{}: its settings are not the ones the run was trained with (they changed after "
                         "training)".format(os.path.join(run_dir, "config.json")))


def prepare_dir(run_dir, config, resume, meta):
    """Create a run directory, or open one to resume; returns the episode rows so far.

    ``meta`` (``META`` keys, and ``resolved``: what the run used, for people to read)
    is written into ``config.json`` beside the config."""
    config_path = os.path.join(run_dir, "config.json")
    rows = read_rows(run_dir) if resume else []
    os.makedirs(run_dir, exist_ok=True)
    if resume and os.path.exists(os.path.join(run_dir, "summary.json")):
        # Until it completes again, the run must not look complete.
        os.remove(os.path.join(run_dir, "summary.json"))
    atomic_json(os.path.join(run_dir, "status.json"), {"status": "running"})
    data = config.to_dict()
    if resume:
        # The file keeps the keys it was written with (its identity's hash is over them);
        # only what a resume may change is updated.
        data = dict(read_json(config_path, "a run configuration"))
        data.update((k, getattr(config, k)) for k in resumable())
    atomic_json(config_path, dict(data, **meta))
    return rows


def _crc(data):
    return zlib.crc32(json.dumps(data, sort_keys=True).encode())


def _line(row):
    """One log line: the row and a CRC-32 of it, so that a changed line is found."""
    data = row.to_json()
    return json.dumps(dict(data, crc=_crc(data)), sort_keys=True) + "\n"


def _lines(rows):
    return "".join(_line(row) for row in rows)


def append_rows(run_dir, rows):
    path = os.path.join(run_dir, "episodes.jsonl")
    with writing(path), open(path, "a") as f:
        f.write(_lines(rows))
        f.flush()


def sync_rows(run_dir):
    """Make the log's appended lines durable (``append_rows`` only hands them to the
    system, which keeps them through a killed process but not a power cut)."""
    path = os.path.join(run_dir, "episodes.jsonl")
    with writing(path), open(path, "a") as f:
        os.fsync(f.fileno())


def write_rows(run_dir, rows):
    """Replace the log with ``rows`` (dropping a torn last line), atomically."""
    path = os.path.join(run_dir, "episodes.jsonl")
    with writing(path, path + ".tmp"):
        with open(path + ".tmp", "w") as f:
            f.write(_lines(rows))
            f.flush()
            os.fsync(f.fileno())
        os.replace(path + ".tmp", path)


def _number(v):
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def _crc_of_line(line, crc):
    """Whether ``line`` (bytes) is the line ``_line`` writes for a row of CRC ``crc``:
    its key ``crc`` sorts first, so the rest is the row as ``_crc`` dumps it, and its
    CRC is found without encoding the row again (a third of a log's reading)."""
    prefix = b'{"crc": %d, ' % crc
    return line.startswith(prefix) and zlib.crc32(b"{" + line[len(prefix):]) == crc


def _row(data, line=b""):
    """The EpisodeRow of one decoded line (``line``: its bytes), or the reason it is none."""
    if not isinstance(data, dict):
        return "not a JSON object"
    if "crc" in data:  # lines written before rows had one have none
        crc = data.pop("crc")
        if not (_number(crc) and isinstance(crc, int) and _crc_of_line(line, crc)) and crc != _crc(data):
            return "its checksum does not match (the line was changed)"
    for key in ("episode", "mode", "return", "steps", "metrics"):
        if key not in data:
            return "no {!r}".format(key)
    if isinstance(data["episode"], bool) or not isinstance(data["episode"], int) or data["episode"] < 0:
        return "episode {!r} is not a count".format(data["episode"])
    if data["mode"] not in ("train", "test"):
        return "mode {!r} is neither train nor test".format(data["mode"])
    if not _number(data["return"]):
        return "return {!r} is not a number".format(data["return"])
    if isinstance(data["steps"], bool) or not isinstance(data["steps"], int) or data["steps"] < 0:
        return "steps {!r} is not a count".format(data["steps"])
    if not isinstance(data["metrics"], dict):
        return "metrics is not a JSON object"
    return EpisodeRow.from_json(data)


def read_rows(run_dir, limit=None):
    """The ``EpisodeRow``s of a run directory; a torn tail (a crash while the last
    episode's lines were written: a cut line, or a training row without the test row
    written with it) is dropped; any other damage is RunDamaged naming the line.

    Read as a stream in one pass (lines of at most ``MAX_LINE_BYTES``); with ``limit``,
    reading stops after ``limit`` + 2 rows (a log longer than a summary says, by at
    least a training episode and its test)."""
    path = os.path.join(run_dir, "episodes.jsonl")
    if not os.path.lexists(path):
        return []
    config_path = os.path.join(run_dir, "config.json")
    config = read_config(run_dir)[0] if os.path.isfile(config_path) else None
    rows, seen = [], set()
    trained = 0
    schedule = TestSchedule(config) if config is not None else None
    number = 0
    with open_regular(path) as f:
        while limit is None or len(rows) <= limit + 1:
            raw = f.readline(MAX_LINE_BYTES + 1)
            if not raw:
                break
            number += 1
            torn = not raw.endswith(b"\n")
            if torn and len(raw) > MAX_LINE_BYTES:
                raise RunDamaged("{} line {}: longer than {} bytes (no row is)".format(path, number, MAX_LINE_BYTES))
            line = raw.rstrip(b"\n")
            if not line:
                continue
            try:
                row = _row(json.loads(line.decode("utf-8")), line)
            except ValueError:  # not JSON, or not UTF-8
                if torn:  # no newline after it: cut by a crash
                    break
                row = "not valid JSON"
            if isinstance(row, str):
                raise RunDamaged("{} line {}: {}".format(path, number, row))
            if (row.episode, row.mode) in seen:
                raise RunDamaged("{} line {}: {} episode {} appears twice".format(path, number, row.mode, row.episode))
            # Training episodes come in order from 0; a test follows the training episode it tests.
            if (row.mode == "train" and row.episode != trained) or (row.mode == "test" and row.episode != trained - 1):
                raise RunDamaged("{} line {}: {} episode {} out of order (after {} training episodes)".format(
                    path, number, row.mode, row.episode, trained))
            if row.mode == "train" and schedule is not None and schedule.due():
                raise RunDamaged("{} line {}: the test of episode {} is missing".format(path, number, row.episode - 1))
            seen.add((row.episode, row.mode))
            rows.append(row)
            if schedule is not None:
                schedule.feed(row)
            trained += row.mode == "train"
    if schedule is not None and schedule.due():
        rows.pop()
    return rows


SUMMARY_FREE = ("seconds", "store_bytes_written", "store_write_calls", "agent_updates")
"""A summary's figures that do not come from the log's rows."""


def check_summary(run_dir, config, summary, rows):
    """Why a complete run's log ``rows`` are not the ones its ``summary`` was made from
    (None if they are): the counts of training and test rows, and every figure the
    summary computes from rows, recomputed."""
    from .run import summarize

    path = os.path.join(run_dir, "episodes.jsonl")
    train = sum(1 for r in rows if r.mode == "train")
    if (train, len(rows) - train) != (summary["train_episodes"], summary["test_episodes"]):
        return "{} holds {}{} training and {} test rows, summary.json says {} and {}".format(
            path, "at least " if len(rows) > summary["train_episodes"] + summary["test_episodes"] else "",
            train, len(rows) - train, summary["train_episodes"], summary["test_episodes"])
    try:
        again = summarize(config, rows)
    except (KeyError, TypeError, ValueError, ArithmeticError):
        return "{}'s rows do not hold the {} task's figures".format(path, config.task)
    for key in sorted(again):
        if key in summary and key not in SUMMARY_FREE and json.dumps(again[key]) != json.dumps(summary[key]):
            return "{}'s rows give {} {}, summary.json says {}".format(
                path, key, json.dumps(again[key])[:40], json.dumps(summary[key])[:40])
    return None


_SAID = set()


def _say_once(say, message):
    """Say ``message`` once in this process (a command loads its run more than once)."""
    if say is not None and message not in _SAID:
        _SAID.add(message)
        say(message)


def load_run(run_dir, accept_loss=False, say=None):
    """(config, status, summary or None) of a run directory, each checked: its files
    (``check_files``) and, for a run with a summary, its log against it
    (``check_summary``): RunDamaged naming the file, or with ``accept_loss`` a line
    said and the log's rows taken as they are."""
    if not os.path.isdir(run_dir):
        raise ValueError("run directory not found: {}".format(run_dir))
    check_files(run_dir)
    if not os.path.isfile(os.path.join(run_dir, "config.json")):
        raise ValueError("{} is not a brickrl run (no config.json)".format(run_dir))
    config, _ = read_config(run_dir)
    status = {"status": "unknown"}
    status_path = os.path.join(run_dir, "status.json")
    if os.path.isfile(status_path):
        status = read_json(status_path, "the run's status")
        if status.get("status") not in STATUSES:
            raise RunDamaged("{}: status {!r} is not one of {}".format(status_path, status.get("status"),
                                                                        ", ".join(STATUSES)))
    summary = None
    summary_path = os.path.join(run_dir, "summary.json")
    if status["status"] == "complete" and not os.path.isfile(summary_path):
        damage = "{} says the run is complete, but its summary.json is missing".format(status_path)
        if not accept_loss:
            raise RunDamaged("{}: the run is damaged; give --accept-loss to use what the log holds".format(damage))
        _say_once(say, "{}; going on with the log (--accept-loss)".format(damage))
    if os.path.isfile(summary_path):
        summary = read_json(summary_path, "the run's summary")
        for key in ("train_episodes", "test_episodes"):
            if isinstance(summary.get(key), bool) or not isinstance(summary.get(key), int):
                raise RunDamaged("{}: {} {!r} is not a count".format(summary_path, key, summary.get(key)))
        rows = read_rows(run_dir, limit=summary["train_episodes"] + summary["test_episodes"])
        damage = check_summary(run_dir, config, summary, rows)
        if damage and not accept_loss:
            raise RunDamaged("{}: the run is damaged; give --accept-loss to use what the log holds".format(damage))
        if damage:
            _say_once(say, "{}; going on with the log's {} rows (--accept-loss)".format(damage, len(rows)))
    return config, status, summary


RUN_FILES = ("config.json", "episodes.jsonl", "status.json", "summary.json", "reward.py", "agent.store",
             "agent.store.1", "agent.store.log", "traces")
"""Everything a run directory holds besides its writer's lock (and their temporary names)."""


def _ours(name):
    return name in RUN_FILES or (name.endswith(".tmp") and name[:-4] in RUN_FILES) or name.startswith(LOCK)


def holds_no_run(run_dir):
    """Whether an existing ``run_dir`` holds nothing of a run: a writer killed before it
    wrote ``config.json`` leaves at most its lock, its status and temporary files."""
    return all(n == "status.json" or n.endswith(".tmp") or n.startswith(LOCK) for n in os.listdir(run_dir))


def foreign_files(run_dir):
    """The names in ``run_dir`` that brickrl does not write, a few of them as one string ("" if none)."""
    foreign = sorted(n for n in os.listdir(run_dir) if not _ours(n))
    return ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")


def check_clearable(run_dir):
    """Refuse to clear a directory holding files brickrl does not write; changes nothing."""
    foreign = foreign_files(run_dir)
    if foreign:
        raise ValueError("{} holds files a run does not ({}); it was left as it is".format(run_dir, foreign))


def clear_run(run_dir):
    """Delete a run's files (never its lock): ``config.json`` first, so that a clearing
    cut short leaves no run behind, only leftovers a later clearing removes.

    Raises:
        ValueError: ``run_dir`` holds files brickrl does not write (nothing is deleted).
    """
    check_clearable(run_dir)
    names = os.listdir(run_dir)
    for name in sorted(names, key=lambda n: n != "config.json"):
        path = os.path.join(run_dir, name)
        if name.startswith(LOCK):
            continue
        if os.path.isdir(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
