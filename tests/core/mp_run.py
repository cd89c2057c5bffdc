"""Run the core's tests under the ``micropython`` executable (no pytest there).

Usage, from the project root: ``micropython tests/core/mp_run.py``. Every function
named ``test_*`` in every ``tests/core/test_*.py`` is called; the last line is
``passed=N failed=M`` and the exit code is 1 if anything failed or nothing ran.
"""

import sys

sys.path.insert(0, "tests/core")
sys.path.insert(0, "src")

from storekit import listdir  # noqa: E402 (the path first; no os.listdir on the v1.11 core)

passed = 0
failed = 0
for filename in sorted(listdir("tests/core")):
    if not (filename.startswith("test_") and filename.endswith(".py")):
        continue
    module = __import__(filename[:-3])
    for name in sorted(dir(module)):
        if not name.startswith("test_"):
            continue
        try:
            getattr(module, name)()
            passed += 1
        except Exception as e:
            failed += 1
            print("FAIL {}.{}: {}: {}".format(filename, name, type(e).__name__, e))
print("passed={} failed={}".format(passed, failed))
sys.exit(1 if failed or not passed else 0)
