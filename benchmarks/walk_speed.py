"""``brickrl reproduce vamplew-walk`` at its default size, timed against CartPole in the same run.

Prints the wall time of the reproduction (a separate process, as a user runs it: the
command line, with any further arguments passed on, e.g. ``--engine scalar``) over
``--rounds`` rounds, and Gymnasium ``CartPole-v1`` random-policy steps/s measured just
before and just after each, so a loaded machine shows in the reference.
Usage: python benchmarks/walk_speed.py [--rounds K] [reproduce options...]
"""

import json
import os
import subprocess
import sys
import tempfile
import time

from brickrl.experiments.bench import _cartpole, _rate


def main():
    args = sys.argv[1:]
    rounds = 1
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = int(args[i + 1])
        del args[i:i + 2]
    cartpole = _cartpole()
    results = []
    for _ in range(rounds):
        before = _rate(cartpole, 100000)
        with tempfile.TemporaryDirectory() as tmp:
            command = [sys.executable, "-m", "brickrl", "reproduce", "vamplew-walk", "--out",
                       os.path.join(tmp, "out")] + args
            start = time.perf_counter()
            out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
            seconds = time.perf_counter() - start
        after = _rate(cartpole, 100000)
        print(out)
        results.append({"reproduce_vamplew_walk_s": round(seconds, 1), "cartpole_steps_per_s_before": round(before),
                        "cartpole_steps_per_s_after": round(after), "load": os.getloadavg()[0]})
        print(json.dumps(results[-1]), flush=True)
    times = sorted(r["reproduce_vamplew_walk_s"] for r in results)
    print(json.dumps({"args": args, "rounds": rounds, "min_s": times[0], "median_s": times[len(times) // 2]}))


if __name__ == "__main__":
    main()
