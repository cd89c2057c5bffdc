"""Decisions + updates per second of every core agent, under CPython and MicroPython.

Run from the project root: ``python benchmarks/core_speed.py`` (or ``make bench``).
It measures in this interpreter, then runs itself under ``micropython`` and prints
both side by side, with the packed table sizes of Q-learning and SOQ at 1000 states
x 8 actions (the SOQ paper's scale). One "step" is one ``act`` plus one ``learn`` on a
synthetic stream of transitions; ``rng draws`` is the reference loop (one generator
draw per step) that separates interpreter speed from agent cost.

Under MicroPython this file only measures and prints JSON, so it avoids what that
interpreter lacks (subprocess, argparse, time.perf_counter).
"""

import json
import sys
import time

sys.path.insert(0, "src")

from brickrl.core import SOQ, BestActionTable, LinearSarsa, QLearning, QTable, Random, Sarsa, SarsaLambda  # noqa: E402

STATES, ACTIONS = 1000, 8
MICRO = sys.implementation.name == "micropython"


def _clock():
    return time.ticks_us() / 1e6 if MICRO else time.perf_counter()


def _elapsed(start):
    if MICRO:
        return time.ticks_diff(time.ticks_us(), int(start * 1e6)) / 1e6
    return time.perf_counter() - start


def _agents(rng):
    tab = dict(alpha=0.1, gamma=0.9, epsilon=0.05, rng=rng)
    lin = dict(alpha=0.1, gamma=0.9, epsilon=0.05, rng=rng)
    return [
        ("q-learning 1000x8", QLearning(STATES, ACTIONS, **tab), False),
        ("soq 1000x8", SOQ(STATES, ACTIONS, **tab), False),
        ("sarsa 1000x8", Sarsa(STATES, ACTIONS, **tab), False),
        ("sarsa-lambda 1000x8", SarsaLambda(STATES, ACTIONS, lam=0.9, **tab), False),
        ("linear-sarsa 2 features x 3", LinearSarsa(2, 3, **lin), True),
        ("linear-sarsa(0.9) 2 x 3", LinearSarsa(2, 3, lam=0.9, **lin), True),
    ]


def _stream(rng, linear, n=1024):
    # A random walk, as a robot's states follow each other; replayed in a loop so
    # that it fits MicroPython's small heap.
    out = []
    s = 0
    for _ in range(n):
        s = (s + rng.randrange(3) - 1) % STATES
        out.append([s / STATES - 0.5, (s % 97) / 97.0 - 0.5] if linear else s)
    return out


def measure(steps):
    rng = Random(1)
    results = {}
    start = _clock()
    for _ in range(steps):
        rng.random()
    results["rng draws (reference)"] = steps / _elapsed(start)
    for name, agent, linear in _agents(rng):
        obs = _stream(rng, linear)
        agent.reset_episode()
        action = agent.act(obs[0])
        start = _clock()
        for i in range(steps):
            o, o2 = obs[i & 1023], obs[(i + 1) & 1023]
            next_action = agent.act(o2)
            agent.learn(o, action, -1.0, o2, next_action, False)
            action = next_action
        results[name] = steps / _elapsed(start)
    return results


def main():
    steps = 20000
    if MICRO or "--json" in sys.argv:
        print(json.dumps(measure(steps)))
        return
    import shutil
    import subprocess

    cpython = measure(steps)
    micro = None
    exe = shutil.which("micropython", path=sys.prefix + "/bin") or shutil.which("micropython")
    if exe:
        out = subprocess.run([exe, __file__], capture_output=True, text=True, check=True).stdout
        micro = json.loads(out.strip().splitlines()[-1])
    print("core speed, decisions+updates per second ({} steps each)".format(steps))
    print("{:<28} {:>12} {:>12} {:>8}".format("agent", "CPython", "MicroPython", "ratio"))
    for name, value in cpython.items():
        m = micro[name] if micro else float("nan")
        print("{:<28} {:>12,.0f} {:>12,.0f} {:>8.2f}".format(name, value, m, m / value))
    q, b = QTable(STATES, ACTIONS).nbytes(), BestActionTable(STATES, ACTIONS)
    print("\ntable bytes at {} states x {} actions (packed: float32 values, 1-byte actions)".format(STATES, ACTIONS))
    print("  Q table (q-learning, sarsa)      {:>6}".format(q))
    print("  best-action table, tried mask    {:>6}  ({:.1f}x smaller)".format(b.nbytes(), q / b.nbytes()))
    nomask = BestActionTable(STATES, ACTIONS, track_tried=False).nbytes()
    print("  best-action table, no mask       {:>6}  ({:.1f}x smaller)".format(nomask, q / nomask))


if __name__ == "__main__":
    main()
