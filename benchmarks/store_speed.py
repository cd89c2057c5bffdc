"""Save time and bytes per save of every store strategy, under CPython and MicroPython.

Run from the project root: ``python benchmarks/store_speed.py``. It measures in this
interpreter, then runs itself under ``micropython`` and prints both. Tables are at the
SOQ paper's scale, 1000 states x 8 actions (a linear approximator: 128 features x 8);
each "episode" changes the entries of about 30 states along a random walk, as a robot's
states follow each other, then saves to an in-memory file system (so the figures are
the store's own CPU cost; ``core.cost`` turns bytes and calls into flash time).

It also splits the journal's save into its parts: scanning for changes (chunked
slice compares, as the store does, against a plain per-entry loop) and encoding the
record. A dirty set kept by the agents could skip the scan but not the encoding, so
the scan time is the most a dirty set could save.
"""

import json
import sys
import time

sys.path.insert(0, "src")

from brickrl.core import SOQ, LinearSarsa, QLearning, Random  # noqa: E402
from brickrl.core.fs import Files, MemoryFS  # noqa: E402
from brickrl.core.store import STRATEGIES, Store, _diff  # noqa: E402

MICRO = sys.implementation.name == "micropython"
STATES, ACTIONS, FEATURES, EPISODES = 1000, 8, 128, 40


def _clock():
    return time.ticks_us() / 1e6 if MICRO else time.perf_counter()


def _agents(rng):
    return [("q-table", QLearning(STATES, ACTIONS, rng=rng)),
            ("best-action", SOQ(STATES, ACTIONS, rng=rng)),
            ("linear", LinearSarsa(FEATURES, ACTIONS, rng=rng))]


def _episode(kind, agent, rng, walk):
    s = walk[0]
    for _ in range(30):
        s = (s + rng.randrange(7) - 3) % STATES
        a = rng.randrange(ACTIONS)
        v = rng.random() - 1.0
        if kind == "q-table":
            agent.table.set(s, a, v)
        elif kind == "best-action":
            agent.table.mark_tried(s, a)
            agent.table.set_best(s, a, v)
        else:
            agent.table.weights[a][s % (FEATURES + 1)] += v
        agent.updates += 1
    agent.episodes += 1
    walk[0] = s


def _naive_scan(live, saved):
    return [i for i in range(len(live)) if live[i] != saved[i]]


def measure(root=None):
    results = {}
    for kind_index in range(3):
        for strategy in STRATEGIES:
            rng = Random(1)
            kind, agent = _agents(rng)[kind_index]
            fs = MemoryFS() if root is None else Files(root)
            store = Store("{}-{}".format(kind, strategy), agent, rng, strategy=strategy, fs=fs)
            store.open()
            walk = [0]
            _episode(kind, agent, rng, walk)
            store.save()
            first_bytes = store.bytes_written
            elapsed = 0.0
            for _ in range(EPISODES):
                _episode(kind, agent, rng, walk)
                start = _clock()
                store.save()
                elapsed += _clock() - start
            start = _clock()
            Store(store.path, _agents(Random(1))[kind_index][1], Random(1), strategy=strategy, fs=fs).open()
            open_s = _clock() - start
            results["{} {}".format(kind, strategy)] = {
                "save_ms": 1000 * elapsed / EPISODES,
                "bytes_per_save": (store.bytes_written - first_bytes) / float(EPISODES),
                "open_ms": 1000 * open_s,
            }
    # The journal's save, split: the scan for changes and the record it writes.
    rng = Random(2)
    agent = QLearning(STATES, ACTIONS, rng=rng)
    saved = list(agent.table.values)
    start = _clock()
    for _ in range(10):
        _diff(agent.table.values, saved, True)
    results["scan q-table, chunked (ms)"] = 100 * (_clock() - start)
    start = _clock()
    for _ in range(10):
        _naive_scan(agent.table.values, saved)
    results["scan q-table, per entry (ms)"] = 100 * (_clock() - start)
    return results


def _print(title, cpython, micro):
    print(title)
    print("{:<26} {:>10} {:>10} {:>12} {:>10} {:>10}".format(
        "table strategy", "CPy ms", "MPy ms", "bytes/save", "open CPy", "open MPy"))
    for name, row in cpython.items():
        if not isinstance(row, dict):
            continue
        m = micro.get(name, {}) if micro else {}
        print("{:<26} {:>10.3f} {:>10.3f} {:>12.1f} {:>10.2f} {:>10.2f}".format(
            name, row["save_ms"], m.get("save_ms", float("nan")), row["bytes_per_save"],
            row["open_ms"], m.get("open_ms", float("nan"))))
    for name, value in cpython.items():
        if not isinstance(value, dict):
            m = micro.get(name, float("nan")) if micro else float("nan")
            print("{:<32} CPython {:>8.3f}   MicroPython {:>8.3f}".format(name, value, m))


def main():
    if MICRO or "--json" in sys.argv:
        print(json.dumps(measure()))
        return
    import shutil
    import subprocess
    import tempfile

    cpython = measure()
    micro = None
    exe = shutil.which("micropython", path=sys.prefix + "/bin") or shutil.which("micropython")
    if exe:
        # The unix port's default heap runs out decoding the Q-table's snapshot (a MemoryError).
        out = subprocess.run([exe, "-X", "heapsize=16M", __file__], capture_output=True, text=True,
                             check=True).stdout
        micro = json.loads(out.strip().splitlines()[-1])
    _print("store speed, {} saves of ~30 changed states each, in memory".format(EPISODES), cpython, micro)
    with tempfile.TemporaryDirectory() as root:
        files = measure(root)
    print("\nthe same on this machine's disk (CPython, fsync per save):")
    for name, row in files.items():
        if isinstance(row, dict):
            print("  {:<24} {:>8.3f} ms per save".format(name, row["save_ms"]))


if __name__ == "__main__":
    main()
