"""Simulator speed against a reference, measured in one run (``brickrl bench``).

The reference is Gymnasium's ``CartPole-v1`` (``gym.make``) stepped with a random
policy. The figures, each as steps/s and as a ratio to the reference:

- ``line_follow``: the line follower with linear Sarsa learning, ``beacon``: the
  beacon search with SOQ learning, ``walker``: Vamplew's walker with linear Sarsa, each
  as the trainer plays them (``Engine.play``, whose fused loops give
  ``core.run_episode``'s episodes bit for bit), and the same through the layered loop
  (``core.run_episode`` itself, ``*_layered``): ``*_fused_vs_layered`` is what the
  fused loops gain;
- ``batch_line_follow``, ``batch_beacon``, ``batch_walker``: the batched engine
  (``experiments.batch``) with ``batch_n`` robots and their learners (linear Sarsa, SOQ,
  linear Sarsa) in lockstep (robot-steps/s);
- ``train_line_follow``: a default ``brickrl train line-follow --agent linear-sarsa``
  as a separate process, end to end (start, run directory, records, store), its
  steps over its wall time;
- ``first_step_s``: from starting a process to its first line-follow step, once the
  truth maps and the compiled modules are cached (a first process fills both caches;
  the child may write ``.pyc`` files even where ``PYTHONDONTWRITEBYTECODE`` is set
  here, as an installed package has them).

Machines here are shared and noisy, so the workloads are measured in ``rounds``
rounds, each round the reference then every workload moments apart; a rate is the
median of its rounds and a ratio the ratio of medians. Compare the ratios, not the
absolute numbers across runs.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import gymnasium as gym

from brickrl.experiments.engines.episode import Engine
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.config import RunConfig


def _median(values):
    values = sorted(values)
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2.0


def rate(run, steps):
    """Steps/s of calling ``run()`` (which returns the steps it took) until ``steps``."""
    done = 0
    start = time.perf_counter()
    while done < steps:
        done += run()
    return done / (time.perf_counter() - start)


def cartpole_stepper():
    """The reference: a callable playing one CartPole-v1 episode with a random policy."""
    env = gym.make("CartPole-v1")
    env.reset(seed=1)
    env.action_space.seed(1)

    def episode():
        n = 0
        env.reset()
        while True:
            n += 1
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                return n

    return episode


def _trainer(task, agent, fused=True):
    run = Run(RunConfig(task=task, agent=agent, seed=1))
    if not fused:
        run.engine = Engine(run.spec, run.view, run.agent, run.options["max_steps"], 1, fused=False)
    count = [0]

    def episode():
        count[0] += 1
        return run.episode(count[0], "train")[0].steps

    return episode


FIRST_STEP = """
from brickrl.core import Random
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.runs.run import Run
run = Run(RunConfig(task="line-follow", agent="linear-sarsa", seed=0))
run.view.reset(Random(0))
run.view.step(0)
print("stepped", flush=True)
"""


def first_step_s():
    """Seconds from starting a Python process to its first line-follow step (cache warm)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    times = []
    for _ in range(3):  # the first fills the caches if they are cold
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", FIRST_STEP], check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - start)
    return min(times[1:])


def train_rate():
    """Steps/s of a default ``brickrl train line-follow --agent linear-sarsa``, end to end."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "brickrl", "train", "line-follow", "--agent", "linear-sarsa",
                        "--out", out], check=True, capture_output=True)
        seconds = time.perf_counter() - start
        with open(os.path.join(out, "episodes.jsonl")) as f:
            steps = sum(json.loads(line)["steps"] for line in f if line.strip())
    return steps / seconds


RATIOS = (("line_follow_vs_cartpole", "line_follow_linear_sarsa_steps_per_s"),
          ("beacon_vs_cartpole", "beacon_soq_steps_per_s"),
          ("walker_vs_cartpole", "walker_linear_sarsa_steps_per_s"),
          ("batch_line_follow_vs_cartpole", "batch_line_follow_steps_per_s"),
          ("batch_beacon_vs_cartpole", "batch_beacon_steps_per_s"),
          ("batch_walker_vs_cartpole", "batch_walker_steps_per_s"))

LAYERED = (("line_follow", "line-follow", "linear-sarsa", "line_follow_linear_sarsa_steps_per_s"),
           ("beacon", "beacon", "soq", "beacon_soq_steps_per_s"),
           ("walker", "walker", "linear-sarsa", "walker_linear_sarsa_steps_per_s"))
"""Each scalar workload again through the layered loop: (name, task, agent, fused key)."""


def _batch(task, agent, n):
    """The batched engine (``experiments.batch``) at ``n`` seeds: lockstep steps of all
    robots, as robot-steps per call."""
    from brickrl.experiments.engines.batch_line_follow import make_batch

    batch = make_batch([RunConfig(task=task, agent=agent, seed=s, episodes=1000) for s in range(n)])
    state = {}

    def play():
        if "run" not in state:
            state["run"] = batch.stepper()
        return next(state["run"])

    return play


def measure(steps=30000, rounds=3, train=True, batch_n=1024):
    """A dict of steps/s for each workload, the ratios to CartPole and ``first_step_s``."""
    workloads = {"cartpole_random_steps_per_s": cartpole_stepper(),
                 "line_follow_linear_sarsa_steps_per_s": _trainer("line-follow", "linear-sarsa"),
                 "beacon_soq_steps_per_s": _trainer("beacon", "soq"),
                 "walker_linear_sarsa_steps_per_s": _trainer("walker", "linear-sarsa")}
    for name, task, agent, _ in LAYERED:
        workloads[name + "_layered_steps_per_s"] = _trainer(task, agent, fused=False)
    if batch_n:
        workloads["batch_line_follow_steps_per_s"] = _batch("line-follow", "linear-sarsa", batch_n)
        workloads["batch_beacon_steps_per_s"] = _batch("beacon", "soq", batch_n)
        workloads["batch_walker_steps_per_s"] = _batch("walker", "linear-sarsa", batch_n)
    per_round = []
    for _ in range(rounds):
        per_round.append({key: rate(run, steps) for key, run in workloads.items()})
    figures = {key: _median([r[key] for r in per_round]) for key in workloads}
    ref = figures["cartpole_random_steps_per_s"]
    for ratio, key in RATIOS:
        if key in workloads:
            figures[ratio] = figures[key] / ref
    for name, _, _, key in LAYERED:
        figures[name + "_layered_vs_cartpole"] = figures[name + "_layered_steps_per_s"] / ref
        figures[name + "_fused_vs_layered"] = figures[key] / figures[name + "_layered_steps_per_s"]
    if batch_n:
        figures["batch_n"] = batch_n
    if train:
        figures["train_line_follow_steps_per_s"] = train_rate()
        # The reference again, right after: the whole train run is one long measurement.
        ref_after = rate(workloads["cartpole_random_steps_per_s"], steps)
        figures["train_line_follow_vs_cartpole"] = (figures["train_line_follow_steps_per_s"]
                                                    / max(ref, ref_after))
        figures["first_step_s"] = first_step_s()
    figures["steps"] = steps
    figures["rounds"] = rounds
    return figures
