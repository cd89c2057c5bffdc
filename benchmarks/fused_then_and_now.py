"""The scalar engines now against an earlier revision's, in one process, side by side.

Run from the project root: ``python benchmarks/fused_then_and_now.py [--rev REV] [--slices
12] [--steps 4000]``. The package of ``REV`` (by default ``ff80247``, whose fused loops had
every formula written out) is taken from git (``git archive``) into a temporary folder as
``brickrl_then`` (its imports renamed), beside this checkout's ``brickrl``. The same
workloads (the line follower with linear Sarsa, the beacon search with SOQ, the walker
with linear Sarsa, each as the trainer plays them, and Gymnasium's CartPole with a random
policy as the reference) run in short slices, interleaved and in alternating order, and
each side's CPU time is summed: on a shared machine both sides see the same load. Prints
steps/s, the ratio to CartPole and now over then.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORKLOADS = (("line_follow", "line-follow", "linear-sarsa"), ("beacon", "beacon", "soq"),
             ("walker", "walker", "linear-sarsa"))
_NAME = re.compile(r"\bbrickrl(?=[.\s:])")


def unpack(rev, into):
    """``rev``'s ``src/brickrl`` as the package ``brickrl_then`` under ``into``."""
    archive = subprocess.run(["git", "-C", ROOT, "archive", rev, "src/brickrl"], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", into], input=archive, check=True)
    package = os.path.join(into, "brickrl_then")
    shutil.move(os.path.join(into, "src", "brickrl"), package)
    for folder, _, files in os.walk(package):
        for name in files:
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                with open(path, "w", encoding="utf-8") as f:
                    f.write(_NAME.sub("brickrl_then", text))


def trainer(package, task, agent):
    """A callable playing one training episode of ``package``'s trainer; its steps."""
    try:
        run_mod = __import__(package + ".experiments.runs.run", fromlist=["Run"])
        config_mod = __import__(package + ".experiments.runs.config", fromlist=["RunConfig"])
    except ImportError:  # before the experiments/ split
        run_mod = __import__(package + ".experiments.run", fromlist=["Run"])
        config_mod = __import__(package + ".experiments.runconfig", fromlist=["RunConfig"])
    run = run_mod.Run(config_mod.RunConfig(task=task, agent=agent, seed=1))
    count = [0]

    def episode():
        count[0] += 1
        return run.episode(count[0], "train")[0].steps

    return episode


def measure(slices, steps):
    """{workload: steps/s}, interleaved slices of CPU time."""
    from brickrl.experiments.engines.bench import cartpole_stepper

    work = {"cartpole": cartpole_stepper()}
    for name, task, agent in WORKLOADS:
        work["then_" + name] = trainer("brickrl_then", task, agent)
        work["now_" + name] = trainer("brickrl", task, agent)
    totals = {key: [0, 0.0] for key in work}
    items = list(work.items())
    for i in range(slices):
        for key, play in (items if i % 2 == 0 else items[::-1]):
            done, start = 0, time.process_time()
            while done < steps:
                done += play()
            totals[key][0] += done
            totals[key][1] += time.process_time() - start
    return {key: n / t for key, (n, t) in totals.items()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="ff80247", help="the earlier revision (default: %(default)s)")
    parser.add_argument("--slices", type=int, default=12)
    parser.add_argument("--steps", type=int, default=4000, help="steps per slice")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="brickrl-then-") as tmp:
        unpack(args.rev, tmp)
        sys.path.insert(0, tmp)
        sys.path.insert(0, os.path.join(ROOT, "src"))
        rate = measure(args.slices, args.steps)
    ref = rate["cartpole"]
    print("{} slices of {} steps; CartPole-v1 (random policy) {:,.0f} steps/s".format(args.slices, args.steps, ref))
    print("{:<12} {:>10} {:>8} {:>10} {:>8} {:>9}".format("workload", "then", "x CP", "now", "x CP", "now/then"))
    for name, _, _ in WORKLOADS:
        then, now = rate["then_" + name], rate["now_" + name]
        print("{:<12} {:>10,.0f} {:>8.2f} {:>10,.0f} {:>8.2f} {:>9.3f}".format(
            name, then, then / ref, now, now / ref, now / then))


if __name__ == "__main__":
    main()
