"""The inliner: a loop compiled with its kernels' bodies gives the loop's own results, and
refuses what it cannot compile as the same code."""

import importlib
import math
import os
import traceback
import types

import pytest

from brickrl.experiments.engines import fused, fused_agents, fused_walker, inline
from brickrl.experiments.engines.inline import KernelError, inlined
from brickrl.sim.kinematics import along, turn

from . import inline_cases as cases


def test_the_inlined_loop_gives_the_loop_s_floats():
    """Factories, nested, recursive and defaulted kernels, results that read the names
    they assign, a global returned, statements like a copy in, names that could meet."""
    fast = inlined(cases.loop, **cases.KERNELS)
    assert fast is not cases.loop and fast.__wrapped__ is cases.loop
    assert fast.__code__.co_name.startswith(inline.PREFIX)
    for n, gain in ((0, 1.0), (1, 3.0), (7, -1.5), (40, 0.1)):
        assert fast(n, gain) == cases.loop(n, gain)


def test_a_kernel_instance_of_other_code_is_refused_when_bound():
    fast = inlined(cases.uses_other, scale=cases.scaler)
    with pytest.raises(KernelError, match="not the kernel the loop was compiled with"):
        fast(2.0)


def test_a_kernel_instance_the_loop_does_not_bind_is_refused():
    with pytest.raises(KernelError, match="without binding it"):
        inlined(cases.given_instance, scale=cases.scaler)


@pytest.mark.parametrize("kernel, message", [
    (cases.early, "returns before its last statement"),
    (cases.starred, "only plain parameters"),
    (cases.defines, "defines a function"),
    (cases.tries, "uses try"),
    (cases.deletes, "uses delete"),
])
def test_kernels_it_cannot_compile_as_the_same_code_are_refused(kernel, message):
    with pytest.raises(KernelError, match=message):
        inlined(cases.uses_each, **{kernel.__name__: kernel})


def test_loops_it_cannot_compile_as_the_same_code_are_refused():
    gain = 2.0

    def closure(v):
        r = cases.swap(v, gain)
        return r

    with pytest.raises(KernelError, match="module-level"):
        inlined(closure, swap=cases.swap)
    with pytest.raises(KernelError, match="rebinds a name"):
        inlined(cases.rebinds, clamp=cases.clamp)
    with pytest.raises(KernelError, match="prefix"):
        inlined(cases.uses_prefix, swap=cases.swap)


def test_an_error_inside_a_kernel_points_at_its_call_in_the_loop():
    fast = inlined(cases.uses_norm, norm=cases.norm, clamp=cases.clamp)
    with pytest.raises(TypeError) as caught:
        fast("text")
    frame = traceback.extract_tb(caught.tb)[-1]
    assert frame.filename == cases.__file__
    assert frame.line == "r = norm(v, 0.0)"


def test_a_loop_without_source_or_whose_source_changed_runs_as_written(tmp_path, monkeypatch):
    space = {"swap": cases.swap}
    exec("def uses(a, b):\n    a, b = swap(a, b)\n    return a - b\n", space)
    assert inlined(space["uses"], swap=cases.swap) is space["uses"]
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.syspath_prepend(str(tmp_path))
    source = tmp_path / "inline_stale_case.py"
    source.write_text("def bump(v):\n    out = v + 1\n    return out\n\n\ndef uses(v):\n    r = bump(v)\n    return r\n")
    module = importlib.import_module("inline_stale_case")
    source.write_text(source.read_text().replace("v + 1", "v + 100"))  # edited after the import
    assert inlined(module.uses, bump=module.bump) is module.uses


def test_a_compiled_loop_is_cached_and_a_damaged_entry_rebuilt(tmp_path, monkeypatch):
    """The first compilation writes the cache; a later one reads it; an entry with any
    byte changed is not trusted but compiled again and rewritten."""
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path))
    assert inlined(cases.loop, **cases.KERNELS)(7, -1.5) == cases.loop(7, -1.5)
    (entry,) = tmp_path.glob("inlined-*.bin")
    key = inline._key(cases.loop, cases.KERNELS)
    assert inline._read(str(entry), key) is not None
    data = entry.read_bytes()
    for at in (0, 20, len(data) // 2, len(data) - 1):
        damaged = bytearray(data)
        damaged[at] ^= 0x40
        entry.write_bytes(bytes(damaged))
        assert inline._read(str(entry), key) is None
        assert inlined(cases.loop, **cases.KERNELS)(7, -1.5) == cases.loop(7, -1.5)
        assert inline._read(str(entry), key) is not None


def test_a_cache_entry_that_is_not_a_file_is_passed_over(tmp_path, monkeypatch):
    """A named pipe in an entry's place is not waited on, a directory not read."""
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path))
    path = tmp_path / "inlined-{}.bin".format(inline._key(cases.loop, cases.KERNELS))
    os.mkfifo(str(path))
    assert inlined(cases.loop, **cases.KERNELS)(7, -1.5) == cases.loop(7, -1.5)
    path.unlink()
    path.mkdir()
    assert inlined(cases.loop, **cases.KERNELS)(7, -1.5) == cases.loop(7, -1.5)


def test_the_key_follows_the_defaults():
    edited = types.FunctionType(cases.clamp.__code__, cases.clamp.__globals__, "clamp", (1.0,))
    assert inline._key(cases.uses_norm, dict(norm=cases.norm, clamp=cases.clamp)) \
        != inline._key(cases.uses_norm, dict(norm=cases.norm, clamp=edited))


def test_a_kernel_changed_on_disk_is_compiled_anew(tmp_path, monkeypatch):
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.syspath_prepend(str(tmp_path))
    source = tmp_path / "inline_kernel_case.py"
    text = "def bump(v):\n    out = v + {}\n    return out\n\n\ndef uses(v):\n    r = bump(v)\n    return r\n"
    source.write_text(text.format(1))
    module = importlib.import_module("inline_kernel_case")
    assert inlined(module.uses, bump=module.bump)(1) == 2
    source.write_text(text.format(100))
    importlib.reload(module)
    assert inlined(module.uses, bump=module.bump)(1) == 101
    assert len(list((tmp_path / "cache").glob("inlined-*.bin"))) == 2


def test_the_motion_split_is_the_motion():
    """``turn`` then ``along``: a straight move is the mean travel along the heading, a
    turn ends on its circle (the chord at the mean heading)."""
    dth, chord, half = turn(10.0, 10.0, 120.0, 1.0, False)
    assert (dth, chord, half) == (0.0, 10.0, 0.0)
    assert along(0.0, 0.0, 0.0, dth, chord, half) == (10.0, 0.0, 0.0)
    dth, chord, half = turn(0.0, 60.0, 120.0, 1.0, False)  # left still: a circle of radius 60 about the left track
    x, y, th = along(0.0, 0.0, 0.0, dth, chord, half)
    assert th == pytest.approx(0.5) and math.hypot(x, y - 60.0) == pytest.approx(60.0)


def test_the_fused_loops_are_compiled_with_their_kernels():
    """Each fused course and agent loop is the inlined form (its source was read)."""
    loops = [fused._line_follow_course, fused._beacon_course, fused_walker._walker_course,
             fused_agents.q_learning, fused_agents.soq, fused_agents._linear_sarsa3_for(3)]
    for made in loops:
        assert made.__code__.co_name.startswith(inline.PREFIX), made.__name__
