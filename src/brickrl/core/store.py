"""A crash-safe, flash-frugal store for what an agent learned.

The SOQ paper (Xu, Wu, Zhao) shrank its table because writing 20 KB to the EV3 took a
minute; a robot also loses power without warning. A store keeps one agent's table,
counters (``episodes``, which drives the exploration schedule, ``updates``, ``visits``)
and its generator's state, so that training resumes exactly at an episode boundary.

Strategies:
    ``journal`` (default): append only what changed since the last save, as a record
        with a sequence number and a checksum; when the journal reaches
        ``compact_ratio`` times a snapshot's size, write a snapshot instead.
    ``full``: rewrite everything on every save (the SOQ paper's baselines: Q-learning's
        ``QTable`` and SOQ's ``BestActionTable`` rewritten whole after each episode).

Files: ``path`` and ``path + ".1"`` are two snapshot slots, ``path + ".log"`` the
journal. A snapshot always goes to the slot that does not hold the newest valid one,
so a crash while writing it leaves the previous one intact; no rename is needed (on
MicroPython ``os`` has no fsync, and FAT cards do not rename atomically). The journal
is bound to its snapshot by that snapshot's checksum and replays only onto it.

Changes are found by diffing against the last saved copy (no change to agents), in
chunks compared at C speed. Values are kept as float32 (what ``nbytes()`` counts);
a save rounds the values it writes in memory too, so the running agent and a resumed
one hold the same numbers.
"""

from .compat import struct
from .fs import Files
from .store_format import (
    JOURNAL_HEADER_SIZE,
    Corrupt,
    Delta,
    State,
    decode_journal_header,
    decode_snapshot,
    decode_state,
    encode_record,
    encode_snapshot,
    journal_header,
    looks_like_store,
    next_record,
)

__all__ = ["Store", "Recovery", "STRATEGIES"]

STRATEGIES = ("journal", "full")
_CHUNK = 32
_COUNTERS = ("table", "episodes", "updates", "visits", "type", "version")


class Recovery:
    """What ``Store.open`` found.

    Attributes:
        seq: sequence number of the recovered state (0: nothing was ever saved).
        snapshot: the file the state was loaded from, or None.
        replayed: journal records applied after that snapshot.
        discarded: one dict per thing left out, with ``file``, ``reason``, ``bytes``.
        rng_restored: whether the generator's state was restored.
        settings_changed: the agent's settings (alpha, gamma, epsilon, ...) that differ
            from the saved ones; the agent's own are kept.
    """

    def __init__(self):
        self.seq = 0
        self.snapshot = None
        self.replayed = 0
        self.discarded = []
        self.rng_restored = False
        self.settings_changed = []

    def clean(self):
        """Whether nothing was discarded."""
        return not self.discarded

    def to_dict(self):
        return {"seq": self.seq, "snapshot": self.snapshot, "replayed": self.replayed,
                "discarded": list(self.discarded), "rng_restored": self.rng_restored,
                "settings_changed": list(self.settings_changed)}


def _settings(agent):
    data = agent.to_dict()
    settings = dict((k, v) for k, v in data.items() if k not in _COUNTERS)
    settings["table"] = dict((k, v) for k, v in data["table"].items() if k not in agent.table.PACKED)
    return settings


def _round_all(column):
    fmt = "<{}f".format(len(column))
    column[:] = list(struct.unpack(fmt, struct.pack(fmt, *column)))


def _diff(live, saved, floats):
    """Changed indices and their values, found chunk by chunk (a chunk compares at C
    speed). Float columns are rounded to float32 as they are found, in ``live`` too, so
    an entry whose change vanishes in float32 is no change at all."""
    indices = []
    values = []
    n = len(live)
    for start in range(0, n, _CHUNK):
        stop = min(n, start + _CHUNK)
        if live[start:stop] == saved[start:stop]:
            continue
        for i in range(start, stop):
            v = live[i]
            if v != saved[i]:
                if floats:
                    v = struct.unpack("<f", struct.pack("<f", v))[0]
                    live[i] = v
                    if v == saved[i]:
                        continue
                indices.append(i)
                values.append(v)
    return indices, values


def _diff_visits(live, saved):
    items = [(k, n) for k, n in live.items() if saved.get(k) != n]
    items.extend((k, 0) for k in saved if k not in live)
    items.sort()
    return items


def _copy(columns):
    return [list(c) if isinstance(c, list) else bytearray(c) for c in columns]


class Store:
    """The store of one agent (and its generator) at ``path``.

    Args:
        path: the first snapshot file; the others are ``path + ".1"`` and ``path + ".log"``.
        agent: the agent whose table and counters are kept; ``open`` loads into it.
        rng: the agent's generator; its state is kept when it has getstate/setstate.
        strategy: ``"journal"`` or ``"full"``.
        fs: the file system (``core.fs``); default real files.
        compact_ratio: the journal is compacted when it would exceed this many
            snapshots in size (4: at most 25% of journal bytes are rewritten again).
        identity: a string naming the run this store belongs to, kept in each
            snapshot's meta; ``open`` refuses a snapshot of another identity (a store
            copied from another run of the same shape). None: not kept, not checked.

    Attributes:
        seq: the sequence number of the last save (or of the recovered state).
        bytes_written, write_calls: exact totals of every write this store made.
        snapshots: how many of its saves wrote a snapshot.
    """

    def __init__(self, path, agent, rng=None, strategy="journal", fs=None, compact_ratio=4.0, identity=None):
        if strategy not in STRATEGIES:
            raise ValueError("strategy must be one of {}, got {!r}".format(", ".join(STRATEGIES), strategy))
        if isinstance(compact_ratio, bool) or not isinstance(compact_ratio, (int, float)) or not compact_ratio > 0:
            raise ValueError("compact_ratio must be a number > 0, got {!r}".format(compact_ratio))
        self.path = path
        self.slots = (path, path + ".1")
        self.journal = path + ".log"
        self.agent = agent
        self.rng = rng
        self.strategy = strategy
        self.fs = Files() if fs is None else fs
        self.compact_ratio = compact_ratio
        self.identity = identity
        table = getattr(agent, "table", None)
        if not hasattr(table, "layout"):
            raise ValueError("the store cannot keep a {}".format(type(table).__name__))
        self.shape = table.layout()
        self.codes = table.codes()
        self.seq = 0
        self.bytes_written = 0
        self.write_calls = 0
        self.snapshots = 0
        self._opened = False
        self._saved = None
        self._base_slot = None
        self._base_crc = 0
        self._generation = 0
        self._snapshot_size = 0
        self._journal_size = 0
        self._append = False
        self._must_snapshot = True

    # -- opening ----------------------------------------------------------------------

    def open(self):
        """Load the newest valid state into the agent (and generator); see ``Recovery``.

        Damaged or torn content is discarded and reported, never raised.

        Raises:
            ValueError: a file is not a brickrl store, holds another agent or table
                shape, or is of an unsupported format version; nothing is changed.
        """
        files = [self.fs.read(name) for name in self.slots + (self.journal,)]
        for name, data in zip(self.slots + (self.journal,), files):
            if data is not None and not looks_like_store(data):
                raise ValueError("{} is not a brickrl store; it was left untouched".format(name))
        report = Recovery()
        lengths = [len(c) for c in self.agent.table.columns()]
        candidates, generation = self._snapshots(files, report)
        journal = files[2]
        jheader = self._journal_header(journal, report)
        if jheader is not None:
            generation = max(generation, jheader[0])
        base, state = self._newest(candidates, lengths, report)
        self._generation = generation
        self._append = False
        self._journal_size = 0
        self._must_snapshot = base is None
        if base is None:
            self._base_slot = None
            if jheader is not None and len(journal) > JOURNAL_HEADER_SIZE:
                report.discarded.append({"file": self.journal, "reason": "journal without its snapshot",
                                         "bytes": len(journal) - JOURNAL_HEADER_SIZE})
            self.seq = 0
            self._saved = None
            return self._finish(report, None, None)
        gen, seq, slot, meta, _, crc, size = base
        self._base_slot = slot
        self._base_crc = crc
        self._snapshot_size = size
        report.snapshot = self.slots[slot]
        if jheader is not None:
            if jheader[1] == crc:
                seq = self._replay(journal, seq, state, lengths, report)
            elif jheader[0] >= gen and len(journal) > JOURNAL_HEADER_SIZE:
                report.discarded.append({"file": self.journal, "reason": "journal of a lost snapshot",
                                         "bytes": len(journal) - JOURNAL_HEADER_SIZE})
        self.seq = seq
        return self._finish(report, state, meta)

    def _snapshots(self, files, report):
        """The snapshot slots whose headers decode (a foreign one is refused), and the
        highest generation among them."""
        candidates = []
        generation = 0
        for slot in (0, 1):
            data = files[slot]
            if data is None:
                continue
            try:
                gen, seq, meta, reader, crc = decode_snapshot(data)
            except Corrupt as e:
                report.discarded.append({"file": self.slots[slot], "reason": "snapshot: {}".format(e),
                                         "bytes": len(data)})
                continue
            self._check(self.slots[slot], meta)
            generation = max(generation, gen)
            candidates.append((gen, seq, slot, meta, reader, crc, len(data)))
        return candidates, generation

    def _journal_header(self, journal, report):
        if journal is None:
            return None
        try:
            return decode_journal_header(journal)
        except Corrupt as e:
            report.discarded.append({"file": self.journal, "reason": "journal header: {}".format(e),
                                     "bytes": len(journal)})
            return None

    def _newest(self, candidates, lengths, report):
        """(snapshot, state) of the newest snapshot whose body decodes, or (None, None)."""
        candidates.sort(key=lambda c: (c[0], c[1]))
        while candidates:
            base = candidates.pop()
            try:
                return base, decode_state(base[4], self.codes, lengths)
            except Corrupt as e:
                report.discarded.append({"file": self.slots[base[2]], "reason": "snapshot: {}".format(e),
                                         "bytes": base[6]})
        return None, None

    def _check(self, name, meta):
        agent = type(self.agent).__name__
        if meta.get("agent") != agent or meta.get("table") != self.shape:
            raise ValueError("{} holds a {} over {}, not a {} over {}; it was left untouched".format(
                name, meta.get("agent"), meta.get("table"), agent, self.shape))
        if self.identity is not None and meta.get("identity") != self.identity:
            raise ValueError("{} is the store of run {}, not of this run ({}); it was left untouched".format(
                name, meta.get("identity"), self.identity))

    def _replay(self, journal, seq, state, lengths, report):
        pos = JOURNAL_HEADER_SIZE
        while pos < len(journal):
            try:
                rec_seq, delta, end = next_record(journal, pos, self.codes, lengths, self._base_crc)
                if rec_seq != seq + 1:
                    raise Corrupt("sequence {} after {}".format(rec_seq, seq))
            except Corrupt as e:
                report.discarded.append({"file": self.journal, "reason": "record at byte {}: {}".format(pos, e),
                                         "bytes": len(journal) - pos})
                self._must_snapshot = True
                return seq
            _apply(state, delta)
            seq = rec_seq
            report.replayed += 1
            pos = end
        self._append = True
        self._journal_size = len(journal)
        return seq

    def _finish(self, report, state, meta):
        agent = self.agent
        if state is not None:
            columns = agent.table.columns()
            before = _copy(columns)
            for live, col in zip(columns, state.columns):
                live[:] = col
            try:
                type(agent.table).from_dict(agent.table.to_dict())  # the recovered values are a valid table
                agent.restore(state.episodes, state.updates, state.visits)
            except ValueError:
                for live, col in zip(columns, before):  # refused: the agent is as it was
                    live[:] = col
                raise
            if state.rng is not None and hasattr(self.rng, "setstate"):
                self.rng.setstate(state.rng)
                report.rng_restored = True
            saved = meta.get("settings", {})
            now = _settings(agent)
            report.settings_changed = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
            self._saved = State(_copy(agent.table.columns()), agent.episodes,
                                agent.updates, dict(agent.visits), self._rng_state())
        report.seq = self.seq
        self._opened = True
        return report

    # -- saving ------------------------------------------------------------------------

    def save(self):
        """Persist the agent's current state; call it between episodes.

        Returns:
            dict with ``seq``, ``bytes`` and ``calls`` (of this save) and ``snapshot``
            (whether it wrote one). When the call returns, the state is on the device.
        """
        if not self._opened:
            raise RuntimeError("open() the store before saving, so that nothing is overwritten unseen")
        if self.strategy != "journal" or self._must_snapshot or self._saved is None:
            return self._write_snapshot()
        delta = self._delta()
        if delta is None:
            return {"seq": self.seq, "bytes": 0, "calls": 0, "snapshot": False}
        record = encode_record(self.seq + 1, delta, self.codes, self._base_crc)
        data = record if self._append else journal_header(self._generation, self._base_crc) + record
        if (self._journal_size if self._append else 0) + len(data) > self.compact_ratio * self._snapshot_size:
            return self._write_snapshot()
        self._write(self.journal, data, self._append)
        self._journal_size = (self._journal_size if self._append else 0) + len(data)
        self._append = True
        self._commit(delta)
        return {"seq": self.seq, "bytes": len(data), "calls": 1, "snapshot": False}

    def settle(self):
        """Round the agent's values to float32 in memory, as a save would, writing nothing.

        A caller that saves only every few episodes settles after each of the others:
        the agent then goes on from the same numbers whether or not an episode was
        saved, so a run resumed from any save replays the unsaved episodes exactly.
        (Values unchanged since the last rounding are float32 already, so rounding all
        of them gives what a save's rounding of the changed ones gives.)
        """
        for code, column in zip(self.codes, self.agent.table.columns()):
            if code == "f":
                _round_all(column)

    def seconds(self, model):
        """The simulated time of every write so far, under a ``core.cost`` model."""
        return model.seconds(self.bytes_written, self.write_calls)

    def _rng_state(self):
        if self.rng is None or not hasattr(self.rng, "getstate") or not hasattr(self.rng, "setstate"):
            return None
        state = self.rng.getstate()
        return list(state) if isinstance(state, list) else state

    def _delta(self):
        agent = self.agent
        saved = self._saved
        changes = []
        for code, live, old in zip(self.codes, agent.table.columns(), saved.columns):
            changes.append(_diff(live, old, code == "f"))
        visits = _diff_visits(agent.visits, saved.visits)
        rng = self._rng_state()
        delta = Delta(changes, agent.episodes, agent.updates, visits, None if rng == saved.rng else rng)
        if (not delta.entries() and delta.rng is None and agent.episodes == saved.episodes
                and agent.updates == saved.updates):
            return None
        return delta

    def _commit(self, delta):
        _apply(self._saved, delta)
        self.seq += 1

    def _write_snapshot(self):
        agent = self.agent
        cols = agent.table.columns()
        for code, col in zip(self.codes, cols):
            if code == "f":
                _round_all(col)
        state = State(cols, agent.episodes, agent.updates, agent.visits, self._rng_state())
        meta = {"agent": type(agent).__name__, "table": self.shape, "settings": _settings(agent)}
        if self.identity is not None:
            meta["identity"] = self.identity
        generation = self._generation + 1
        data = encode_snapshot(generation, self.seq + 1, meta, state, self.codes)
        slot = 0 if self._base_slot is None else 1 - self._base_slot
        self._write(self.slots[slot], data, False)
        self._generation = generation
        self._base_slot = slot
        self._base_crc = struct.unpack_from("<I", data, len(data) - 4)[0]
        self._snapshot_size = len(data)
        self._append = False
        self._journal_size = 0
        self._must_snapshot = False
        self._saved = State(_copy(cols), agent.episodes, agent.updates, dict(agent.visits), state.rng)
        self.seq += 1
        self.snapshots += 1
        return {"seq": self.seq, "bytes": len(data), "calls": 1, "snapshot": True}

    def _write(self, name, data, append):
        self.bytes_written += len(data)
        self.write_calls += 1
        try:
            self.fs.write(name, data, append)
        except BaseException:
            # A failed write may leave a torn tail: never append after it.
            self._must_snapshot = True
            raise


def _apply(state, delta):
    for (indices, values), col in zip(delta.changes, state.columns):
        for i, v in zip(indices, values):
            col[i] = v
    for k, n in delta.visits:
        if n:
            state.visits[k] = n
        else:
            state.visits.pop(k, None)
    state.episodes = delta.episodes
    state.updates = delta.updates
    if delta.rng is not None:
        state.rng = delta.rng
