"""Helpers for the store's tests: a file system that crashes on cue, the table
kinds behind small agents, and state fingerprints. Plain Python, for both interpreters."""

from brickrl.core import (
    SOQ,
    Decaying,
    EpsilonGreedy,
    LinearSarsa,
    QLearning,
    Random,
    UntriedFirst,
    run_episode,
)
from brickrl.core.compat import os
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store
from brickrl.core.toy_tasks import Chain
from support import OneHot


class Crash(Exception):
    """The power went out."""


class CrashFS(MemoryFS):
    """A MemoryFS that keeps apart what was written (``files``) and what is durable
    (``durable``, updated by each sync), and cuts the power at primitive step
    ``crash_at`` (1-based: open/truncate, put, sync). When the cut lands on a put,
    ``tear`` bytes of it land first (a torn write)."""

    def __init__(self, files=None, crash_at=0, tear=0):
        MemoryFS.__init__(self, files)
        self.durable = dict(self.files)
        self.crash_at = crash_at
        self.tear = tear
        self.steps = 0

    def _step(self):
        self.steps += 1
        if self.steps == self.crash_at:
            raise Crash()

    def _open(self, name, append):
        self._step()
        MemoryFS._open(self, name, append)

    def _put(self, name, data):
        self.steps += 1
        if self.steps == self.crash_at:
            MemoryFS._put(self, name, data[:min(self.tear, len(data) - 1)])
            raise Crash()
        MemoryFS._put(self, name, data)

    def _sync(self, name):
        self._step()
        self.durable[name] = self.files[name]

    def after_crash(self, drop):
        """The files after the power cut: unsynced writes dropped, or all kept."""
        return dict(self.durable if drop else self.files)


KINDS = ("q-table", "q-table-tried", "best-action", "linear")


def make(kind, seed=3):
    """(agent, generator, task) for a table kind; counting step sizes, so visits matter."""
    rng = Random(seed)
    policy = EpsilonGreedy(0.4, decay=0.9, minimum=0.05)
    if kind == "q-table":
        agent = QLearning(4, 2, alpha=Decaying(0.6, 0.2, 0.05), epsilon=policy, rng=rng)
        return agent, rng, Chain(4)
    if kind == "q-table-tried":
        agent = QLearning(4, 2, alpha=Decaying(0.6, 0.2, 0.05), epsilon=UntriedFirst(0.4, 0.9, 0.05),
                          explore="untried", rng=rng)
        return agent, rng, Chain(4)
    if kind == "best-action":
        agent = SOQ(4, 2, alpha=0.5, epsilon=0.4, rng=rng)
        return agent, rng, Chain(4)
    agent = LinearSarsa(4, 2, alpha=0.3, epsilon=policy, lam=0.5, init_scale=0.1, rng=rng)
    return agent, rng, OneHot(Chain(4))


def state(agent, rng):
    """What must survive a restart: the agent's dict and the generator's state."""
    return agent.to_dict(), rng.getstate()


def episode(agent, rng, task):
    run_episode(task, agent, rng, 12)


def history(kind, fs, saves, strategy="journal", compact_ratio=0.45):
    """Train and save ``saves`` times; the states after open and after each save, by seq."""
    agent, rng, task = make(kind)
    store = Store("brain", agent, rng, strategy=strategy, fs=fs, compact_ratio=compact_ratio)
    store.open()
    states = [state(agent, rng)]
    for _ in range(saves):
        episode(agent, rng, task)
        store.save()
        states.append(state(agent, rng))
    return store, states


def reopen(kind, files, strategy="journal", compact_ratio=0.45):
    """A fresh agent opened on a copy of ``files``: (store, recovery, agent, rng, task)."""
    agent, rng, task = make(kind)
    store = Store("brain", agent, rng, strategy=strategy, fs=MemoryFS(files), compact_ratio=compact_ratio)
    recovery = store.open()
    return store, recovery, agent, rng, task


def temp_dir(name):
    """A new empty directory for real files, on every interpreter (no tempfile, and no
    ``os.urandom`` on the v1.11 core): ``mkdir`` fails on a name taken, so try the next."""
    base = "{}/brickrl-{}-".format((os.getenv("TMPDIR") or "/tmp").rstrip("/"), name)
    n = 0
    while True:
        try:
            os.mkdir(base + str(n))
            return base + str(n)
        except OSError as e:
            if getattr(e, "errno", e.args[0] if e.args else None) != 17:  # EEXIST
                raise
            n += 1


def listdir(path):
    """The names in ``path`` (the v1.11 core's ``uos`` has only ``ilistdir``, which also
    gives "." and "..")."""
    if hasattr(os, "listdir"):
        return os.listdir(path)
    return [entry[0] for entry in os.ilistdir(path) if entry[0] not in (".", "..")]


def remove_dir(path):
    for name in listdir(path):
        os.remove(path + "/" + name)
    os.rmdir(path)
