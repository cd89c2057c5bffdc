"""The stock-EV3 adapter over loopback Wi-Fi against the fake stock brick.

Run from the project root: ``python benchmarks/ev3dc_loopback.py``. It reports:

- decisions per second of the line-follow step (drive, wait, two lights, buttons)
  with the task's 30 ms period and with a 1 ms one (what the link and the fake cost);
- requests and replies per decision, as the fake counted them;
- how long after the last command was carried out (its reply sent) the motors stopped
  in the fake's world when the PC goes silent, when the link drops, and when the PC
  process is killed (SIGKILL), on the one monotonic clock of this process (the killed
  PC is a child process).

The fake runs the simulator in real time; its figures are loopback's, not a brick's.
"""

import importlib.util
import os
import signal
import statistics
import subprocess
import sys
import time

sys.path.insert(0, "src")

from brickrl.hardware.ev3dc import open_ev3  # noqa: E402
from brickrl.hardware.robot_task import RobotTask  # noqa: E402
from brickrl.sim import LineFollowSim  # noqa: E402

_spec = importlib.util.spec_from_file_location("fakestock", os.path.join("tests", "hardware", "fakes",
                                                                         "fakestock.py"))
fakestock = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fakestock)

LIGHTS = {"left": "in1", "right": "in4"}
STEPS, TRIALS = 300, 5
KILLED = """
import sys
from brickrl.hardware.ev3dc import open_ev3
brick = open_ev3(sys.argv[1], lights={"left": "in1", "right": "in4"})
print("driving", flush=True)
while True:
    brick.drive(25, 25)
    brick.wait(30)
    brick.light("left")
"""


def spec(fake):
    return "ev3:wifi:127.0.0.1:{}".format(fake.port)


def decisions(period_ms):
    fake = fakestock.FakeStockBrick()
    brick = open_ev3(spec(fake), lights=LIGHTS)
    task = RobotTask("line-follow", brick, {"period_ms": period_ms}, LineFollowSim().calibration)
    task.task.reset(None)
    before = fake.commands, fake.replies
    times = []
    for step in range(STEPS):
        t = time.perf_counter()
        task.step(step % 3)
        times.append((time.perf_counter() - t) * 1000)
    per = ((fake.commands - before[0]) / STEPS, (fake.replies - before[1]) / STEPS)
    brick.close()
    fake.close()
    assert not fake.errors, fake.errors
    times.sort()
    return {"period_ms": period_ms, "decisions_per_s": round(1000 * STEPS / sum(times), 1),
            "median_ms": round(statistics.median(times), 2), "p95_ms": round(times[int(0.95 * STEPS)], 2),
            "requests_per_decision": per[0], "replies_per_decision": per[1]}


def _stop_gap(fake):
    fake.catch_up()
    assert not fake.moving()
    return (max(t for t, _ in fake.expiries) - fake.last_done) * 1000


def deadman(how):
    gaps = []
    for _ in range(TRIALS):
        fake = fakestock.FakeStockBrick()
        if how == "killed":
            child = subprocess.Popen([sys.executable, "-c", KILLED, spec(fake)], stdout=subprocess.PIPE, text=True,
                                     env=dict(os.environ, PYTHONPATH="src"))
            child.stdout.readline()
            while fake.commands < 20:
                time.sleep(0.005)
            os.kill(child.pid, signal.SIGKILL)
            child.wait()
        else:
            brick = open_ev3(spec(fake), lights=LIGHTS)
            for _ in range(10):
                brick.drive(25, 25)
                brick.wait(30)
                brick.light("left")
            if how == "dropped":
                fake.drop()
        time.sleep(0.5)
        gaps.append(_stop_gap(fake))
        fake.close()
    return {"case": how, "trials": TRIALS, "max_ms_after_last_command": round(max(gaps), 1),
            "min_ms": round(min(gaps), 1)}


def main():
    for period in (30, 1):
        print(decisions(period))
    for how in ("silent", "dropped", "killed"):
        print(deadman(how))


if __name__ == "__main__":
    main()
