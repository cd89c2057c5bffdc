from brickrl.core.rng import Random
from support import raises

# The first draws of Random(2026), pinned: the same on CPython and MicroPython.
GOLDEN_2026 = [528855666, 3388589212, 1041354874, 1392452870]


def test_same_seed_same_stream_on_every_interpreter():
    rng = Random(2026)
    assert [rng.next32() for _ in range(4)] == GOLDEN_2026


def test_different_seeds_differ():
    assert Random(1).next32() != Random(2).next32()


def test_random_is_a_unit_float():
    rng = Random(3)
    draws = [rng.random() for _ in range(2000)]
    assert all(0.0 <= x < 1.0 for x in draws)
    assert 0.45 < sum(draws) / len(draws) < 0.55


def test_randrange_covers_the_range_evenly():
    rng = Random(4)
    counts = [0] * 5
    for _ in range(5000):
        counts[rng.randrange(5)] += 1
    assert min(counts) > 900
    assert all(3 <= rng.randrange(3, 6) < 6 for _ in range(100))


def test_randrange_refuses_an_empty_range():
    assert "non-empty" in raises(ValueError, Random(0).randrange, 0)


def test_choice_and_state_round_trip():
    rng = Random(5)
    rng.random()
    state = rng.getstate()
    first = [rng.choice("abcdef") for _ in range(10)]
    rng.setstate(state)
    assert [rng.choice("abcdef") for _ in range(10)] == first


def test_bad_seed_and_state_are_refused():
    assert "seed" in raises(ValueError, Random, -1)
    assert "state" in raises(ValueError, Random(0).setstate, [0, 0, 0, 0])


def _reference_randrange(words, n):
    # The 32-bit-word formula the halves must reproduce: reject the last partial block.
    ref = Random(0)
    ref.setstate(words)
    limit = (4294967296 // n) * n
    r = ref.next32()
    while r >= limit:
        r = ref.next32()
    return r % n


def test_randrange_on_halves_gives_the_32_bit_word_stream():
    rng = Random(9)
    for n in (1, 2, 3, 5, 7, 100, 3000, 16383, 16384, 16385, 1 << 20, 4294967295):
        for _ in range(20):
            words = rng.getstate()
            assert rng.randrange(n) == _reference_randrange(words, n), n


def test_the_state_stays_in_16_bit_halves():
    rng = Random(2 ** 40 + 7)
    rng.setstate([0xFFFFFFFF, 1, 0x80000000, 12345])
    for _ in range(100):
        rng.random()
        assert all(0 <= h <= 0xFFFF for h in rng._s)
    assert all(0 <= w <= 0xFFFFFFFF for w in rng.getstate())
