"""The Scanner study report (reports/scanner-study.html and .pdf).

Uses the report built by ``make report`` if it is newer than every source
(notebooks, stagesep_core, build script, templates); otherwise builds it (about
a minute).  Reads the PDF back with ``pdftotext`` (poppler-utils).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "reports"))
import build_report  # noqa: E402

HTML = ROOT / "reports" / f"{build_report.REPORT_NAME}.html"
PDF = ROOT / "reports" / f"{build_report.REPORT_NAME}.pdf"
APT_HINT = ("install (Debian/Ubuntu, as root): apt-get install -y --no-install-recommends pandoc "
            "texlive-xetex texlive-fonts-recommended texlive-plain-generic poppler-utils")


def _tool(name: str) -> str:
    path = shutil.which(name)
    assert path, f"{name} not on PATH; {APT_HINT}"
    return path


def _fresh() -> bool:
    if not (HTML.is_file() and PDF.is_file()):
        return False
    info = build_report.BUILD_DIR / build_report.REPORT_NAME / "build-info.json"
    if not info.is_file() or json.loads(info.read_text())["commit"] != build_report.git_commit():
        return False  # the report names its commit
    newest = max(p.stat().st_mtime for p in build_report.source_files() if p.exists())
    return min(HTML.stat().st_mtime, PDF.stat().st_mtime) >= newest


@pytest.fixture(scope="module")
def report():
    if not _fresh():
        _tool("xelatex")
        _tool("pandoc")
        assert build_report.DEFAULT_MATHJAX.is_file(), (
            f"MathJax missing at {build_report.DEFAULT_MATHJAX}; run `make mathjax` (npm)")
        proc = subprocess.run([sys.executable, str(ROOT / "reports" / "build_report.py")],
                              cwd=ROOT, capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, f"report build failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    html = HTML.read_text(encoding="utf-8")
    text = subprocess.run([_tool("pdftotext"), "-layout", str(PDF), "-"], capture_output=True,
                          text=True, check=True).stdout
    return html, text


def _section_titles() -> list[str]:
    titles = []
    for name in build_report.NOTEBOOKS:
        nb = nbformat.read(ROOT / "notebooks" / name, as_version=4)
        titles.append(nb.cells[0].source.splitlines()[0].lstrip("# ").strip())
    return titles


def _squash(s: str) -> str:
    return re.sub(r"\s+", " ", s)


def test_pdf_has_title_contents_and_numbered_sections(report):
    _, text = report
    flat = _squash(text)
    assert build_report.TITLE in flat
    assert "Contents" in flat
    assert "1 The Scanner vehicle" in flat
    assert "Summary" in flat and "The question." in flat and "What a designer should do." in flat
    assert re.search(r"\d+ Conclusions", flat)
    for k, title in enumerate(_section_titles(), start=2):
        # each section title appears twice: table of contents and heading
        assert flat.count(f"{k} {title}") >= 2, f"section '{k} {title}' missing from the PDF"
    assert re.search(r"\d+ Appendix: parameters and build", flat)


def test_pdf_is_a4_with_figures_and_tables(report):
    _, text = report
    info = subprocess.run([_tool("pdfinfo"), str(PDF)], capture_output=True, text=True,
                          check=True).stdout
    assert re.search(r"Page size:\s+595\.\d+ x 841\.\d+ pts \(A4\)", info), info
    figs = [int(n) for n in re.findall(r"Figure (\d+)\.", text)]
    tabs = [int(n) for n in re.findall(r"Table (\d+)\.", text)]
    assert figs and figs == list(range(1, len(figs) + 1)), f"figure numbers {figs}"
    assert tabs and tabs == list(range(1, len(tabs) + 1)), f"table numbers {tabs}"
    assert len(figs) >= 15 and len(tabs) >= 10
    # issue 17: one figure, a column per model (side by side on the same scales)
    assert "Fig. 2 drawn for Scanner, a column per model (longren, exact" in _squash(text)


def test_references_resolved_and_boundary_results_flagged(report):
    html, text = report
    flat = _squash(text)
    for ref in re.findall(r"\{(?:fig|tab|sec):[^}]*\}", html + text):
        raise AssertionError(f"unresolved reference {ref} in the report")
    assert "the first figure" not in flat and "the second figure" not in flat
    # Table of the rail-length fit: an edge-of-scan travel is never called a best travel
    i = flat.index("best reproduces the paper (cases 1-3")
    assert "edge of the scan" in flat[i - 400:i + 900]
    # the release-interval row has its verdict (read in reading order: the table's cells
    # wrap, and -layout interleaves wrapped cells of neighbouring columns)
    plain = _squash(subprocess.run([_tool("pdftotext"), str(PDF), "-"], capture_output=True,
                                   text=True, check=True).stdout)
    assert re.search(r"0\.13 ± 0\.005 (?:s )?[0-9.]+ \((yes|no)\)", plain)


def test_code_hidden_and_no_local_paths(report):
    html, text = report
    for needle in ("plots.show(", "import numpy", "simulate(scanner", "NBVAL_CHECK_OUTPUT",
                   "Traceback", "HYGIENE-ALLOW"):
        assert needle not in text, f"{needle!r} in the PDF (code must be hidden)"
        assert needle not in html, f"{needle!r} in the HTML (code must be hidden)"
    for path in (str(ROOT), "/tmp/", str(Path.home())):
        if path not in ("/", ""):
            assert path not in html and path not in text, f"local path {path!r} in the report"


def test_html_self_contained_with_offline_mathjax(report):
    html, _ = report
    assert not re.search(r"""<(script|link|img|iframe)[^>]+(src|href)=["']?(https?:)?//""", html), \
        "the HTML loads something from the network"
    # every script inline (MathJax's own source mentions CDN URLs of optional add-ons it
    # never loads in this configuration; no <script src>, <link href> or <img src> is external)
    assert not re.search(r"<script[^>]*\bsrc=", html), "a <script src=...> in the HTML"
    assert not re.search(r"<link[^>]*\bhref=", html), "a <link href=...> in the HTML"
    assert "window.MathJax" in html and "tex2jax_ignore" in html
    assert len(html) > 2_300_000, "MathJax 3 (tex-svg-full.js, 2.3 MB) is not inlined"
    assert html.count("data:image/png;base64,") >= 15
    ids = re.findall(r'id="cell-id=([^"]+)"', html)
    assert ids and all(re.fullmatch(r"cell-\d{4}", i) for i in ids), "cell ids not renumbered"
    for k, title in enumerate(_section_titles(), start=2):
        assert f"{k} {title}" in html
    assert "Table 1." in html and "$$" in html


def test_export_is_reproducible(tmp_path, report):
    """Merge + export again from the same executed notebooks: byte-identical files.

    (Execution itself is deterministic too: figures and printed numbers have
    fixed formats; `make report` twice from a clean tree gives the same bytes.)"""
    executed = build_report.BUILD_DIR / build_report.REPORT_NAME / "executed"
    if not all((executed / n).is_file() for n in build_report.NOTEBOOKS):
        pytest.skip("executed notebooks not in .build/report (report built elsewhere)")
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, str(ROOT / "reports" / "build_report.py"),
                           "--reuse-executed", "--out", str(tmp_path)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert (tmp_path / HTML.name).read_bytes() == HTML.read_bytes(), "HTML differs between builds"
    assert (tmp_path / PDF.name).read_bytes() == PDF.read_bytes(), "PDF differs between builds"
