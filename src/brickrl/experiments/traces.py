"""Step-by-step traces of episodes, kept in a run directory for replays and the reward lab.

One gzip-compressed JSON-lines file per episode, ``traces/MODE-EPISODE.jsonl.gz``: a
header line (task, episode, mode, field names), then one list per step: the raw
observation, the action (None at the start), the reward, and the task's truth fields
(position, progress, on-track...). Plain JSON, so a trace from a real robot's run and
one from the simulator read the same way; written to a temporary name and renamed,
so a crash never leaves a trace that looks complete but is cut short.
"""

import gzip
import json
import os


def trace_path(run_dir, episode, mode):
    return os.path.join(run_dir, "traces", "{}-{:04d}.jsonl.gz".format(mode, episode))


def write_trace(run_dir, task, episode, mode, trace):
    """Write one episode's trace (rows of (obs, action, reward, info))."""
    fields = sorted(trace[0][3]) if trace else []
    path = trace_path(run_dir, episode, mode)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with gzip.open(path + ".tmp", "wt") as f:
        f.write(json.dumps({"task": task, "episode": episode, "mode": mode, "fields": fields}) + "\n")
        for obs, action, reward, info in trace:
            f.write(json.dumps([obs, action, reward] + [info[k] for k in fields]) + "\n")
    os.replace(path + ".tmp", path)


def read_trace(run_dir, episode, mode):
    """(header, steps) of a trace; each step a dict with obs, action, reward and the fields."""
    path = trace_path(run_dir, episode, mode)
    if not os.path.isfile(path):
        raise ValueError("{} has no {} trace of episode {} (record mode may exclude it)".format(
            run_dir, mode, episode))
    with gzip.open(path, "rt") as f:
        header = json.loads(f.readline())
        steps = []
        for line in f:
            obs, action, reward, *values = json.loads(line)
            step = {"obs": obs, "action": action, "reward": reward}
            step.update(zip(header["fields"], values))
            steps.append(step)
    return header, steps


def list_traces(run_dir):
    """(mode, episode) of every trace in a run directory, in order."""
    folder = os.path.join(run_dir, "traces")
    if not os.path.isdir(folder):
        return []
    out = []
    for name in os.listdir(folder):
        if name.endswith(".jsonl.gz"):
            mode, episode = name[:-len(".jsonl.gz")].split("-")
            out.append((mode, int(episode)))
    return sorted(out, key=lambda t: (t[1], t[0]))
