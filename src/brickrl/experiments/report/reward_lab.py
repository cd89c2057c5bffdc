"""``brickrl reward-lab``: re-score a run's logged transitions under another reward, and flag the hacks.

A run trained with ``record="all"`` keeps every step of every episode (``traces.py``).
The lab replays each logged transition (obs, action, next_obs) through a reward
function, sums the new return per episode, and runs the detectors of ``exploits.py``
on the re-scored steps: a teacher sees, without retraining, whether a reward would
have paid for what the robot did.

``example()`` reproduces Vamplew's Section 5.2 in the simulator: linear Sarsa trained
with ``on-track``, its flags, the same traces re-scored with ``forward-on-track``, and
runs retrained with ``forward-on-track``.
"""

import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed

from brickrl.core.tasks.line_follow import FORWARD

from .exploits import find_exploits
from ..runs.lock import lock_dir
from ..runs.progress import runs_progress
from ..papers.reproduce import PAPER_AGENT
from ..rewards import RewardCode, is_file_spec
from ..runs.config import RunConfig
from ..runs.rundir import load_run, read_config
from ..tasks import all_tasks, task_spec
from ..taskview import make_task
from ..runs.traces import list_traces, read_trace
from ..runs.trainer import run_reward, train

KINDS = ("no-progress", "turned-around", "oscillating", "wrong-edge")


def forward_pace(config):
    """mm per step of driving straight forward, measured on the run's simulated robot."""
    task, _ = make_task(config.task, config.seed, config.task_params)
    world = task.world
    world.set_pose(world.mat.width / 2, world.mat.height / 2, 0.0)
    world.drive(*task.task.commands[FORWARD])
    world.advance(task.task.period_ms)
    return math.hypot(world.x - world.mat.width / 2, world.y - world.mat.height / 2)


def rescore(steps, reward):
    """The steps with each transition's reward replaced by ``reward(obs, action, next_obs)``."""
    out = [dict(steps[0], reward=0.0)] if steps else []
    for before, after in zip(steps, steps[1:]):
        out.append(dict(after, reward=float(reward(before["obs"], after["action"], after["obs"]))))
    return out


def lab(run_dir, reward=None, say=None, accept_loss=False):
    """Re-score and check every recorded episode of a line-follow run trained with record "all".

    Args:
        run_dir: the run directory.
        reward: a built-in reward name or ``file.py:function``; default the run's own
            (a reward file: the run's pinned copy, checked by ``trainer.run_reward``).
        say: prints one line (which reward code runs).

    Returns:
        {"run_dir", "reward", "reward_code" (the code that ran, in words: a file's
        sha256, and whether it is the run's pinned copy or the file as it is now),
        "trained_with", "episodes": [per-episode dict], "flagged": {kind: [[episode,
        mode], ...]}, "constant": the reward every step was paid, if all were paid the
        same, else None}; each episode (numbered from 1) has its steps, logged and new
        return, final progress, lap, and its flags.

    Raises:
        ValueError: not a run, a task whose reward cannot be replaced, no training traces, a bad reward.
    """
    load_run(run_dir, accept_loss, say)
    config, meta = read_config(run_dir)
    if not task_spec(config.task).reward_files:
        raise ValueError("reward-lab works on runs of tasks whose reward can be replaced ({}); {} is a {} "
                         "run".format(", ".join(n for n, s in all_tasks().items() if s.reward_files), run_dir,
                                      config.task))
    if config.robot is not None:
        raise ValueError("{} was trained on a robot ({}): the lab's flags come from the simulator's truth "
                         "(progress along the line), which a robot does not know; replay it instead".format(
                             run_dir, config.robot))
    traces = list_traces(run_dir)
    if config.record != "all" or not any(mode == "train" for mode, _ in traces):
        raise ValueError("{} has no training traces (trained with record {!r}); train it with --record all".format(
            run_dir, config.record))
    trained_with = config.reward or task_spec(config.task).default_reward
    spec = reward or trained_with
    names = task_spec(config.task).action_names
    if reward is None:
        code = run_reward(run_dir, config, meta, None, say or (lambda message: None))
        ran = spec if code is None else "{}:{}, the run's pinned copy (sha256 {}; trained as {})".format(
            os.path.join(run_dir, "reward.py"), code.function, code.sha256[:12], trained_with)
    else:
        code = RewardCode.from_file(spec) if is_file_spec(spec) else None
        ran = spec if code is None else "{} as the file is now (sha256 {}{})".format(
            spec, code.sha256[:12], "" if meta.get("reward_sha256") in (None, code.sha256) else
            "; the run was trained with other code, sha256 {}".format(meta["reward_sha256"][:12]))
    function = code.load(names) if code else spec
    task, _ = make_task(config.task, config.seed, config.task_params, function)
    if getattr(task, "pays_progress", False):
        others = [r for r in task_spec(config.task).rewards if r != spec]
        raise ValueError("reward {!r} is the simulator's truth, not a function of the readings: the lab re-scores "
                         "the readings' rewards ({}): give one, e.g. --reward {}".format(
                             spec, ", ".join(others), others[0]))
    function = task.task.reward
    pace = forward_pace(config)
    episodes = []
    flagged = {kind: [] for kind in KINDS}
    rescored = []
    for mode, episode in sorted(traces, key=lambda t: (t[1], t[0] != "train")):  # a test after its training
        _, steps = read_trace(run_dir, episode, mode)
        rescored.append((mode, episode, steps, rescore(steps, function)))
    scale = max((s["reward"] for _, _, _, new in rescored for s in new[1:]), default=0.0)
    for mode, episode, steps, new in rescored:
        flags = find_exploits(new, task.track, pace, scale)
        for kind in sorted(set(f["kind"] for f in flags)):
            flagged[kind].append([episode + 1, mode])
        last = steps[-1]
        episodes.append({"episode": episode + 1, "mode": mode, "steps": len(steps) - 1,
                         "logged_return": sum(s["reward"] for s in steps[1:]),
                         "return": sum(s["reward"] for s in new[1:]),
                         "progress": last["progress"], "lap": bool(last["lap"]), "flags": flags})
    paid = set(s["reward"] for _, _, _, new in rescored for s in new[1:])
    return {"run_dir": run_dir, "reward": spec, "reward_code": ran, "trained_with": trained_with,
            "episodes": episodes, "flagged": flagged, "constant": paid.pop() if len(paid) == 1 else None}


def flag_rates(results):
    """Over several labs: episodes checked and, per kind, how many were flagged (and in how many any)."""
    episodes = [e for r in results for e in r["episodes"]]
    out = {"episodes": len(episodes), "any": sum(1 for e in episodes if e["flags"])}
    for kind in KINDS:
        out[kind] = sum(1 for e in episodes if any(f["kind"] == kind for f in e["flags"]))
    tests = [e for e in episodes if e["mode"] == "test"]
    out["test_laps"] = sum(e["lap"] for e in tests)
    out["test_episodes"] = len(tests)
    return out


def _train(job):
    config, run_dir = job
    train(config, run_dir, show_progress=False)
    return run_dir


def example(out_dir, seeds=3, episodes=8, workers=None):
    """Vamplew's hack and its fix: on-track runs, re-scored, and forward-on-track runs.

    Returns {"seeds", "episodes", "conditions": [{"name", "runs", "rates"}],
    "retrained"} where ``rates`` is ``flag_rates`` of that condition's labs and
    ``retrained`` the ``changes`` from the first condition to the retrained one.
    """
    if os.path.exists(out_dir) and os.listdir(out_dir):
        raise ValueError("{} is not empty; choose another --out".format(out_dir))
    with lock_dir(out_dir, "reward-lab output {}".format(out_dir)):
        return _example(out_dir, seeds, episodes, workers)


def _example(out_dir, seeds, episodes, workers):
    jobs = [(RunConfig("line-follow", "linear-sarsa", episodes=episodes, seed=s, params=PAPER_AGENT,
                       reward=reward, record="all"), os.path.join(out_dir, "{}-s{}".format(reward, s)))
            for reward in ("on-track", "forward-on-track") for s in range(seeds)]
    workers = workers or min(len(jobs), os.cpu_count() or 1)
    dirs = [run_dir for _, run_dir in jobs]
    with runs_progress("reward-lab example", len(jobs)) as bar:
        if workers > 1:
            with ProcessPoolExecutor(workers) as pool:
                for future in as_completed([pool.submit(_train, job) for job in jobs]):
                    future.result()
                    bar.advance()
        else:
            for job in jobs:
                _train(job)
                bar.advance()
    on, fixed = dirs[:seeds], dirs[seeds:]
    conditions = [
        ("trained with on-track", on, None),
        ("the same runs re-scored with forward-on-track", on, "forward-on-track"),
        ("retrained with forward-on-track", fixed, None),
    ]
    out = {"seeds": seeds, "episodes": episodes, "out_dir": out_dir, "conditions": []}
    for name, runs, reward in conditions:
        results = [lab(d, reward) for d in runs]
        out["conditions"].append({"name": name, "runs": runs, "rates": flag_rates(results),
                                  "examples": _examples(results)})
    out["retrained"] = changes(out["conditions"][0]["rates"], out["conditions"][2]["rates"])
    return out


def changes(before, after):
    """How a fix changed the flags: {kind: (episodes flagged before, after)} split into
    those that fell ("fewer"), rose ("more") and stayed ("same")."""
    out = {"fewer": {}, "more": {}, "same": {}}
    for kind in KINDS:
        pair = (before[kind], after[kind])
        out["fewer" if pair[1] < pair[0] else "more" if pair[1] > pair[0] else "same"][kind] = pair
    return out


def _examples(results, per_kind=1):
    """One explained flag per kind, for printing."""
    seen = {}
    for r in results:
        for e in r["episodes"]:
            for f in e["flags"]:
                if len(seen.setdefault(f["kind"], [])) < per_kind:
                    seen[f["kind"]].append("{} {} episode {}: {}".format(
                        os.path.basename(r["run_dir"]), e["mode"], e["episode"], f["explanation"]))
    return [line for kind in KINDS for line in seen.get(kind, [])]
