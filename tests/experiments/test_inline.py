"""The inliner: a loop compiled with its kernels' bodies gives the loop's own results, and
refuses what it cannot compile as the same code."""

import importlib
import math
import traceback

import pytest

from brickrl.experiments.engines import fused, fused_agents, fused_walker, inline
from brickrl.experiments.engines.inline import KernelError, inlined
from brickrl.sim.kinematics import along, turn


def scaler(gain, offset):
    def scale(v, dim):
        v = v * gain + offset
        if dim is not None:
            v *= dim
        return v

    return scale


def swap(a, b):
    return b, a


def clamp(v, low=0.0):
    out = v if v > low else low
    return out


def norm(a, b):
    s = clamp(a * a + b * b)  # a kernel calling a kernel
    return math.sqrt(s)


def lift(a, b):
    a += 1.0
    c = a + b
    return a, c


def loop(n, gain):
    scale = scaler(gain, 0.25)
    a, b, total = 1.0, -2.0, 0.0
    for i in range(n):
        a, b = swap(a, b)  # the result reads the names it assigns
        v = scale(a, None)
        w = scale(b, 0.5)
        r = norm(v, w)
        total += r + clamp(w - v)  # a call inside an expression stays a call
        total, u = lift(total, total)  # the copy in of ``a`` is not the only read of total
        total += u * 1e-3
    return a, b, total


def test_the_inlined_loop_gives_the_loop_s_floats():
    fast = inlined(loop, swap=swap, clamp=clamp, norm=norm, scale=scaler, lift=lift)
    assert fast is not loop and fast.__wrapped__ is loop
    for n, gain in ((0, 1.0), (1, 3.0), (7, -1.5), (40, 0.1)):
        assert fast(n, gain) == loop(n, gain)


def other(gain, offset):
    def scale(v, dim):
        return v

    return scale


def uses_other(gain):
    scale = other(gain, 0.0)
    v = scale(1.0, None)
    return v


def test_a_kernel_instance_of_other_code_is_refused_when_bound():
    fast = inlined(uses_other, scale=scaler)
    with pytest.raises(KernelError, match="not the kernel the loop was compiled with"):
        fast(2.0)


def early(v):
    if v > 0:
        return v
    return -v


def starred(*v):
    return v


def defines(v):
    def inner():
        return v

    return inner() + 1


def uses_each(v):
    r = early(v)
    r = starred(r)
    r = defines(r)
    return r


@pytest.mark.parametrize("kernel, message", [
    (early, "returns before its last statement"),
    (starred, "only plain parameters"),
    (defines, "defines a function"),
])
def test_kernels_it_cannot_compile_as_the_same_code_are_refused(kernel, message):
    with pytest.raises(KernelError, match=message):
        inlined(uses_each, **{kernel.__name__: kernel})


def test_a_loop_with_a_closure_is_refused():
    gain = 2.0

    def uses(v):
        r = swap(v, gain)
        return r

    with pytest.raises(KernelError, match="module-level"):
        inlined(uses, swap=swap)


def uses_prefix(v):
    _in_x = swap(v, v)
    return _in_x


def test_a_loop_using_the_inliner_s_prefix_is_refused():
    with pytest.raises(KernelError, match="prefix"):
        inlined(uses_prefix, swap=swap)


def uses_norm(v):
    r = norm(v, 0.0)
    return r


def test_an_error_inside_a_kernel_points_at_its_call_in_the_loop():
    fast = inlined(uses_norm, norm=norm, clamp=clamp)
    with pytest.raises(TypeError) as caught:
        fast("text")
    frame = traceback.extract_tb(caught.tb)[-1]
    assert frame.filename == __file__
    assert frame.line == "r = norm(v, 0.0)"


def test_a_loop_without_source_runs_as_written():
    space = {"swap": swap}
    exec("def uses(a, b):\n    a, b = swap(a, b)\n    return a - b\n", space)
    assert inlined(space["uses"], swap=swap) is space["uses"]


def test_a_compiled_loop_is_cached_and_a_damaged_entry_rebuilt(tmp_path, monkeypatch):
    """The first compilation writes the cache; a later one reads it; an entry with any
    byte changed is not trusted but compiled again and rewritten."""
    monkeypatch.setenv("BRICKRL_CACHE_DIR", str(tmp_path))
    kernels = dict(swap=swap, clamp=clamp, norm=norm, scale=scaler, lift=lift)
    assert inlined(loop, **kernels)(7, -1.5) == loop(7, -1.5)
    (entry,) = tmp_path.glob("inlined-*.bin")
    key = inline._key(loop, kernels)
    assert inline._read(str(entry), key) is not None
    data = entry.read_bytes()
    for at in (0, 20, len(data) // 2, len(data) - 1):
        damaged = bytearray(data)
        damaged[at] ^= 0x40
        entry.write_bytes(bytes(damaged))
        assert inline._read(str(entry), key) is None
        assert inlined(loop, **kernels)(7, -1.5) == loop(7, -1.5)
        assert inline._read(str(entry), key) is not None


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
