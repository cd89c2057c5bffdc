"""Files the store must refuse and leave untouched, and the format's checks."""

from brickrl.core import LinearSarsa, QLearning, Random, Sarsa
from brickrl.core.compat import crc32, crc32_pure, struct
from brickrl.core.fs import MemoryFS
from brickrl.core.store import Store
from brickrl.core.store_format import MAGIC, looks_like_store
from storekit import history, make
from support import raises


def _refused(files, agent, words):
    fs = MemoryFS(files)
    before = dict(fs.files)
    store = Store("brain", agent, Random(1), fs=fs)
    message = raises(ValueError, store.open)
    for word in words:
        assert word in message, message
    assert raises(RuntimeError, store.save)  # still not open: nothing can be written
    assert fs.files == before


def test_a_file_that_is_not_a_store_is_refused_and_left_alone():
    agent, _, _ = make("q-table")
    for name in ("brain", "brain.1", "brain.log"):
        for data in (b"my robot notes\n", b"\x00" * 40, b"\x89PNG\r\n\x1a\n" + b"\x00" * 30, b"x"):
            _refused({name: data}, agent, [name, "not a brickrl store"])


def test_a_store_of_another_shape_or_agent_is_refused_and_left_alone():
    fs = MemoryFS()
    history("q-table", fs, 4)  # QLearning over a 4 x 2 QTable
    _refused(fs.files, QLearning(5, 2), ["QTable", "n_states", "left untouched"])
    _refused(fs.files, QLearning(4, 3), ["n_actions"])
    _refused(fs.files, Sarsa(4, 2), ["QLearning", "Sarsa"])
    for kind in ("best-action", "linear"):
        _refused(fs.files, make(kind)[0], ["left untouched"])
    linear = MemoryFS()
    history("linear", linear, 3)
    _refused(linear.files, LinearSarsa(5, 2), ["n_features"])


def test_an_intact_store_of_a_newer_format_version_is_refused():
    fs = MemoryFS()
    store, _ = history("q-table", fs, 1, strategy="full")
    data = bytearray(fs.files["brain"])
    data[8] = 2
    data[-4:] = struct.pack("<I", crc32(bytes(data[:-4])))
    _refused({"brain": bytes(data)}, store.agent, ["version 2"])


def test_one_damaged_magic_byte_reads_as_damage_not_as_a_stranger():
    assert looks_like_store(MAGIC) and looks_like_store(MAGIC[:3]) and looks_like_store(b"")
    for i in range(8):
        damaged = bytearray(MAGIC)
        damaged[i] ^= 0xFF
        assert looks_like_store(bytes(damaged))
        damaged[(i + 1) % 8] ^= 0xFF
        assert not looks_like_store(bytes(damaged))
    assert not looks_like_store(b"\x89BRX")


def test_the_pure_crc32_matches_the_builtin_one():
    for data in (b"", b"a", b"123456789", bytes(range(256)) * 3):
        assert crc32_pure(data) == crc32(data)
        assert crc32_pure(data, 0x12345678) == crc32(data, 0x12345678)
    assert crc32(b"123456789") == 0xCBF43926  # the standard check value


def test_store_arguments_are_checked():
    agent, rng, _ = make("q-table")
    assert "strategy" in raises(ValueError, Store, "x", agent, rng, strategy="diff")
    assert "compact_ratio" in raises(ValueError, Store, "x", agent, rng, compact_ratio=0)
    assert "cannot keep" in raises(ValueError, Store, "x", object(), rng)
