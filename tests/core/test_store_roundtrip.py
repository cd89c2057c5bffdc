"""Store round trips: every strategy with every table kind, exact resume, real files."""

from brickrl.core.fs import Files, MemoryFS
from brickrl.core.store import STRATEGIES, Store
from storekit import KINDS, episode, history, make, remove_dir, reopen, state, temp_dir
from support import raises


def test_every_strategy_round_trips_every_table_kind():
    for kind in KINDS:
        for strategy in STRATEGIES:
            fs = MemoryFS()
            store, states = history(kind, fs, 7, strategy=strategy)
            _, recovery, agent, rng, _ = reopen(kind, fs.files, strategy=strategy)
            assert recovery.seq == 7 and recovery.clean(), (kind, strategy, recovery.to_dict())
            assert recovery.rng_restored and recovery.settings_changed == []
            assert state(agent, rng) == states[-1], (kind, strategy)
            if strategy != "journal":
                assert store.snapshots == 7 and sorted(fs.files) == ["brain", "brain.1"]


def test_the_journal_appends_and_compacts_while_rewrites_always_snapshot():
    for kind in KINDS:
        journal, _ = history(kind, MemoryFS(), 12)
        full, _ = history(kind, MemoryFS(), 12, strategy="full")
        assert 1 < journal.snapshots < 12, journal.snapshots
        assert full.snapshots == 12
        assert journal.bytes_written < full.bytes_written


def test_a_restart_between_episodes_continues_exactly():
    for kind in KINDS:
        _, straight = history(kind, MemoryFS(), 10)
        fs = MemoryFS()
        history(kind, fs, 5)
        store, recovery, agent, rng, task = reopen(kind, fs.files)
        assert recovery.seq == 5
        for _ in range(5):
            episode(agent, rng, task)
            store.save()
        assert state(agent, rng) == straight[-1], kind


def test_recovered_agent_sees_its_schedule_position():
    fs = MemoryFS()
    store, _ = history("q-table", fs, 6)
    _, _, agent, _, _ = reopen("q-table", fs.files)
    assert agent.episodes == 6 and agent.epsilon == agent.policy.epsilon_at(5)
    assert agent.visits == store.agent.visits and agent.visits


def test_a_save_without_changes_writes_nothing():
    fs = MemoryFS()
    store, _ = history("best-action", fs, 3)
    before = (store.bytes_written, store.write_calls, dict(fs.files))
    result = store.save()
    assert result == {"seq": 3, "bytes": 0, "calls": 0, "snapshot": False}
    assert (store.bytes_written, store.write_calls, fs.files) == before


def test_saving_before_opening_is_refused():
    agent, rng, _ = make("q-table")
    store = Store("brain", agent, rng, fs=MemoryFS())
    assert "open()" in raises(RuntimeError, store.save)


def test_an_empty_store_opens_as_a_fresh_start():
    agent, rng, _ = make("linear")
    before = state(agent, rng)
    recovery = Store("brain", agent, rng, fs=MemoryFS()).open()
    assert recovery.seq == 0 and recovery.snapshot is None and recovery.clean()
    assert state(agent, rng) == before


def test_changed_settings_are_reported_and_the_agents_own_kept():
    fs = MemoryFS()
    history("q-table", fs, 3)
    agent, rng, _ = make("q-table")
    agent.gamma = 0.5
    recovery = Store("brain", agent, rng, fs=MemoryFS(fs.files)).open()
    assert recovery.settings_changed == ["gamma"] and agent.gamma == 0.5


def test_real_files_round_trip():
    root = temp_dir("store")
    try:
        store, states = history("best-action", Files(root), 6)
        agent, rng, _ = make("best-action")
        recovery = Store("brain", agent, rng, fs=Files(root)).open()
        assert recovery.seq == 6 and recovery.clean()
        assert state(agent, rng) == states[-1]
        assert Files(root).read("missing") is None
    finally:
        remove_dir(root)


def test_a_cpython_generator_state_round_trips_when_there_is_one():
    try:
        import random
    except ImportError:  # the v1.11 core has only urandom, without Random
        return
    if not hasattr(random, "Random") or not hasattr(random.Random(1), "getstate"):
        return  # MicroPython's random has no getstate: nothing to keep
    agent, _, task = make("q-table")
    rng = random.Random(5)
    fs = MemoryFS()
    store = Store("brain", agent, rng, fs=fs)
    store.open()
    for _ in range(3):
        episode(agent, rng, task)
        store.save()
    agent2, _, _ = make("q-table")
    rng2 = random.Random(0)
    recovery = Store("brain", agent2, rng2, fs=MemoryFS(fs.files)).open()
    assert recovery.rng_restored and rng2.getstate() == rng.getstate()
    assert agent2.to_dict() == agent.to_dict()


def test_settling_between_sparse_saves_gives_the_numbers_of_saving_every_episode():
    # What a trainer that saves every few episodes relies on: settle() rounds as a save
    # does, so the agent is the same after every episode, and a restart from a sparse
    # save replays the unsaved episodes to the same state.
    for kind in KINDS:
        for strategy in STRATEGIES:
            _, straight = history(kind, MemoryFS(), 9, strategy=strategy)
            agent, rng, task = make(kind)
            fs = MemoryFS()
            store = Store("brain", agent, rng, strategy=strategy, fs=fs, compact_ratio=0.45)
            store.open()
            saved_at = {}
            for n in range(1, 10):
                episode(agent, rng, task)
                store.settle()
                if n % 4 == 0:
                    store.save()
                    saved_at[n] = dict(fs.files)
                assert state(agent, rng) == straight[n], (kind, strategy, n)
            assert store.seq == 2, (kind, strategy)
            store, recovery, agent, rng, task = reopen(kind, saved_at[4], strategy=strategy)
            assert recovery.seq == 1 and state(agent, rng) == straight[4]
            for n in range(5, 10):
                episode(agent, rng, task)
                store.settle()
            assert state(agent, rng) == straight[9], (kind, strategy)


def test_without_settling_sparse_saves_would_not_replay_exactly():
    # The test above can fail: the linear agent's float64 weights, never rounded
    # between saves, drift from those of a run that saved (rounded) every episode.
    _, straight = history("linear", MemoryFS(), 3)
    agent, rng, task = make("linear")
    for _ in range(3):
        episode(agent, rng, task)
    assert state(agent, rng) != straight[3]
