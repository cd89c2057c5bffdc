"""The pages' figures (README.md and docs/**/*.md) are the figure files' (``experiments.figures``):
none edited by hand."""

import json
import os

import pytest

from tools import figures
from tools.figures import FIGURES, dumps, load, main, pages, quoted, render

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIGURES_DIR = os.path.join(ROOT, "docs", "figures")
PAGES = pages(ROOT)


def _read(page):
    with open(os.path.join(ROOT, page)) as f:
        return f.read()


def test_the_pages_are_found():
    assert PAGES[0] == "README.md" and os.path.join("docs", "vamplew-line.md") in PAGES
    assert os.path.join("docs", "lessons", "1-reward-hacking.md") in PAGES


@pytest.mark.parametrize("page", PAGES)
def test_every_page_is_what_the_figure_files_render(page):
    text = _read(page)
    assert render(text, FIGURES_DIR) == text, (
        "a figure in {} differs from docs/figures: run make figures (or, for an edit of the page, "
        "make figures NAMES=none)".format(page))


def test_every_figure_file_is_of_the_size_its_entry_says_and_the_pages_quote_them_all():
    names = set().union(*(quoted(_read(page)) for page in PAGES))
    assert names == set(FIGURES), "every figure file is quoted, and only those"
    for name, figure in FIGURES.items():
        doc = load(name, FIGURES_DIR)
        assert (doc["figure"], doc["reproduction"], doc["kwargs"]) == (name, figure.reproduction, figure.kwargs), (
            "docs/figures/{}.json was made with other settings: run make figures {}".format(name, name))
        assert doc["machine_dependent"] == figure.machine_dependent


@pytest.mark.parametrize("name", ["line-facts", "storage-grid", "sim-facts", "cost-presets"])
def test_a_cheap_figure_rerun_gives_its_file_exactly(name):
    result, _ = FIGURES[name].compute()
    assert json.loads(json.dumps(result)) == load(name, FIGURES_DIR)["result"], (
        "{} moved: run make figures {}".format(name, name))


def _write(tmp_path, name, result):
    doc = {"figure": name, "reproduction": FIGURES[name].reproduction, "kwargs": FIGURES[name].kwargs,
           "machine_dependent": False, "result": result, "run": {"seconds": 12.3}}
    (tmp_path / (name + ".json")).write_text(dumps(doc))


def test_blocks_and_inline_values_are_rewritten_from_the_files(tmp_path):
    _write(tmp_path, "line-facts", {"floor_decisions": 1506.96, "nested": {"list": [0.5, {"x": 7}]}})
    _write(tmp_path, "vamplew-line", {"heuristic_lap_steps": 2000.0})
    _write(tmp_path, "bench", {"cartpole_random_steps_per_s": 100.0, "beacon_soq_steps_per_s": 250.0,
                               "beacon_vs_cartpole": 2.5})
    text = ("floor <!-- figure: line-facts floor_decisions ,.0f -->9<!-- /figure --> decisions, "
            "<!-- figure: line-facts nested/list/1/x -->old<!-- /figure -->, "
            "<!-- figure: line-facts @seconds .0f -->1<!-- /figure --> s, "
            "x<!-- figure: line-facts,vamplew-line =floor-ratio .2f --><!-- /figure -->\n"
            "<!-- figures: bench bench -->\nhand-edited\n<!-- /figures -->\n")
    out = render(text, str(tmp_path))
    assert out.startswith("floor <!-- figure: line-facts floor_decisions ,.0f -->1,507<!-- /figure --> decisions, "
                          "<!-- figure: line-facts nested/list/1/x -->7<!-- /figure -->, "
                          "<!-- figure: line-facts @seconds .0f -->12<!-- /figure --> s, "
                          "x<!-- figure: line-facts,vamplew-line =floor-ratio .2f -->0.75<!-- /figure -->\n")
    assert "hand-edited" not in out and "| beacon, SOQ learning (scalar engine) | 250 | 2.50 |" in out
    assert render(out, str(tmp_path)) == out


def test_a_figure_edited_by_hand_is_caught():
    text = _read(os.path.join("docs", "vamplew-line.md"))
    start = text.index("<!-- figure: line-facts floor_decisions ,.0f -->") + len(
        "<!-- figure: line-facts floor_decisions ,.0f -->")
    edited = text[:start] + "1,495" + text[text.index("<!-- /figure -->", start):]
    assert render(edited, FIGURES_DIR) != edited


@pytest.mark.parametrize("text, message", [
    ("<!-- figure: no-such x -->1<!-- /figure -->", "unknown figure 'no-such'"),
    ("<!-- figure: line-facts no/such -->1<!-- /figure -->", "line-facts has no no/such"),
    ("<!-- figure: line-facts =nope -->1<!-- /figure -->", "unknown derived figure 'nope'"),
    ("<!-- figures: line-facts nope -->\n<!-- /figures -->", "unknown figure view 'nope'"),
    ("<!-- figure: soq-beacon equal_time_minutes -->1<!-- /figure -->", "soq-beacon.json is missing"),
])
def test_a_wrong_marker_or_a_missing_file_is_one_line_naming_it(tmp_path, text, message):
    _write(tmp_path, "line-facts", {"floor_decisions": 1.0})
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        render(text, str(tmp_path))


def test_the_command_refuses_an_unknown_figure_with_exit_2(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("nothing generated\n")
    assert main(["no-such", "--page", str(readme), "--dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown figure 'no-such'" in err
    assert main(["line-facts", "--page", str(readme), "--dir", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "line-facts.json").read_text())
    assert doc["result"]["floor_decisions"] == pytest.approx(1506.96, abs=0.01)
    assert set(doc["run"]) >= {"seconds", "ended_utc"} and figures.path_of("x", "d") == os.path.join("d", "x.json")


GENERATED_PAGES = ("simulator-speed.md", "vamplew-line.md", "soq-beacon.md", "storage.md", "vamplew-walk.md")
"""Pages of docs/ whose tables are all reproduction (or bench) figures."""


def test_every_table_of_the_figure_pages_is_generated():
    for page in GENERATED_PAGES:
        inside, hand = False, []
        for line in (line.strip() for line in _read(os.path.join("docs", page)).splitlines()):  # blocks may sit in list items
            if line.startswith("<!-- figures: "):
                inside = True
            elif line == "<!-- /figures -->":
                inside = False
            elif line.startswith("| ") and not inside:
                hand.append(line)
        assert not hand, "{}: a table outside a generated block: {}".format(page, hand[0])


def test_a_file_older_than_its_reproductions_output_asks_for_a_rerun(tmp_path):
    _write(tmp_path, "vamplew-walk", {"settings": {}})  # what format_walk no longer finds
    with pytest.raises(ValueError, match='does not fit view text .*make figures NAMES="vamplew-walk"'):
        render("<!-- figures: vamplew-walk -->\n<!-- /figures -->", str(tmp_path))


def test_the_table1_views_render_what_a_small_run_measured(tmp_path):
    from tools.figure_views import ci
    from brickrl.experiments.papers.reproduce import vamplew_line

    full = {}
    for name, protocol in (("vamplew-line-paper", "paper"), ("vamplew-line", "every")):
        result = json.loads(json.dumps(vamplew_line(seeds=2, episodes=4, workers=1, protocol=protocol,
                                                    out_dir=str(tmp_path / name))))
        full[name] = json.loads(json.dumps(result))
        _write(tmp_path, name, FIGURES[name].keep(result))
    text = ("<!-- figures: vamplew-line-paper,vamplew-line line-table1 -->\n<!-- /figures -->\n"
            "<!-- figures: vamplew-line-paper line-margins -->\n<!-- /figures -->\n"
            "<!-- figures: vamplew-line line-timing -->\n<!-- /figures -->\n"
            "<!-- figure: vamplew-line-paper =line-before-lap:cut --><!-- /figure --> of "
            "<!-- figure: vamplew-line-paper =line-before-lap:episodes --><!-- /figure -->, "
            "<!-- figure: vamplew-line-paper variants/paper/before_first_lap_stats/tests c0 --><!-- /figure -->\n")
    out = render(text, str(tmp_path))
    assert "| on-track decisions before it | 3,176 (71-514 per episode) |" in out
    assert "| greedy tests in the run | 4 in 18 episodes |" in out
    # Tests do not learn: training, and so the experience before the first training lap, is
    # the same under both protocols, which the table says rather than repeats.
    training = [line for line in out.splitlines() if line.startswith(("| first training lap", "| on-track", "| all"))]
    assert len(training) == 3 and all(line.endswith("| the same |") for line in training)
    assert out.count("| the same |") == 3 and "| all decisions before it | not reported |" in out
    assert "| 220 mm (default) |" in out and "| `ideal` | 30 ms |" in out
    paper = full["vamplew-line-paper"]["variants"]["paper"]
    before = []
    for table in paper["table1"]:
        lap = next((r["episode"] for r in table if r["mode"] == "train" and r["lap"]), None)
        before += [r for r in table if r["mode"] == "train" and (lap is None or r["episode"] < lap)]
    cut = sum(1 for r in before if r["decisions"] == 4000)
    assert out.splitlines()[-1].startswith(
        "<!-- figure: vamplew-line-paper =line-before-lap:cut -->{}<!-- /figure --> of "
        "<!-- figure: vamplew-line-paper =line-before-lap:episodes -->{}<!-- /figure -->, ".format(cut, len(before)))
    assert out.splitlines()[-1].endswith(ci(paper["before_first_lap_stats"]["tests"]) + "<!-- /figure -->")
    assert render(out, str(tmp_path)) == out


def test_the_command_rewrites_every_page_that_quotes_a_figure_and_only_those(tmp_path, monkeypatch, capsys):
    _write(tmp_path, "line-facts", {"floor_decisions": 1506.96})
    (tmp_path / "docs" / "lessons").mkdir(parents=True)
    quoting = "x <!-- figure: line-facts floor_decisions ,.0f -->1<!-- /figure -->\n"
    (tmp_path / "README.md").write_text(quoting)
    (tmp_path / "docs" / "lessons" / "a.md").write_text(quoting)
    (tmp_path / "docs" / "plain.md").write_text("no figures\n")
    monkeypatch.chdir(tmp_path)
    assert pages() == ["README.md", os.path.join("docs", "plain.md"), os.path.join("docs", "lessons", "a.md")]
    assert main(["--render-only", "--dir", str(tmp_path)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "README.md: rewritten", "{}: rewritten".format(os.path.join("docs", "lessons", "a.md"))]
    for page in ("README.md", os.path.join("docs", "lessons", "a.md")):
        assert (tmp_path / page).read_text() == quoting.replace("-->1<", "-->1,507<")
    assert (tmp_path / "docs" / "plain.md").read_text() == "no figures\n"
    (tmp_path / "docs" / "bad.md").write_text("<!-- figure: line-facts no/such -->1<!-- /figure -->\n")
    (tmp_path / "README.md").write_text(quoting)
    assert main(["--render-only", "--dir", str(tmp_path)]) == 2
    assert (tmp_path / "README.md").read_text() == quoting, "a bad marker anywhere leaves every page as it was"
