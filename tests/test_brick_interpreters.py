"""The on-brick core under the brick's interpreters: its tests under MicroPython, and
a static check that it uses no syntax newer than Python 3.5 (ev3dev-stretch)."""

import ast
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = pathlib.Path(sys.executable).parent


def _tool(name):
    path = shutil.which(name, path=str(BIN)) or shutil.which(name)
    assert path, "{} is missing: pip install -e '.[test]'".format(name)
    return path


def _core_test_count():
    count = 0
    for path in (ROOT / "tests" / "core").glob("test_*.py"):
        tree = ast.parse(path.read_text())
        count += sum(1 for node in tree.body
                     if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"))
    return count


def test_core_tests_pass_under_micropython():
    result = subprocess.run([_tool("micropython"), "tests/core/mp_run.py"], cwd=ROOT,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().splitlines()[-1] == "passed={} failed=0".format(_core_test_count())


def _vermin(target):
    return subprocess.run([_tool("vermin"), "-q", "-t=3.5-", "--violations", "--no-tips", str(target)],
                          capture_output=True, text=True, timeout=120)


def test_core_uses_only_python_3_5_syntax():
    result = _vermin(ROOT / "src" / "brickrl" / "core")
    assert result.returncode == 0 and not result.stdout.strip(), result.stdout + result.stderr


def test_the_syntax_check_catches_an_f_string(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('name = "ev3"\nprint(f"hello {name}")\n')
    result = _vermin(bad)
    assert result.returncode != 0 and "f-string" in result.stdout
