"""The reports read as written for their vehicle and lay out for print (issue 17, items 4-5).

* Kestrel's built HTML (outside the appendix, which lists parameter names and values as
  they are) has no raw keys, no Scanner wording outside the sentences about the paper's
  example, no "None"/"nan", no doubled names, no "1.30 to 1.30" ranges and none of the
  headings of the paper's Scanner-only parts.
* Both PDFs: title/author/subject metadata; every page at least half full except the one
  before a chapter (a numbered top-level section) and the last; each figure or table
  within :data:`MAX_FLOAT_PAGES` pages of its first mention; no word (of an equation, a
  table, a line) in a side margin; no glyph missing from the fonts; no "below"/"above"
  pointing at a figure.

Builds the reports with ``reports/build_report.py`` when they are missing (executed
notebooks come from the build cache when unchanged).
"""

from __future__ import annotations

import html as _html
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
REPORTS = {"scanner": [], "kestrel": ["--vehicle", "examples/kestrel.toml"]}
#: Most pages from a figure's or table's first mention to the float itself (issue 17: "no
#: more than one page of text between"): on the page of its mention, the next, or the one
#: after.  Most floats of the three example reports sit within one page; the float-dense
#: sections (a page of figures to half a page of text) place one or two floats two pages on.
MAX_FLOAT_PAGES = 2
#: Headings of the parts about the paper's own Scanner example: not in another vehicle's report.
PAPER_ONLY_HEADINGS = ("The circle of initial rates", "The paper's stated results",
                       "The rail length that best reproduces the paper")


def _build(name: str) -> Path:
    pdf = ROOT / "reports" / f"{name}-study.pdf"
    proc = subprocess.run([sys.executable, "reports/build_report.py", *REPORTS[name]], cwd=ROOT,
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return pdf


@pytest.fixture(scope="module", params=list(REPORTS))
def pdf(request):
    return _build(request.param)


@pytest.fixture(scope="module")
def kestrel_text():
    _build("kestrel")
    page = (ROOT / "reports" / "kestrel-study.html").read_text(encoding="utf-8")
    page = re.sub(r"<script.*?</script>|<style.*?</style>", "", page, flags=re.S)
    text = _html.unescape(re.sub(r"<[^>]+>", " ", re.sub(r'src="data:[^"]*"', "", page)))
    body = text.split("Appendix: parameters and build")[-2]   # the heading's last use is the section
    return re.sub(r"\s+", " ", body)


def _context(text: str, m) -> str:
    return text[max(0, m.start() - 100):m.end() + 60]


def test_kestrel_html_reads_as_written_for_it(kestrel_text):
    t = kestrel_text
    problems = []
    for what, pattern in [("raw key", r"\b[a-z0-9]+(?:_[a-z0-9]+){2,}\b"),
                          ("raw key", r"\b(?:upper|lower)_[a-z]+"),
                          ("None", r"\bNone\b"), ("nan", r"\bnan\b"),
                          ("doubled name", r"\b(\w{3,}), \1\b"),
                          ("empty range", r"\b(\d+(?:\.\d+)?) to \1\b")]:
        problems += [f"{what}: ...{_context(t, m)}..." for m in re.finditer(pattern, t)]
    problems += [f"Scanner-only heading: {h}" for h in PAPER_ONLY_HEADINGS
                 if h in t or h.replace("'", "\u2019") in t]
    # Scanner only where the text speaks of the paper's example
    for sentence in re.split(r"(?<=[.!?])\s+(?=[A-Z])", t):
        if "Scanner" in sentence and "paper" not in sentence:
            problems.append(f"Scanner wording: {sentence[:200]}")
    assert not problems, "\n".join(problems[:20])


def _pages(pdf: Path) -> list[str]:
    out = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                         text=True, check=True).stdout
    return out.split("\f")[:-1]


def _fills(pdf: Path) -> list[float]:
    """Per page: how far down the text block (A4, margins of the LaTeX template) the last
    inked row reaches, 0-1 (figures count: it reads the rendered page)."""
    from PIL import Image

    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["pdftoppm", "-gray", "-r", "20", str(pdf), f"{d}/p"], check=True)
        fills = []
        for f in sorted(Path(d).glob("p-*.pgm"), key=lambda f: int(f.stem.split("-")[1])):
            ink = np.asarray(Image.open(f), dtype=float) < 200
            h = ink.shape[0]
            top, bottom = int(h * 2.2 / 29.7), int(h * (1 - 2.4 / 29.7))
            rows = np.flatnonzero(ink[top:bottom].any(axis=1))
            fills.append(0.0 if rows.size == 0 else (rows[-1] + 1) / (bottom - top))
    return fills


#: The text block of the LaTeX template (A4, 2.3 cm side margins), in PDF points.
PAGE_WIDTH_PT, SIDE_MARGIN_PT = 595.28, 2.3 / 2.54 * 72


def _outside_words(pdf: Path, slack: float = 1.0) -> list[tuple[int, str, float]]:
    """(page, word, how far outside in pt) of every word that reaches into a side margin:
    an equation or a table wider than the text block (``pdftotext -bbox``)."""
    out = subprocess.run(["pdftotext", "-bbox", str(pdf), "-"], capture_output=True,
                         text=True, check=True).stdout
    left, right = SIDE_MARGIN_PT - slack, PAGE_WIDTH_PT - SIDE_MARGIN_PT + slack
    found = []
    for k, page in enumerate(out.split("<page ")[1:], start=1):
        for m in re.finditer(r'<word xMin="([\d.]+)" yMin="[\d.]+" xMax="([\d.]+)" '
                             r'yMax="[\d.]+">([^<]*)</word>', page):
            x0, x1 = float(m.group(1)), float(m.group(2))
            if x1 > right or x0 < left:
                found.append((k, _html.unescape(m.group(3)), max(x1 - right, left - x0)))
    return found


def test_pdf_text_inside_the_text_block(pdf):
    """No equation, table or line of text runs into the side margins."""
    found = _outside_words(pdf)
    assert not found, f"{pdf.name}: words outside the text block (page, word, pt):\n" + \
        "\n".join(f"p{k}: {w!r} by {d:.1f} pt" for k, w, d in found[:30])


def test_pdf_metadata(pdf):
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True,
                          check=True).stdout
    name = "Kestrel" if "kestrel" in pdf.name else "Scanner"
    assert re.search(rf"Title:\s+Stage-separation dynamics of the {name} rocket", info), info
    assert re.search(r"Author:\s+stagesep workbook", info), info
    assert re.search(rf"Subject:\s+stage separation of the {name} vehicle", info), info


def test_pdf_layout(pdf):
    pages, fills = _pages(pdf), _fills(pdf)
    assert len(pages) == len(fills)
    problems = []
    chapter = re.compile(r"^\s*\d+ [A-Z][^.]*$")
    # The appendix lists one parameter table per notebook: LaTeX floats it cannot split, so a
    # page there may end early before the next table (a known limit; the body is checked).
    appendix = next((i for i, p in enumerate(pages, start=1)
                     if re.search(r"^\s*\d+ Appendix: parameters and build", p, re.M)), len(pages))
    for i, (fill, nxt) in enumerate(zip(fills[:-1], pages[1:]), start=1):
        first = next((line for line in nxt.splitlines() if line.strip()), "")
        if 1 < i < appendix and fill < 0.5 and not chapter.match(first):
            problems.append(f"page {i} is {100 * fill:.0f} % full (next: {first.strip()[:60]})")
    caption, mention = {}, {}
    for i, page in enumerate(pages, start=1):
        for m in re.finditer(r"(Figure|Table) (\d+)\. ", page):
            caption.setdefault((m.group(1), int(m.group(2))), i)
        for m in re.finditer(r"(Figure|Table)s? ((?:\d+(?:, | and |-))*\d+)(?!\d|\. [A-Z])", page):
            for n in re.findall(r"\d+", m.group(2)):
                mention.setdefault((m.group(1), int(n)), i)
    for key, page in caption.items():
        if key in mention and page - mention[key] > MAX_FLOAT_PAGES:
            problems.append(f"{key[0]} {key[1]}: first mentioned on page {mention[key]}, "
                            f"placed on page {page}")
    text = "\f".join(pages)
    if "\ufffd" in text:
        problems.append("a glyph missing from the fonts (U+FFFD in the text)")
    for m in re.finditer(r"(the (cell|figure|table) (below|above))", text):
        problems.append(f"'{m.group(1)}' in print")
    if "Explore (JupyterLab)" in text:
        problems.append("the JupyterLab-only section is in print")
    assert not problems, f"{pdf.name}:\n" + "\n".join(problems)
