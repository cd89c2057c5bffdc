"""Is there a plausible walker under which the paper's agent converges to "both motors on"?

Vamplew's learner always converged to both motors on and made no progress in greedy
tests from the symmetric start (Section 5.1). For each walker variant below, this runs
``reproduce_vamplew_walk`` (the paper's agent; "both on": a greedy test choosing it on
90% of its steps; "no progress": under 10 mm) and prints, for the step-count
observation and for the encoder fix, the share of seeds both on without progress, both
on, and walking forward, with the reasoning behind each variant (docs/papers-robots.md).
Variants with a light drift take the layered loop (the fast engines do not model it).

Usage: python benchmarks/walker_profiles.py [--seeds N] [--episodes E] [--only A,B] [--json PATH]
"""

import dataclasses
import json
import sys
import time

from brickrl.experiments.papers.vamplew_walk import reproduce_vamplew_walk
from brickrl.sim.light_drift import LightDrift
from brickrl.sim.robots import VAMPLEW
from brickrl.sim.walker_world import WalkerSpec

RCX_DRIFT = VAMPLEW.light.drift
"""The line profile's drift of the RCX light sensor as the chassis moves: the same
sensor, on a body that rocks far more (its legs lift it by up to 24 mm)."""

VARIANTS = (
    # (name, reasoning, reproduce_vamplew_walk options)
    ("today", "the walker of `reproduce vamplew-walk`", {}),
    ("drift", "the RCX sensor's drift as the body moves (the line profile's, Section 5.1)",
     {"light_drift": RCX_DRIFT}),
    ("drift, fast", "the same drift, correlated over one decision period rather than a wheel turn",
     {"light_drift": LightDrift(RCX_DRIFT.sigma, 150.0)}),
    ("drift, no lock decay", "the drift, and both on walking once the sides are out of phase "
     "(Section 5.1: both on gives a moderate gait unless the legs start symmetric)",
     {"light_drift": RCX_DRIFT, "legs": WalkerSpec(lock_dps=0.0)}),
)


def _option(args, name, default, kind=str):
    return kind(args[args.index(name) + 1]) if name in args else default


def main():
    args = sys.argv[1:]
    seeds = _option(args, "--seeds", 10, int)
    episodes = _option(args, "--episodes", 100, int)
    only = _option(args, "--only", None)
    chosen = [v for v in VARIANTS if only is None or v[0] in only.split(",")]
    out = {"command": "python benchmarks/walker_profiles.py " + " ".join(args), "seeds": seeds,
           "episodes": episodes, "paper": "always both on, no progress in tests", "goal": ">= 14 of 20 seeds",
           "variants": []}
    print("{:<22} {:>8} {:>22} {:>8} {:>8}   {:>20} {:>8}".format(
        "variant", "seconds", "both on, no progress", "both on", "forward", "encoders: both on", "forward"))
    for name, why, options in chosen:
        start = time.time()
        result = reproduce_vamplew_walk(seeds=seeds, episodes=episodes, pauses=(4,), **options)
        paper, enc = result["paper"], result["encoders"]
        print("{:<22} {:>8.0f} {:>22.0%} {:>8.0%} {:>8.0%}   {:>20.0%} {:>8.0%}".format(
            name, time.time() - start, paper["both_on_no_progress_fraction"], paper["both_on_fraction"],
            paper["forward_fraction"], enc["both_on_fraction"], enc["forward_fraction"]))
        settings = {k: (dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v) for k, v in options.items()}
        out["variants"].append({"name": name, "reasoning": why, "options": settings,
                                "engine": result["settings"]["engine"], "paper": {
                                    k: paper[k] for k in ("both_on_no_progress_fraction", "both_on_fraction",
                                                          "forward_fraction", "mean_speed_mm_s")},
                                "encoders": {k: enc[k] for k in ("both_on_no_progress_fraction", "both_on_fraction",
                                                                 "forward_fraction", "mean_speed_mm_s")}})
    if "--json" in args:
        with open(_option(args, "--json", None), "w") as f:
            json.dump(out, f, indent=1, sort_keys=True)
            f.write("\n")


if __name__ == "__main__":
    main()
