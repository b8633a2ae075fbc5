"""The PDF's tables stay inside the text block (issue 17 item 4): a paragraph column of
pandoc's is never narrower than its longest word (``reports/latex_tables.py``)."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "reports"))
import latex_tables as lt  # noqa: E402

#: Table 7 of the Scanner report as the notebook writes it (shortened rows, same shape).
PAPER_TABLE = """| the paper says | unit | paper | longren | exact | corrected |
|:-----------------------------------------------------------|:--|:----|----:|----:|----:|
| peak rotation rates of near 30 deg/sec are attained | deg/s | 30 $\\pm$ 5 | 35 (yes) | 8.38 (no) | 8.38 (no) |
| the rear shoes come free 'in only 0.13 sec' after the front ones | s | 0.13 $\\pm$ 0.005 | 0.133 (yes) | 0.131 (yes) | 0.131 (yes) |
"""


def test_each_column_gets_at_least_its_longest_word():
    least = lt.least_shares(PAPER_TABLE)
    assert len(least) == 6
    shares = [0.6087, 0.0435, 0.0870, 0.0870, 0.0870, 0.0870]     # pandoc's, from the dashes
    assert least[5] > shares[5], "'corrected' does not fit pandoc's share (the old overflow)"
    new = lt.widened(shares, least)
    assert sum(new) == pytest.approx(sum(shares), abs=1e-12)
    assert all(n >= m - 1e-12 for n, m in zip(new, least)), (new, least)
    assert new[0] < shares[0], "the wide text column gives the room"


def test_a_table_whose_words_cannot_fit_keeps_its_shares():
    shares = [0.5, 0.5]
    assert lt.widened(shares, [0.7, 0.6]) == shares      # never wider than the line


def test_math_and_marks_count_as_printed():
    assert lt.visible_text("$\\Delta\\dot x$").strip() == "x"
    assert lt.visible_text("`vehicle`") == "vehicle"


def test_latex_table_rewrites_the_shares(monkeypatch):
    pytest.importorskip("nbconvert")
    import shutil

    if shutil.which("pandoc") is None:
        pytest.skip("pandoc not installed")
    tex = lt.latex_table("**Table 7.** The paper's stated results.\n\n" + PAPER_TABLE)
    shares = [float(s) for s in lt.COLUMN_SHARE.findall(tex)]
    assert len(shares) == 6 and sum(shares) == pytest.approx(1.0, abs=2e-3)
    least = lt.least_shares(PAPER_TABLE)
    assert all(s >= m - 1e-4 for s, m in zip(shares, least)), (shares, least)
    assert tex.startswith("\\begin{table}[htbp]") and "\\begin{tabular}" in tex
