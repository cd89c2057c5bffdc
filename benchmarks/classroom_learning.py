"""How the classroom tasks learn in the simulator, over seeds.

edge-follow: the paper's agent (linear Sarsa, epsilon 0.05, alpha 0.1, gamma 0.9, raw
readings; ``reproduce.PAPER_AGENT``) for 30 training episodes with a greedy test after
each: in how many seeds a greedy test laps within the 30; the first greedy lap's
decisions over the proportional heuristic's lap in the same seed (median and
bootstrap 95% CI over the seeds that lapped); and the hack: training episodes that
followed the wrong edge (200 decisions or more on it), and greedy tests that went a
quarter lap or more backwards.

wall-follow: tabular agents (Q-learning and Sarsa at their defaults) and linear Sarsa
for ``--episodes`` episodes with a greedy test every 5: the share of the last five
tests that went round the room, the first test that did, and the distance the last
test kept from the wall (mean and spread of the centre's distance), beside the
proportional heuristic's.

With ``--ppo STEPS``: Stable-Baselines3 PPO, default hyperparameters, for STEPS steps on
each environment of ``--tasks`` (``brickrl/EdgeFollow-v0``, ``brickrl/WallFollow-v0``,
their default ``progress`` rewards), then 10 greedy episodes from ``reset(seed=1000 +
i)``: laps and rounds of 10, and for edge-follow the laps made on the task's edge (fewer
than ``FOLLOWED_WRONG_EDGE`` decisions on the other) and how the others ended (needs
``pip install torch==2.13.0 && pip install 'brickrl[sb3]'``).

Usage: python benchmarks/classroom_learning.py [--seeds-edge 20] [--seeds-wall 10] [--episodes 100]
       [--tasks edge-follow wall-follow] [--ppo 200000 [--ppo-seed 0]]
"""

import argparse
import json
import time

from brickrl.experiments import registry
from brickrl.experiments.papers.reproduce import PAPER_AGENT
from brickrl.experiments.runs.rows import split
from brickrl.experiments.runs.run import Run
from brickrl.experiments.runs.config import RunConfig
from brickrl.experiments.report.stats import describe
from brickrl.experiments.tasks import task_spec
from brickrl.experiments.tasks.edge_follow import FOLLOWED_WRONG_EDGE

LAST_TESTS = 5


def _rounded(stats):
    return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in stats.items()}


def edge_follow(seeds):
    spec = task_spec("edge-follow")
    within, ratios, wrong_train, backwards_tests, tests = 0, [], 0, 0, 0
    heuristic_steps = []
    for seed in range(seeds):
        heuristic = Run(RunConfig("edge-follow", registry.HEURISTIC, episodes=1, seed=seed)).play()
        lap = heuristic[0].steps if heuristic[0].metrics["lap"] else None
        heuristic_steps.append(lap)
        rows = Run(RunConfig("edge-follow", "linear-sarsa", episodes=30, seed=seed, params=PAPER_AGENT,
                             test_every=1)).play()
        train, test = split(rows)
        summary = spec.summarize(train, test)
        learned = summary["first_test_lap_steps"]
        if summary["first_test_lap_episode"] is not None:
            within += 1
        ratios.append(learned / lap if learned is not None and lap else None)
        wrong_train += summary["train_episodes_wrong_edge"] or 0
        backwards_tests += sum(1 for r in test if r.metrics["progress"] < -0.25)
        tests += len(test)
    return {"seeds": seeds, "greedy_lap_within_30_episodes": within,
            "heuristic_lap_steps": _rounded(describe(heuristic_steps)),
            "learned_over_heuristic_lap": _rounded(describe(ratios)),
            "train_episodes_on_the_wrong_edge": "{} of {}".format(wrong_train, 30 * seeds),
            "greedy_tests_backwards": "{} of {}".format(backwards_tests, tests)}


def wall_follow(seeds, episodes):
    out = {"seeds": seeds, "episodes": episodes}
    heuristic = [Run(RunConfig("wall-follow", registry.HEURISTIC, episodes=1, seed=s)).play()[0] for s in range(seeds)]
    out["heuristic"] = {"round_rate": sum(1 for r in heuristic if r.metrics["round"]) / seeds,
                        "round_steps": _rounded(describe([r.steps for r in heuristic if r.metrics["round"]])),
                        "mean_wall_mm": _rounded(describe([r.metrics["mean_wall_mm"] for r in heuristic])),
                        "wall_spread_mm": _rounded(describe([r.metrics["wall_spread_mm"] for r in heuristic]))}
    for agent in ("q-learning", "sarsa", "linear-sarsa"):
        shares, firsts, walls, spreads = [], [], [], []
        for seed in range(seeds):
            rows = Run(RunConfig("wall-follow", agent, episodes=episodes, seed=seed, test_every=5)).play()
            _, test = split(rows)
            recent = test[-LAST_TESTS:]
            shares.append(sum(1 for r in recent if r.metrics["round"]) / len(recent))
            first = next((r for r in test if r.metrics["round"]), None)
            firsts.append(first.episode + 1 if first else None)
            walls.append(recent[-1].metrics["mean_wall_mm"])
            spreads.append(recent[-1].metrics["wall_spread_mm"])
        out[agent] = {"last_tests_round_share": _rounded(describe(shares)),
                      "seeds_all_last_tests_round": sum(1 for s in shares if s == 1.0),
                      "first_round_episode": _rounded(describe(firsts)),
                      "last_test_mean_wall_mm": _rounded(describe(walls)),
                      "last_test_wall_spread_mm": _rounded(describe(spreads))}
    return out


def _ending(info):
    """How a greedy episode that did not succeed ended."""
    if info.get("crashed") or info.get("off_mat"):
        return "crashed" if info.get("crashed") else "off the mat"
    if info.get("bumped"):
        return "bumped"
    return "backwards" if info.get("progress", 0.0) < -0.25 else "time limit"


def ppo(steps, tasks, seed=0):
    """PPO's greedy laps and rounds of 10 after ``steps`` of training on each environment."""
    try:
        import torch
        from stable_baselines3 import PPO
    except ImportError:
        raise SystemExit("--ppo needs Stable-Baselines3: pip install torch==2.13.0 && pip install 'brickrl[sb3]'")
    import gymnasium as gym

    import brickrl  # noqa: F401  (registers the environments)

    torch.set_num_threads(1)
    out = {}
    for task, env_id, success in (("edge-follow", "brickrl/EdgeFollow-v0", "lap"),
                                  ("wall-follow", "brickrl/WallFollow-v0", "round")):
        if task not in tasks:
            continue
        env, probe = gym.make(env_id), gym.make(env_id)
        model = PPO("MlpPolicy", env, seed=seed, device="cpu")
        start = time.perf_counter()
        model.learn(steps)
        wall = time.perf_counter() - start
        done_steps, own_edge, endings = [], 0, {}
        for i in range(10):
            obs, info = probe.reset(seed=1000 + i)
            n, over = 0, False
            while not over:
                action, _ = model.predict(obs, deterministic=True)
                obs, _, terminated, truncated, info = probe.step(int(action))
                n, over = n + 1, terminated or truncated
            if info[success]:
                done_steps.append(n)
                own_edge += info.get("wrong_edge_decisions", 0) < FOLLOWED_WRONG_EDGE
            else:
                ending = _ending(info)
                endings[ending] = endings.get(ending, 0) + 1
        out[env_id] = {"trained_steps": model.num_timesteps, "greedy_{}s_of_10".format(success): len(done_steps),
                       "mean_greedy_steps": sum(done_steps) / len(done_steps) if done_steps else None,
                       "others_ended": endings, "train_wall_s": round(wall, 1)}
        if task == "edge-follow":
            out[env_id]["greedy_laps_on_the_task_s_edge"] = own_edge
        print(env_id, json.dumps(out[env_id]), flush=True)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds-edge", type=int, default=20)
    parser.add_argument("--seeds-wall", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=100, help="wall-follow training episodes")
    parser.add_argument("--tasks", nargs="+", default=["edge-follow", "wall-follow"],
                        choices=["edge-follow", "wall-follow"])
    parser.add_argument("--ppo", type=int, metavar="STEPS",
                        help="only Stable-Baselines3 PPO, this many steps on each of --tasks' environments")
    parser.add_argument("--ppo-seed", type=int, default=0, help="PPO's seed")
    args = parser.parse_args()
    if args.ppo:
        ppo(args.ppo, args.tasks, args.ppo_seed)
        return
    if "edge-follow" in args.tasks:
        start = time.perf_counter()
        print("edge-follow", json.dumps(edge_follow(args.seeds_edge), indent=1), flush=True)
        print("edge-follow seconds", round(time.perf_counter() - start, 1), flush=True)
    if "wall-follow" in args.tasks:
        start = time.perf_counter()
        print("wall-follow", json.dumps(wall_follow(args.seeds_wall, args.episodes), indent=1), flush=True)
        print("wall-follow seconds", round(time.perf_counter() - start, 1))


if __name__ == "__main__":
    main()
