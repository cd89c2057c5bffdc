"""The brick path under the interpreters bricks run: the core's tests under today's
MicroPython, the v1.11 32-bit core (LEGO's EV3 MicroPython) and CPython 3.5.3 (ev3dev's
python3); every exported module imported under the target's old interpreter; and a
static check that no brick-path file uses syntax or library parts newer than Python 3.4
(what vermin can say about the v1.11 core, whose language is about 3.4)."""

import ast
import os
import pathlib
import shutil
import subprocess
import sys

import pytest
from interpreters import micropython, micropython_v111, python35, run

from brickrl.experiments.export import _module_file, needed_modules

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(sys.executable).parent
INTERPRETERS = {"micropython": micropython, "v1.11-32bit": micropython_v111, "cpython-3.5.3": python35}
# What each target's old interpreter must import: the pybricks target's modules under
# the v1.11 core, the ev3dev target's (its remote server too) under CPython 3.5.3.
TARGETS = {"pybricks": micropython_v111, "ev3dev": python35}


def _core_test_count():
    count = 0
    for path in (ROOT / "tests" / "core").glob("test_*.py"):
        tree = ast.parse(path.read_text())
        count += sum(1 for node in tree.body
                     if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"))
    return count


@pytest.mark.parametrize("name", sorted(INTERPRETERS))
def test_core_tests_pass(name):
    exe = INTERPRETERS[name]()
    env = dict(os.environ, MICROPYPATH="src")
    code, out = run(exe, ["tests/core/mp_run.py"], cwd=ROOT, env=env, timeout=900)
    assert code == 0, out
    assert out.strip().splitlines()[-1] == "passed={} failed=0".format(_core_test_count()), out


def _brick_files():
    names = set(needed_modules("pybricks")) | set(needed_modules("ev3dev"))
    return sorted(_module_file(n) for n in names)


def _vermin(targets):
    vermin = shutil.which("vermin", path=str(BIN)) or shutil.which("vermin")
    assert vermin, "vermin is missing: pip install -e '.[test]'"
    return subprocess.run([vermin, "-q", "-t=3.4-", "--violations", "--no-tips"] + [str(t) for t in targets],
                          capture_output=True, text=True, timeout=300)


def test_every_brick_path_file_uses_only_python_3_4():
    files = _brick_files()
    assert any(f.endswith("hardware/program.py") for f in files)
    assert any(f.endswith("core/rng.py") for f in files)
    result = _vermin(files + [str(ROOT / "src" / "brickrl" / "core"), str(ROOT / "tests" / "core"),
                              str(ROOT / "tests" / "hardware" / "fakes")])
    assert result.returncode == 0 and not result.stdout.strip(), result.stdout + result.stderr


def test_the_syntax_check_catches_what_the_brick_lacks(tmp_path):
    for source, word in (('name = "ev3"\nprint(f"hello {name}")\n', "f-string"),
                         ("def f(x: int) -> int:\n    y: int = x\n    return y\n", "annotation"),
                         ("a = [1]\nb = [*a, *a]\n", "unpacking")):
        bad = tmp_path / "bad.py"
        bad.write_text(source)
        result = _vermin([bad])
        assert result.returncode != 0 and word in result.stdout.lower(), (source, result.stdout)


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_every_exported_module_imports_under_the_target_s_old_interpreter(target, tmp_path):
    exe = TARGETS[target]()
    names = [n for n in needed_modules(target)]
    for name in names:  # the exported layout: brickrl/... beside main.py
        src = pathlib.Path(_module_file(name))
        dst = tmp_path / src.relative_to(ROOT / "src")
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
    script = tmp_path / "imports.py"
    script.write_text("import sys\nsys.path.insert(0, '.')\nnames = {!r}\nfor name in names:\n"
                      "    __import__(name)\nprint('imported', len(names))\n".format(names))
    code, out = run(exe, [str(script)], cwd=tmp_path, env=dict(os.environ, MICROPYPATH="."), timeout=120)
    assert code == 0 and out.strip().splitlines()[-1] == "imported {}".format(len(names)), out


def test_detect_knows_lego_s_image(tmp_path):
    exe = micropython_v111()
    pkg = tmp_path / "pybricks"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "ev3devices.py").write_text("")
    source = ("import sys; sys.path.insert(0, {!r}); sys.path.insert(0, {!r}); "
              "from brickrl.hardware import detect; print(sys.implementation.name, detect())").format(
                  str(ROOT / "src"), str(tmp_path))
    code, out = run(exe, ["-c", source], timeout=60)
    assert code == 0 and out.split() == ["pybricks-micropython", "pybricks"], out
