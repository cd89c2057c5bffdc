"""Power cuts at every step of every save, through a file system that models what is
durable: unsynced writes dropped or kept, the last write torn. The state recovered
must be the one before the interrupted save or the one after it, the one after if
the save returned, and training must go on from it."""

from brickrl.core.store import Store
from storekit import KINDS, Crash, CrashFS, episode, make, reopen, state

SAVES = 8


def _run(kind, strategy, crash_at, tear):
    """Train and save until the power cut; (fs, committed states, interrupted state or None)."""
    fs = CrashFS(crash_at=crash_at, tear=tear)
    agent, rng, task = make(kind)
    store = Store("brain", agent, rng, strategy=strategy, fs=fs, compact_ratio=0.45)
    store.open()
    committed = [state(agent, rng)]
    for _ in range(SAVES):
        episode(agent, rng, task)
        try:
            store.save()
        except Crash:
            return fs, committed, state(agent, rng)
        committed.append(state(agent, rng))
    return fs, committed, None


def _check_every_cut(kind, strategy):
    crash_at = 1
    cuts = 0
    while True:
        for tear in (0, 1, 9, 10000):
            fs, committed, interrupted = _run(kind, strategy, crash_at, tear)
            if interrupted is None:
                assert cuts >= 3 * SAVES, cuts  # every save takes three steps or more
                return
            for drop in (True, False):
                files = fs.after_crash(drop)
                store, recovery, agent, rng, task = reopen(kind, files, strategy=strategy)
                got = state(agent, rng)
                before = len(committed) - 1
                if got == committed[-1]:
                    assert recovery.seq == before, (kind, crash_at, recovery.to_dict())
                else:
                    assert got == interrupted, (kind, strategy, crash_at, tear, drop)
                    assert recovery.seq == before + 1
                if crash_at % 3 == 0:
                    episode(agent, rng, task)
                    store.save()
                    after = state(agent, rng)
                    _, again, agent2, rng2, _ = reopen(kind, store.fs.files, strategy=strategy)
                    assert again.seq == recovery.seq + 1 and state(agent2, rng2) == after
        crash_at += 1
        cuts += 1


def test_a_power_cut_at_any_step_of_a_journal_save():
    for kind in KINDS:
        _check_every_cut(kind, "journal")


def test_a_power_cut_at_any_step_of_a_whole_rewrite():
    for kind in KINDS:
        _check_every_cut(kind, "full")


def test_a_save_that_failed_is_followed_by_a_snapshot_not_an_append():
    fs = CrashFS(crash_at=0)
    agent, rng, task = make("q-table")
    store = Store("brain", agent, rng, fs=fs, compact_ratio=100)
    store.open()
    for _ in range(3):
        episode(agent, rng, task)
        store.save()
    fs.crash_at = fs.steps + 2  # the put of the next record
    fs.tear = 5
    episode(agent, rng, task)
    try:
        store.save()
        raise AssertionError("the cut did not happen")
    except Crash:
        pass
    # The brick did not reboot (a write error, say): the next save must not append
    # after the torn bytes, where no replay could reach it.
    result = store.save()
    assert result["snapshot"]
    _, recovery, agent2, rng2, _ = reopen("q-table", fs.files)
    assert recovery.seq == store.seq and state(agent2, rng2) == state(agent, rng)
