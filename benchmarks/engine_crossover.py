"""Where the batched engine passes the scalar one: seeds of one configuration x episodes.

Each point is one group of N seeds of one configuration, E episodes each, played end to
end by ``groups.run_all`` (results database included) on the scalar engine (one run per
worker process, ``--workers``, default the CPU count) and on the batched engine, one
after the other; CartPole-v1 (random policy) is timed before each point as the
machine's load. Workloads, as the reproductions and the demo configure them:

- ``line``: Vamplew's line follower (linear Sarsa, the paper's settings, the
  ``forward-on-track`` reward, a greedy test after every episode): the demo and
  ``reproduce vamplew-line``;
- ``soq``, ``q-learning``: the beacon search at ``reproduce soq-beacon``'s settings
  (a greedy test every 2 episodes, the whole table saved each episode: ``store=full``).

Prints one JSON line per point: seconds per engine, ``batch_vs_scalar`` (scalar
seconds over batch seconds: above 1 the batch wins) and CartPole's steps/s. The
crossover ``TaskSpec.batch_seeds`` comes from these.

Usage: python benchmarks/engine_crossover.py WORKLOAD SEEDS,... EPISODES,... [--workers W] [--rounds R]
"""

import argparse
import json
import os
import tempfile
import time

from brickrl.experiments.bench import _cartpole, _rate
from brickrl.experiments.groups import run_all
from brickrl.experiments.reproduce import PAPER_AGENT
from brickrl.experiments.runconfig import RunConfig
from brickrl.experiments.soq_beacon import BASE


def jobs(workload, seeds, episodes):
    if workload == "line":
        return [("paper", RunConfig("line-follow", "linear-sarsa", episodes=episodes, seed=s, params=PAPER_AGENT,
                                    reward="forward-on-track")) for s in range(seeds)]
    return [(workload, RunConfig("beacon", workload, episodes=episodes, seed=s, params=BASE, test_every=2,
                                 store="full")) for s in range(seeds)]


def timed(workload, seeds, episodes, engine, workers):
    with tempfile.TemporaryDirectory(dir=os.path.join("out")) as tmp:
        start = time.perf_counter()
        grouped = run_all(jobs(workload, seeds, episodes), tmp, workers, engine=engine)
        seconds = time.perf_counter() - start
    steps = sum(r.steps for runs in grouped.values() for _, rows in runs for r in rows)
    return seconds, steps


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("workload", choices=("line", "soq", "q-learning"))
    parser.add_argument("seeds")
    parser.add_argument("episodes")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    os.makedirs("out", exist_ok=True)
    for episodes in [int(e) for e in args.episodes.split(",")]:
        for seeds in [int(n) for n in args.seeds.split(",")]:
            for _ in range(args.rounds):
                cartpole = _rate(_cartpole(), 20000)
                point = {"workload": args.workload, "seeds": seeds, "episodes": episodes,
                         "cartpole_steps_per_s": round(cartpole), "load": round(os.getloadavg()[0], 1)}
                for engine in ("scalar", "batch"):
                    seconds, steps = timed(args.workload, seeds, episodes, engine, args.workers)
                    point[engine + "_s"] = round(seconds, 2)
                    point[engine + "_steps"] = steps
                point["batch_vs_scalar"] = round(point["scalar_s"] / point["batch_s"], 3)
                print(json.dumps(point), flush=True)


if __name__ == "__main__":
    main()
