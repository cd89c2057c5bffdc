"""Which engine plays a group of runs: the rule of ``engine="auto"``, the same for
``sweep``, ``reproduce`` and ``demo``.

Runs whose configurations differ only in their seeds form a group. "auto" plays a group
on the batched engine (``batch.py``) when it has at least ``BATCH_SEEDS`` seeds and the
batch supports its configuration; every other run stays as configured (the scalar
engine by default), so its results are exactly what they would be without the rule.
"""

import dataclasses
import json

CHOICES = ("auto", "scalar", "batch")

BATCH_SEEDS = 128
"""The fewest seeds of one configuration that "auto" plays on the batched engine: the
measured crossover on the 2-core build machine (``benchmarks/engine_crossover.py``, end
to end, one batch process against the scalar engine on two worker processes). Scalar
time over batch time: Vamplew's line follower (10 episodes) 0.79 at 32 seeds, 1.03 at
64, 1.38 at 128; SOQ on the beacon (100 episodes) 0.84, 0.94, 1.32 and 2.75 at 256. At
128 seeds the batch won at every budget tried (2 to 100 episodes: 1.3 to 2.6), so the
rule counts seeds only; the reproductions' and the demo's default sizes (20, 10 and 3
seeds) stay scalar."""


def group_key(config):
    """What the runs of one group share: their configuration but the seed."""
    return json.dumps(dict(config.to_dict(), seed=0), sort_keys=True)


def choose(configs, engine="auto"):
    """``configs`` (``RunConfig``s) with each group the batched engine is to play marked
    ``engine="batch"``: none for "scalar", every group the batch supports for "batch",
    those of at least ``BATCH_SEEDS`` seeds for "auto".

    Raises:
        ValueError: an engine that is not one of ``CHOICES``.
    """
    if engine not in CHOICES:
        raise ValueError("engine must be one of {}, got {!r}".format(", ".join(CHOICES), engine))
    if engine == "scalar":
        return list(configs)
    from .batch import supports

    groups = {}
    for config in configs:
        groups.setdefault(group_key(config), []).append(config)
    chosen = {key for key, members in groups.items() if members[0].engine != "batch"
              and (engine == "batch" or len({c.seed for c in members}) >= BATCH_SEEDS) and supports(members[0])}
    return [dataclasses.replace(c, engine="batch") if group_key(c) in chosen else c for c in configs]
