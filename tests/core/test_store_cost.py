"""Exact accounting of bytes and write calls, and the cost model's presets."""

from brickrl.core import QLearning
from brickrl.core.compat import struct
from brickrl.core.cost import PRESETS, CostModel, preset
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store
from storekit import episode, history, make
from support import close, raises


class CountingFS(MemoryFS):
    """Records every write call the store makes, independently of the store."""

    def __init__(self):
        MemoryFS.__init__(self)
        self.calls = []

    def write(self, name, data, append):
        self.calls.append((name, len(data), append))
        MemoryFS.write(self, name, data, append)


def test_the_counts_are_those_of_the_write_calls_made():
    for strategy in ("journal", "full"):
        for kind in ("q-table", "best-action", "linear"):
            fs = CountingFS()
            store, _ = history(kind, fs, 12, strategy=strategy)
            assert store.write_calls == len(fs.calls) == 12
            assert store.bytes_written == sum(n for _, n, _ in fs.calls)


def test_a_journal_record_costs_exactly_its_bytes():
    # QLearning 4 x 2, no generator kept, constant step size (no visit counts).
    agent = QLearning(4, 2)
    fs = CountingFS()
    store = Store("brain", agent, None, fs=fs)
    store.open()
    first = store.save()
    snapshot = fs.files["brain"]
    meta = struct.unpack_from("<I", snapshot, 18)[0]
    # header 22 + meta + episodes 1 + updates 1 + no-generator 1 + 8 float32 + no visits 1 + crc 4
    assert first == {"seq": 1, "bytes": 22 + meta + 3 + 32 + 1 + 4, "calls": 1, "snapshot": True}
    assert len(snapshot) == first["bytes"]
    agent.table.set(1, 0, 0.5)
    agent.episodes += 1
    second = store.save()
    # journal header 22; record: seq 1 + length 1 + (episodes 1 + updates 1 + generator 1
    # + one changed column entry: count 1, gap 1, float32 4 + visits count 1) + crc 4
    assert second == {"seq": 2, "bytes": 22 + 2 + 10 + 4, "calls": 1, "snapshot": False}
    agent.table.set(3, 1, -2.0)
    agent.table.set(2, 0, 1.0)
    third = store.save()
    assert third["bytes"] == 2 + (3 + 1 + 2 * 5 + 1) + 4  # appended, no header
    assert fs.calls == [("brain", first["bytes"], False), ("brain.log", second["bytes"], False),
                        ("brain.log", third["bytes"], True)]
    assert store.bytes_written == sum(r["bytes"] for r in (first, second, third))


def test_the_journal_stays_within_its_compaction_bound():
    fs = CountingFS()
    agent, rng, task = make("q-table")
    store = Store("brain", agent, rng, fs=fs, compact_ratio=2)
    store.open()
    for _ in range(60):
        episode(agent, rng, task)
        store.save()
        assert len(fs.files.get("brain.log", b"")) <= 2 * store._snapshot_size
    assert store.snapshots >= 2


def test_the_cost_model_is_latency_per_call_plus_bytes_over_throughput():
    model = CostModel(0.01, 1000.0)
    assert close(model.seconds(500, 3), 0.53)
    assert close(preset("lejos-paper").seconds(20 * 1024, 1), 60.0)  # the SOQ paper's minute
    sd = PRESETS["ev3dev-sd"]
    assert close(sd.seconds(4096, 1), 4096 / 0.8e6)  # one 4 KiB random write at 0.8 MB/s
    assert close(sd.seconds(6500000, 0), 1.0)  # sequential 6.5 MB/s
    store, _ = history("q-table", MemoryFS(), 5)
    assert close(store.seconds(model), model.seconds(store.bytes_written, store.write_calls))
    assert "preset" in raises(ValueError, preset, "floppy")
    assert "latency" in raises(ValueError, CostModel, -1, 10)
