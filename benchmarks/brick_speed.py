"""The core's speed on the brick's interpreters: generator draws and line-follow decisions.

Run from the project root: ``python benchmarks/brick_speed.py`` measures here, then
under each interpreter named by ``BRICKRL_MICROPYTHON_V111`` (the v1.11 core, 32-bit,
as on the EV3), ``BRICKRL_MICROPYTHON_V111_64``, ``BRICKRL_PYTHON35`` and the test
extra's ``micropython``, where set or found, and prints a table. No interpreter here is
a brick: the 32-bit build has the brick's int sizes but an x86 CPU, so its figures are
a proxy, to be scaled by the CPU (the EV3's 300 MHz ARM926 without an FPU does floats
in software; docs/ev3-facts.md).

A "decision" is one step of ``core.run_episode`` on the line-follow task over a brick
whose I/O costs nothing: two light readings, the calibration, the encoder, ``act`` and
``learn``. Under MicroPython this file only measures and prints JSON, so it uses only
what the v1.11 core has.
"""

import sys

sys.path.insert(0, "src")

from brickrl.core import LinearSarsa, QLearning, Random, run_episode  # noqa: E402
from brickrl.core.compat import dumps  # noqa: E402
from brickrl.core.encoding import encoder, encoding_spec  # noqa: E402
from brickrl.core.features import Calibration  # noqa: E402
from brickrl.core.tasks.line_follow import LineFollowTask  # noqa: E402

CPYTHON = sys.implementation.name == "cpython"
DRAWS = 100000
DECISIONS = 20000
ENV = ("BRICKRL_MICROPYTHON_V111", "BRICKRL_MICROPYTHON_V111_64", "BRICKRL_PYTHON35")


def _clock():
    if CPYTHON:
        import time
        return time.perf_counter()
    import utime
    return utime.ticks_us() / 1e6


class _StillBrick:
    """A brick whose readings drift along a fixed pattern and whose I/O takes no time."""

    def __init__(self):
        self.t = 0

    def drive(self, left, right):
        pass

    def wait(self, ms):
        self.t += 1

    def light(self, sensor):
        return 8 + (self.t * 7 + (3 if sensor == "left" else 0)) % 67


class _Encoded:
    def __init__(self, task, encode):
        self.task, self.encode = task, encode

    def reset(self, rng):
        return self.encode(self.task.reset(rng))

    def step(self, action):
        obs, reward, done = self.task.step(action)
        return self.encode(obs), reward, done


def _decisions(agent, spec):
    task = LineFollowTask(_StillBrick(), Calibration(75, 8), lambda: False, period_ms=30)
    rng = Random(2)
    start = _clock()
    run_episode(_Encoded(task, encoder(spec)), agent, rng, DECISIONS)
    return DECISIONS / (_clock() - start)


def measure():
    rng = Random(1)
    out = {}
    start = _clock()
    for _ in range(DRAWS):
        rng.random()
    out["random()"] = DRAWS / (_clock() - start)
    start = _clock()
    for _ in range(DRAWS):
        rng.randrange(3)
    out["randrange(3)"] = DRAWS / (_clock() - start)
    options = {"bins": 5, "features": "raw"}
    raw = encoding_spec(options, False, n_features=2)
    index = encoding_spec(options, True, n_features=2)
    out["decisions linear-sarsa"] = _decisions(LinearSarsa(2, 3, 0.1, 0.9, 0.05, rng=Random(3)), raw)
    tabular = QLearning(index["size"], 3, 0.1, 0.9, 0.05, rng=Random(3))
    out["decisions q-learning"] = _decisions(tabular, index)
    return out


def main():
    if not CPYTHON or "--json" in sys.argv:
        print(dumps(measure()))
        return
    import json
    import os
    import shutil
    import subprocess

    columns = [("CPython " + sys.version.split()[0], measure())]
    found = [(name, os.environ.get(name)) for name in ENV]
    extra = shutil.which("micropython", path=os.path.dirname(sys.executable))
    found.append(("micropython (test extra)", extra))
    for name, exe in found:
        if exe and not os.access(exe, os.X_OK):
            print("{}={} is not an executable (unpack a .tgz first); skipped".format(name, exe))
        elif exe:
            # Pybricks' unix build prints to stderr.
            done = subprocess.run([exe, __file__, "--json"], capture_output=True, text=True, check=True)
            lines = (done.stdout + done.stderr).strip().splitlines()
            columns.append((name, json.loads(lines[-1])))
    print("per second, one run each ({} draws, {} decisions); a busy machine varies by a third".format(
        DRAWS, DECISIONS))
    for label, figures in columns:
        cells = ("{} {:,.0f}".format(k, v) for k, v in sorted(figures.items()))
        print("{:<32} ".format(label) + "  ".join(cells))


if __name__ == "__main__":
    main()
