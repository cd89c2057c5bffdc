"""Damage to the files at rest: truncation at every byte offset, and every byte
corrupted three ways. Recovery must give exactly a committed state, with its own
sequence number, never garbage or an exception; and training must go on from it."""

from brickrl.core.fs import MemoryFS
from storekit import KINDS, episode, history, reopen, state


def _setup(kind):
    # The shortest history in which both slots hold snapshots and the journal holds
    # at least two records after the newer one.
    for saves in range(4, 30):
        fs = MemoryFS()
        store, states = history(kind, fs, saves)
        if store.snapshots >= 2 and reopen(kind, fs.files)[1].replayed >= 2:
            break
    assert sorted(fs.files) == ["brain", "brain.1", "brain.log"], sorted(fs.files)
    base = store.slots[store._base_slot]
    return fs.files, states, base


def _check(kind, files, states, damaged, base, exact):
    _, recovery, agent, rng, task = reopen(kind, files)
    seq = recovery.seq
    assert 0 <= seq < len(states)
    assert state(agent, rng) == states[seq], (kind, damaged, seq)
    if damaged != base and damaged != "brain.log":
        # The older slot is only a fallback: losing it loses nothing.
        assert seq == len(states) - 1, (kind, damaged, seq)
    if exact:
        assert seq == len(states) - 1 and recovery.clean()
    return seq, recovery


def _continue(kind, files, states):
    # A damaged store goes on: one more episode, saved, must reopen exactly.
    store, _, agent, rng, task = reopen(kind, files)
    episode(agent, rng, task)
    store.save()
    after = state(agent, rng)
    _, recovery, agent2, rng2, _ = reopen(kind, store.fs.files)
    assert recovery.seq == store.seq and state(agent2, rng2) == after, (kind, recovery.to_dict())


def test_truncation_at_every_byte_recovers_a_committed_prefix():
    for kind in KINDS:
        files, states, base = _setup(kind)
        for name in sorted(files):
            data = files[name]
            previous = -1
            for cut in range(len(data) + 1):
                damaged = dict(files)
                damaged[name] = data[:cut]
                seq, recovery = _check(kind, damaged, states, name, base, cut == len(data))
                if name == "brain.log":
                    assert seq >= previous, (kind, cut)  # a longer journal never recovers less
                    previous = seq
                    if cut < len(data) and cut % 7 == 0:
                        _continue(kind, damaged, states)
                elif cut < len(data):
                    assert any(d["file"] == name for d in recovery.discarded)


def test_every_corrupted_byte_recovers_a_committed_prefix():
    for kind in KINDS:
        files, states, base = _setup(kind)
        for name in sorted(files):
            data = files[name]
            for i in range(len(data)):
                for how in (0, 1, 2):
                    damaged = bytearray(data)
                    damaged[i] = (data[i] ^ 0xFF, 0x00, 0xFF)[how]
                    if damaged[i] == data[i]:
                        continue
                    copy = dict(files)
                    copy[name] = bytes(damaged)
                    _, recovery = _check(kind, copy, states, name, base, False)
                    assert not recovery.clean(), (kind, name, i)
                    if i % 11 == 0 and how == 0:
                        _continue(kind, copy, states)


def test_a_lost_journal_or_newer_snapshot_falls_back_without_garbage():
    files, states, base = _setup("q-table")
    for name in files:
        copy = dict(files)
        del copy[name]
        _, recovery, agent, rng, _ = reopen("q-table", copy)
        assert state(agent, rng) == states[recovery.seq]
        if name == base:
            assert recovery.seq < len(states) - 1
            assert any(d["reason"] == "journal of a lost snapshot" for d in recovery.discarded)
