"""Which values of the beacon task's tables learning ever reaches, and what that does to
the leJOS text refresh (README, Storage: "The paper's own flash figures").

Run from the project root: ``python benchmarks/soq_table_coverage.py [SEED] [EPISODES,...]``
(default seed 0, 300,3000,10000 episodes). It trains the two baselines of
``soq-storage`` as ``lejos_text.text_refresh`` does (same seeding, doubles), plus
Q-learning with the paper's untried-first exploration, and prints at each checkpoint
the share of values tried and the refresh minutes as learned; then, for Q-learning at
the last checkpoint, where the untried values are: the states never acted in by IR
distance bin, and the untried actions of the other states by how often each was visited.
"""

import collections
import sys

sys.path.insert(0, "src")

from brickrl.core import Random, run_episode  # noqa: E402
from brickrl.experiments.papers.lejos_text import Acted, full_bytes, learned_fraction, refresh_minutes, text_bytes  # noqa: E402
from brickrl.experiments.papers.soq_storage import registry_agents  # noqa: E402
from brickrl.experiments.taskview import make_task  # noqa: E402

AGENTS = (("q-learning", "q-learning", {}), ("q-learning-untried", "q-learning", {"explore": "untried"}),
          ("soq", "soq", {}))
DISTANCE_BINS = 40
"""The beacon task's default distance bins (0..100 in steps of 2.5): a state is
``heading_bin * DISTANCE_BINS + distance_bin``, then two "not seen" states."""


def coverage(seed=0, checkpoints=(300, 3000, 10000)):
    """Each agent of ``AGENTS`` trained to each checkpoint: ``{"seed", "checkpoints",
    "agents": {label: [{"episodes", "learned", "states_acted", "minutes",
    "full_minutes"}, ...]}, "untried": [...]}``; ``untried``, per checkpoint, says where
    Q-learning's untried values are: ``never_acted`` (states never acted in),
    ``never_not_seen`` (of them the two "not seen" states), ``never_by_distance``
    (distance bin -> states) and ``untried_by_visits`` (how often a state with an untried
    action was visited -> its untried actions)."""
    out = {"seed": seed, "checkpoints": list(checkpoints), "distance_bins": DISTANCE_BINS, "agents": {},
           "untried": []}
    for label, name, params in AGENTS:
        task, options = make_task("beacon", seed)
        task.reseed(seed)
        watch = Acted(task)
        agent = registry_agents(task.n_states, task.n_actions, alpha=0.2, gamma=0.95, epsilon=0.1,
                                **params)(name, Random(seed))
        starts, done, rows = Random(seed + 1), 0, []
        for checkpoint in checkpoints:
            while done < checkpoint:
                run_episode(watch, agent, starts, options["max_steps"])
                done += 1
            rows.append({"episodes": done, "learned": learned_fraction(agent.table), "states_acted": len(watch.visits),
                         "minutes": refresh_minutes(text_bytes(agent.table)),
                         "full_minutes": refresh_minutes(full_bytes(agent.table))})
            if label == "q-learning":
                out["untried"].append(dict(episodes=done, **_untried(task, watch)))
        out["agents"][label] = rows
    return out


def _untried(task, watch):
    never = [s for s in range(task.n_states) if s not in watch.visits]
    by_distance = collections.Counter(s % DISTANCE_BINS for s in never if s < task.n_states - 2)
    untried = collections.Counter()
    for state, n in watch.visits.items():
        missing = sum(1 for a in range(task.n_actions) if (state, a) not in watch.pairs)
        untried["1" if n == 1 else "2-4" if n < 5 else "5-19" if n < 20 else "20+"] += missing
    return {"never_acted": len(never), "never_not_seen": sum(1 for s in never if s >= task.n_states - 2),
            "never_by_distance": dict((str(k), v) for k, v in sorted(by_distance.items())),
            "untried_by_visits": dict(untried)}


def main():
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 0
    checkpoints = [int(n) for n in sys.argv[2].split(",")] if len(sys.argv) > 2 else [300, 3000, 10000]
    result = coverage(seed, checkpoints)
    for label, rows in result["agents"].items():
        for row in rows:
            print("{:<19} {:>6} episodes: {:.1%} of values learned, {} states acted in, {:.2f} min as learned, "
                  "{:.2f} with every value learned".format(
                      label, row["episodes"], row["learned"], row["states_acted"], row["minutes"], row["full_minutes"]))
    last = result["untried"][-1]
    print("q-learning after {} episodes: {} states never acted in ({} of them 'not seen'); by distance bin "
          "(2.5 IR units each): {}".format(last["episodes"], last["never_acted"], last["never_not_seen"],
                                          last["never_by_distance"]))
    print("untried actions of the states acted in, by the state's visits: {} (total {})".format(
        last["untried_by_visits"], sum(last["untried_by_visits"].values())))


if __name__ == "__main__":
    main()
