"""A child process trains with the journal store, saving after every episode, and is
killed with SIGKILL at random moments, 200 times. Every restart must recover and
continue, and no committed save may be lost: after each kill, the recovered sequence
number is at least the last one the child logged after ``save()`` returned, and the
recovered agent and generator equal an uninterrupted run's after as many saves."""

import os
import random
import signal
import time

from brickrl.core import Decaying, EpsilonGreedy, QLearning, Random, run_episode
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store
from brickrl.core.toy_tasks import Grid

KILLS = 200


def _make():
    rng = Random(7)
    agent = QLearning(20, 4, alpha=Decaying(0.8, 0.05, 0.05), gamma=0.95,
                      epsilon=EpsilonGreedy(0.5, decay=0.995, minimum=0.05), rng=rng)
    return agent, rng, Grid()


def _train(store, agent, rng, task, log_fd=None):
    run_episode(task, agent, rng, 200)
    seq = store.save()["seq"]
    if log_fd is not None:
        os.write(log_fd, "{}\n".format(seq).encode())


class _Reference:
    """The uninterrupted run, saved to memory, advanced as far as needed."""

    def __init__(self):
        self.agent, self.rng, self.task = _make()
        self.store = Store("ref", self.agent, self.rng, fs=MemoryFS(), compact_ratio=1.0)
        self.store.open()
        self.states = [self._state()]

    def _state(self):
        return self.agent.to_dict(), self.rng.getstate()

    def at(self, seq):
        while len(self.states) <= seq:
            _train(self.store, self.agent, self.rng, self.task)
            self.states.append(self._state())
        return self.states[seq]


def _child(path, log_fd):
    agent, rng, task = _make()
    store = Store(path, agent, rng, compact_ratio=1.0)
    store.open()
    while True:
        _train(store, agent, rng, task, log_fd)


def _run_until_killed(path, delay, after_a_save):
    """Kill a training child after ``delay`` s, counted from its start or, with
    ``after_a_save``, from its first completed save (so that progress is made even on
    a loaded machine, where a fixed delay may end a child before it saves at all)."""
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: train until killed
        os.close(read_fd)
        try:
            _child(path, write_fd)
        finally:
            os._exit(1)
    os.close(write_fd)
    chunks = []
    if after_a_save:
        while b"\n" not in b"".join(chunks):
            chunk = os.read(read_fd, 65536)
            if not chunk:
                break
            chunks.append(chunk)
    time.sleep(delay)
    os.kill(pid, signal.SIGKILL)
    _, status = os.waitpid(pid, 0)
    while True:
        chunk = os.read(read_fd, 65536)
        if not chunk:
            break
        chunks.append(chunk)
    os.close(read_fd)
    assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL, status
    lines = b"".join(chunks).split(b"\n")
    done = [int(line) for line in lines[:-1]]  # the last piece may be cut mid-line
    return done[-1] if done else None


def test_sigkill_at_random_moments_loses_no_committed_save(tmp_path):
    path = str(tmp_path / "brain")
    reference = _Reference()
    delays = random.Random(2024)
    recovered = 0
    beyond_log = 0
    for kill in range(KILLS):
        logged = _run_until_killed(path, delays.uniform(0.0, 0.012), after_a_save=kill % 2 == 1)
        agent, rng, _ = _make()
        recovery = Store(path, agent, rng, compact_ratio=1.0).open()
        assert recovery.seq >= recovered, "a save that had been recovered before was lost"
        if logged is not None:
            assert recovery.seq >= logged, (recovery.seq, logged)
            beyond_log += recovery.seq > logged
        assert (agent.to_dict(), rng.getstate()) == reference.at(recovery.seq), recovery.seq
        recovered = recovery.seq
    assert recovered >= KILLS // 2, recovered  # every other life saved at least once: progress
    print("kills={} final seq={} saves on flash but not yet logged at the kill={}".format(
        KILLS, recovered, beyond_log))
