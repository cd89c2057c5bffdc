"""``brickrl replay``: one recorded episode as a single self-contained HTML page.

The page (``replay_page.html``, filled in here) needs no network: its script and
style are inline, the mat is a downscaled PNG in a ``data:`` URL, the episode is a
JSON literal. It shows the mat and the robot's path, animated (play, pause, a scrub
bar, ``#t=STEP`` in the URL to jump), charts of the sensor readings, actions, return
and the truth the robot cannot sense, and, for line-follow agents, what the agent
learned (``learned.policy_grid``), with the state being visited highlighted.
"""

import base64
import html
import io
import json
import math
import os

from PIL import Image

from .learned import cell_of, policy_grid
from .rundir import load_run
from .traces import list_traces, read_trace
from .trainer import load_trained

MAT_PX = 360
"""Longest side of the embedded mat image, in pixels (small file, still readable)."""
ACTION_COLORS = ("#2a9d3a", "#1f6fd1", "#e07b00", "#8e44ad", "#c0392b", "#16a085", "#7f8c8d", "#d4ac0d")


def pick_episode(run_dir, episode=None, mode="test"):
    """The (episode, mode) to show: ``episode`` if recorded, else the last recorded one of ``mode``."""
    if mode not in ("test", "train"):
        raise ValueError("mode must be 'test' or 'train', got {!r}".format(mode))
    load_run(run_dir)
    recorded = [e for m, e in list_traces(run_dir) if m == mode]
    if not recorded:
        raise ValueError("{} has no recorded {} episodes (train with --record {})".format(
            run_dir, mode, "all" if mode == "train" else "test"))
    if episode is None:
        return recorded[-1], mode
    if episode not in recorded:
        raise ValueError("{} has no recorded {} episode {}; recorded: {}..{}".format(
            run_dir, mode, episode, recorded[0], recorded[-1]))
    return episode, mode


def mat_data_url(mat, longest=MAT_PX):
    """The mat as a greyscale PNG ``data:`` URL, its longest side ``longest`` pixels."""
    buffer = io.BytesIO()
    mat.to_png(buffer)
    image = Image.open(io.BytesIO(buffer.getvalue()))
    factor = longest / max(image.size)
    image = image.resize((max(1, round(image.size[0] * factor)), max(1, round(image.size[1] * factor))),
                         Image.LANCZOS)
    out = io.BytesIO()
    image.save(out, "PNG", optimize=True)
    return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode("ascii")


def _round(value, digits):
    if isinstance(value, bool) or value is None:
        return value
    return round(value, digits) if math.isfinite(value) else None


def episode_data(run, steps):
    """The JSON the page animates: the mat, the robot's geometry, the steps as columns."""
    task, options = run.task, run.options
    world = task.world
    ret, total = [], 0.0
    for s in steps:
        total += s["reward"]
        ret.append(round(total, 4))
    obs = [[_round(v, 3) for v in (s["obs"] if isinstance(s["obs"], list) else [s["obs"]])] for s in steps]
    columns = {"x": [_round(s["x"], 1) for s in steps], "y": [_round(s["y"], 1) for s in steps],
               "theta": [_round(s["theta"], 3) for s in steps], "obs": obs,
               "action": [s["action"] for s in steps], "ret": ret}
    grid = policy_grid(run)
    if grid:
        columns["cell"] = [cell_of(s["obs"], grid["n"]) for s in steps]
    sensors = list(world.robot.light_sensors.values()) or [world.robot.ir_sensor]
    return {
        "mat": {"width": world.mat.width, "height": world.mat.height, "png": mat_data_url(world.mat)},
        "robot": {"radius": world.robot.body_radius_mm, "sensors": [list(p) for p in sensors]},
        "beacon": list(world.beacon_at) if world.beacon_at else None,
        "actions": list(run.spec.action_names),
        "obs_names": list(run.spec.obs_names),
        "period_ms": options["period_ms"],
        "steps": columns,
        "truth": {k: [_round(s[k], 4) for s in steps] for k in run.spec.truth_charts},
    }, grid


def policy_svg(grid, actions):
    """The policy grid as inline SVG: rows the left reading (dark at the top), columns the right."""
    n, size, pad = grid["n"], 22, 40
    parts = ['<div>{}</div>'.format(html.escape(grid["title"])),
             '<svg id="policy" xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'.format(
                          w=max(200, pad + n * size + 10), h=pad + n * size + 30)]
    for r, row in enumerate(grid["cells"]):
        for c, action in enumerate(row):
            colour = "#ddd" if action is None else ACTION_COLORS[action % len(ACTION_COLORS)]
            label = "untried" if action is None else actions[action]
            parts.append('<rect id="cell-{r}-{c}" x="{x}" y="{y}" width="{s}" height="{s}" fill="{f}" stroke="#fff">'
                         '<title>left bin {r}, right bin {c}: {t}</title></rect>'.format(
                             r=r, c=c, x=pad + c * size, y=pad - 16 + r * size, s=size, f=colour,
                             t=html.escape(label)))
    parts.append('<text x="{x}" y="{y}" font-size="11">right reading: dark .. white</text>'.format(
        x=pad, y=pad - 16 + n * size + 14))
    parts.append('<text x="12" y="{y}" font-size="11" transform="rotate(-90 12 {y})">left: dark .. white</text>'.format(
        y=pad - 16 + n * size))
    parts.append("</svg>")
    return "".join(parts)


def render(run, header, steps):
    """The page's HTML for one episode's trace."""
    data, grid = episode_data(run, steps)
    config = run.config
    outcome = run.spec.outcome(steps[-1])
    title = "{} {} episode {} ({})".format(config.task, config.agent, header["episode"], header["mode"])
    reward = config.reward or "{} (default)".format(run.spec.default_reward)
    subtitle = "seed {}, reward {}, {} steps, {}".format(config.seed, reward, len(steps) - 1, outcome)
    with open(os.path.join(os.path.dirname(__file__), "replay_page.html")) as f:
        page = f.read()
    # "</" inside a script literal would end the script early.
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return (page.replace("__TITLE__", html.escape(title)).replace("__SUBTITLE__", html.escape(subtitle))
            .replace("__POLICY__", policy_svg(grid, data["actions"]) if grid else "")
            .replace("__DATA__", payload))


def replay(run_dir, out, episode=None, mode="test"):
    """Write the replay page of one recorded episode; returns {"path", "bytes", "episode", "mode", "steps"}."""
    episode, mode = pick_episode(run_dir, episode, mode)
    run = load_trained(run_dir)
    if not run.spec.obs_names:
        raise ValueError("{} is a {} run, which replay does not show yet".format(run_dir, run.config.task))
    header, steps = read_trace(run_dir, episode, mode)
    page = render(run, header, steps)
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    with open(out + ".tmp", "w") as f:
        f.write(page)
    os.replace(out + ".tmp", out)
    return {"path": out, "bytes": len(page.encode()), "episode": episode, "mode": mode, "steps": len(steps) - 1}
