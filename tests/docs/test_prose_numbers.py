"""No measured number is written by hand: the README's prose, and that of every page that
quotes a figure file, holds no measured-looking number (a decimal, a thousands separator,
a percentage, "N of M", "Nx" or "xN") outside a generated block or inline value
(``tools/figures.py``), a code span or a fenced block (commands and their settings), except
the phrases of ``ALLOWED``: the papers' own figures and constants that are settings."""

import os
import re

import pytest

from tools.figures import BLOCK, INLINE, quoted

from .docpages import ROOT, pages, read

MEASURED = re.compile(
    r"\d+(?:\.\d+)?\s?%"  # a percentage
    r"|\b\d+ of \d+\b"  # N of M
    r"|\b\d+(?:\.\d+)?x\b|\bx\d+(?:\.\d+)?\b"  # Nx, xN (times)
    r"|\d{1,3}(?:,\d{3})+"  # a thousands separator
    r"|\d+\.\d+")  # a decimal point
"""What looks like a measurement."""

ALLOWED = (
    # The papers' own figures, quoted.
    "variations of up to 10%", "1,000 states x 10 actions",
    # Versions, and budgets given as commands' arguments.
    "MicroPython v1.11", "Python 3.5", "(3.10 or newer)",
    "10 seeds x 1,000 episodes", "12 seeds x 3,000 episodes",
    # A statistic's name.
    "95% CI",
)
"""Phrases that may hold such numbers; each must still be found on some page."""


SETTING = re.compile(r"\b(?:alpha|gamma|epsilon|lambda)(?:\s*=\s*|\s+)-?\d+(?:\.\d+)?\b"
                     r"|\bSections?\s+\d+(?:\.\d+)?(?:(?:,\s+|\s+and\s+)\d+(?:\.\d+)?)*")
"""An agent's parameter (the papers' settings), or a reference to a paper's section."""


def prose(text):
    """``text`` without what may hold numbers: generated blocks and inline values, fenced
    blocks, code spans (commands and their settings), link targets, HTML comments, agent
    parameters and section references."""
    text = BLOCK.sub(" ", INLINE.sub(" ", text))
    text = re.sub(r"^([ \t]*)(```|~~~).*?^\1\2[^\n]*$", " ", text, flags=re.S | re.M)
    text = re.sub(r"`[^`\n]+`", " ", text)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    return SETTING.sub(" ", re.sub(r"<!--.*?-->", " ", text, flags=re.S))


def measured(text, allowed=ALLOWED):
    """The measured-looking numbers in ``text``'s prose, each with its line, as
    [(line number, the number, the line)]; the ``allowed`` phrases are blanked first."""
    out = []
    for number, line in enumerate(prose(text).split("\n"), 1):
        for phrase in allowed:
            line = line.replace(phrase, " " * len(phrase))
        out += [(number, m.group(0), line.strip()) for m in MEASURED.finditer(line)]
    return out


def checked_pages():
    """README.md and every page that quotes a figure file."""
    return [p for p in pages() if p == "README.md" or quoted(read(p))]


@pytest.mark.parametrize("page", checked_pages())
def test_no_page_writes_a_measured_number_by_hand(page):
    found = ["{!r} in line {}: {}".format(number, n, line) for n, number, line in measured(read(page))]
    assert not found, ("{}: measured-looking numbers outside generated blocks (quote them from a figure file, "
                       "tools/figures.py, or remove them):\n".format(page) + "\n".join(found))


def test_every_allowed_phrase_is_still_used():
    texts = [prose(read(page)) for page in checked_pages()]
    unused = [phrase for phrase in ALLOWED if not any(phrase in text for text in texts)]
    assert not unused, "allowed phrases no page uses any more (drop them): {}".format(unused)


def test_a_planted_number_is_caught_and_a_generated_one_is_not(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(read("README.md"))
    assert measured(readme.read_text()) == []
    for planted, number in (("took 12.5 s", "12.5"), ("3,517 decisions", "3,517"), ("in 85% of seeds", "85%"),
                            ("3 of 20 seeds", "3 of 20"), ("about 3x faster", "3x"), ("at x0.78", "x0.78")):
        readme.write_text(read("README.md").replace("\n## Set up", "\nIt {}.\n\n## Set up".format(planted), 1))
        assert [n for _, n, _ in measured(readme.read_text())] == [number], planted
    for kept in ("<!-- figure: demo @seconds .1f -->12.5<!-- /figure -->", "`--seeds 12.5`", "```\n12.5\n```",
                 "<!-- figures: demo demo -->\n3,517 in 85%\n<!-- /figures -->"):
        readme.write_text(read("README.md").replace("\n## Set up", "\n{}\n\n## Set up".format(kept), 1))
        assert measured(readme.read_text()) == [], kept


def test_the_scan_reads_every_page_that_quotes_a_figure():
    checked = checked_pages()
    assert checked[0] == "README.md" and os.path.join("docs", "soq-beacon.md") in checked
    assert os.path.exists(os.path.join(ROOT, checked[-1]))
