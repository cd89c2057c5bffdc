"""The replay page in a real browser (Debian's chromium, headless), the trajectory PNG, the CLI."""

import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest
from cli_support import one_line_error, run_cli
from PIL import Image

from brickrl.experiments.replay import replay
from brickrl.experiments.runconfig import RunConfig
from brickrl.experiments.trainer import train

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
needs_chromium = pytest.mark.skipif(not os.path.exists(CHROMIUM),
                                    reason="Debian's chromium is not installed (apt-get install chromium)")
WINDOW = (1100, 800)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    run = tmp_path_factory.mktemp("replay") / "run"
    train(RunConfig("line-follow", "sarsa", episodes=2, seed=1, record="all", task_params={"max_steps": 600}),
          str(run), show_progress=False)
    return run


def _chromium(url, profile, *args):
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--enable-logging=stderr", "--v=0", "--user-data-dir={}".format(profile),
             "--window-size={},{}".format(*WINDOW)]
    out = subprocess.run([CHROMIUM] + flags + list(args) + [url], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return out


def _page_state(page, frame, profile):
    """The page's own report after it ran: frame, robot position in canvas px, errors."""
    out = _chromium("file://{}#t={}".format(page, frame), profile, "--virtual-time-budget=5000", "--dump-dom")
    found = re.search(r'<output id="state"[^>]*>(.*?)</output>', out.stdout)
    assert found, out.stdout[-2000:]
    console_errors = [line for line in out.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    return json.loads(found.group(1).replace("&quot;", '"')), console_errors


def _robot_centroid(png):
    """Centre of the robot's blue body in the screenshot's mat area (None if not drawn)."""
    rgb = np.asarray(Image.open(png).convert("RGB").crop((0, 60, 540, 650)), dtype=int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    rows, cols = np.nonzero((b > 150) & (b > r + 60) & (b > g + 40))
    if len(rows) < 50:
        return None
    return (cols.mean(), rows.mean())


def test_page_is_one_self_contained_file(run_dir, tmp_path):
    result = replay(str(run_dir), str(tmp_path / "r.html"))
    page = (tmp_path / "r.html").read_text()
    assert result["mode"] == "test" and result["episode"] == 1  # the last recorded test episode
    assert "data:image/png;base64," in page and "<script>" in page
    assert not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', page), "the page must not fetch anything"
    assert "<link" not in page and "<script src" not in page
    assert result["bytes"] == len(page.encode()) < 150_000
    assert 'id="cell-' in page  # the sarsa table, as a picture


@needs_chromium
def test_browser_draws_animates_and_logs_no_errors(run_dir, tmp_path):
    page = tmp_path / "r.html"
    result = replay(str(run_dir), str(page))
    late = result["steps"] * 3 // 4
    early_state, early_console = _page_state(page, 0, tmp_path / "p1")
    late_state, late_console = _page_state(page, late, tmp_path / "p2")
    assert (early_state["frame"], late_state["frame"]) == (0, late)
    assert early_state["errors"] == late_state["errors"] == [] and early_console == late_console == []
    moved = [abs(a - b) for a, b in zip(early_state["robot_px"], late_state["robot_px"])]
    assert max(moved) > 20, (early_state, late_state)
    shots = []
    for frame, profile in ((0, "s1"), (late, "s2")):
        png = tmp_path / "{}.png".format(profile)
        _chromium("file://{}#t={}".format(page, frame), tmp_path / profile, "--virtual-time-budget=5000",
                  "--screenshot={}".format(png))
        colours = Image.open(png).convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours and len(colours) > 50, "the screenshot is blank"
        shots.append(_robot_centroid(png))
    assert None not in shots, "no robot drawn on the mat"
    drawn = [abs(a - b) for a, b in zip(*shots)]
    assert max(drawn) > 20, shots  # the drawn robot moved, as the page says it did
    expected = [a - b for a, b in zip(late_state["robot_px"], early_state["robot_px"])]
    assert all(abs((s1 - s0) - e) < 25 for s0, s1, e in zip(shots[0], shots[1], expected)), (shots, expected)


@needs_chromium
def test_a_broken_page_is_caught(run_dir, tmp_path):
    page = tmp_path / "broken.html"
    replay(str(run_dir), str(page))
    page.write_text(page.read_text().replace("const S = D.steps", "const S = D.no_such_thing"))
    out = _chromium("file://{}".format(page), tmp_path / "p", "--virtual-time-budget=3000", "--dump-dom")
    state = re.search(r'<pre id="errors">(.*?)</pre>', out.stdout, re.S)
    assert state and "TypeError" in state.group(1)  # the page's own error list
    assert "Uncaught TypeError" in out.stderr  # and chromium's console log


def test_cli_writes_the_page_and_the_trajectory(run_dir, tmp_path):
    result = run_cli("replay", run_dir, "--episode", 0, "--mode", "train", "--out", tmp_path / "r.html",
                  "--png", tmp_path / "t.png")
    assert result.exit_code == 0, result.output
    assert "train episode 0" in result.output
    assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert Image.open(tmp_path / "t.png").size[0] > 400


def test_cli_bad_input_is_one_line(run_dir, tmp_path):
    one_line_error(run_cli("replay", tmp_path / "nope", "--out", tmp_path / "r.html"), "run directory not found")
    one_line_error(run_cli("replay", run_dir, "--episode", 7, "--out", tmp_path / "r.html"),
                    "no recorded test episode 7")
    bare = tmp_path / "bare"
    train(RunConfig("line-follow", "sarsa", episodes=1, record="none", task_params={"max_steps": 50}),
          str(bare), show_progress=False)
    one_line_error(run_cli("replay", bare, "--out", tmp_path / "r.html"), "no recorded test episodes")
    assert not (tmp_path / "r.html").exists()


def test_a_run_trained_on_a_robot_is_refused_without_contacting_it(tmp_path):
    run_dir = tmp_path / "robot-run"
    train(RunConfig("line-follow", "sarsa", episodes=1, record="test", task_params={"max_steps": 30}),
          str(run_dir), show_progress=False)
    config = json.loads((run_dir / "config.json").read_text())
    config["robot"] = "remote:192.0.2.1:8765"  # TEST-NET: nothing answers there
    del config["identity"]  # as a run from before identities (an edited config is refused anyway)
    (run_dir / "config.json").write_text(json.dumps(config))
    with pytest.raises(ValueError, match="trained on a robot .*evaluate"):
        replay(str(run_dir), str(tmp_path / "r.html"))
