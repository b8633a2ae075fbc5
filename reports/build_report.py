#!/usr/bin/env python
"""Build the Scanner study report: reports/scanner-study.html and .pdf.

Steps (one Python process):

1. execute the workbook notebooks with ``papermill.execute_notebook`` (kernel
   ``python3``, working directory ``notebooks/``) into ``.build/report/executed``,
   two at a time; a notebook whose source, ``stagesep_core`` and
   ``requirements.lock`` are unchanged since its last execution is reused from
   ``.build/report/cache`` (outputs are deterministic; ``--no-cache`` forces);
2. merge them into one notebook behind a generated front matter (title, table
   of contents, Table 1 vehicle data): code cells without outputs dropped,
   papermill metadata stripped, cell ids renumbered (papermill gives the
   injected cell a random id), sections numbered, figure and table captions
   renumbered across the whole document; an appendix lists the parameters;
3. export HTML with ``reports/templates/stagesep_html`` (extends ``lab``, code
   hidden, MathJax 3 ``tex-svg-full.js`` inlined: renders math offline);
4. export PDF with ``reports/templates/stagesep_latex`` (a4paper, xelatex, PNG
   figures, Markdown tables).

Reproducible: ``SOURCE_DATE_EPOCH`` (default: the HEAD commit time) and
``FORCE_SOURCE_DATE=1`` are set for xelatex; no timestamps, paths or random
ids reach the outputs.  Usage::

    python reports/build_report.py [--out reports] [--mathjax PATH] [--jobs N]
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import datetime as _dt
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK_DIR = ROOT / "notebooks"
TEMPLATE_DIR = ROOT / "reports" / "templates"
BUILD_DIR = ROOT / ".build" / "report"
DEFAULT_MATHJAX = ROOT / ".build" / "npm" / "node_modules" / "mathjax" / "es5" / "tex-svg-full.js"
REPORT_NAME = "scanner-study"
KERNEL = "python3"

#: The notebooks of the study, in report order.
NOTEBOOKS = [
    "01_phase1_forces.ipynb",
    "02_phase2_hinging.ipynb",
    "03_sensitivity_spacing_spin.ipynb",
    "04_paper_vs_physics.ipynb",
]

#: Parameters passed to every notebook for the report (the notebook defaults
#: are the Scanner study; only batch-safety is forced here).
REPORT_PARAMETERS = {"interactive": False}

TITLE = "Stage-separation dynamics of the Scanner rocket"
SUBTITLE = ("An analysis workbook after D. R. Longren, \u201cStage Separation Dynamics of "
            "Spin-Stabilized Rockets\u201d: the paper\u2019s equations as printed, an exact "
            "two-body model, and a corrected reduced model")
AUTHOR = "stagesep workbook"

HTML_ONLY = "report-html-only"


# ---------------------------------------------------------------------------
# sources and reproducibility
# ---------------------------------------------------------------------------
def source_files() -> list[Path]:
    """Every file whose change should rebuild the report (also used by tests)."""
    files = [NOTEBOOK_DIR / n for n in NOTEBOOKS]
    files += sorted((ROOT / "stagesep_core").glob("*.py"))
    files += [Path(__file__).resolve()]
    files += sorted(p for p in TEMPLATE_DIR.rglob("*") if p.is_file())
    return files


def source_date_epoch() -> int:
    """SOURCE_DATE_EPOCH from the environment, else the HEAD commit time."""
    env = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if env:
        return int(env)
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "log", "-1", "--format=%ct"],
                             capture_output=True, text=True, check=True).stdout.strip()
        return int(out)
    except (OSError, subprocess.CalledProcessError, ValueError):
        return 0


def git_commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=10", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _log(msg: str) -> None:
    print(f"[report] {msg}", flush=True)


# ---------------------------------------------------------------------------
# 1. execute
# ---------------------------------------------------------------------------
def _cache_key(name: str, params: dict) -> str:
    """Hash of everything an executed notebook depends on (its outputs are deterministic)."""
    h = hashlib.sha256()
    files = [NOTEBOOK_DIR / name, ROOT / "requirements.lock"]
    files += sorted((ROOT / "stagesep_core").glob("*.py"))
    for f in files:
        h.update(f.name.encode() + b"\0" + (f.read_bytes() if f.exists() else b"") + b"\0")
    h.update(json.dumps([KERNEL, params, sys.version], sort_keys=True).encode())
    return h.hexdigest()[:20]


def execute_all(jobs: int, use_cache: bool = True) -> list:
    import papermill as pm
    import nbformat

    exe_dir = BUILD_DIR / "executed"
    cache_dir = BUILD_DIR / "cache"
    exe_dir.mkdir(parents=True, exist_ok=True)
    cache_dir.mkdir(parents=True, exist_ok=True)

    def run(name: str):
        t0 = time.perf_counter()
        src = NOTEBOOK_DIR / name
        dst = exe_dir / name
        nb = nbformat.read(src, as_version=4)
        params = {k: v for k, v in REPORT_PARAMETERS.items() if _declares(nb, k)}
        cached = cache_dir / f"{Path(name).stem}-{_cache_key(name, params)}.ipynb"
        if use_cache and cached.is_file():
            shutil.copyfile(cached, dst)
            _log(f"reused {name} (notebook, core and environment unchanged)")
            return nbformat.read(dst, as_version=4)
        for old in cache_dir.glob(f"{Path(name).stem}-*.ipynb"):
            old.unlink()
        # The kernel runs in notebooks/ (as under nbval). Not papermill's ``cwd=``: that
        # chdir()s the whole process, which is unsafe with notebooks run in threads.
        pm.execute_notebook(str(src), str(dst), parameters=params, kernel_name=KERNEL,
                            progress_bar=False, log_output=False,
                            request_save_on_cell_execute=False,
                            resources={"metadata": {"path": str(NOTEBOOK_DIR)}})
        _log(f"executed {name} in {time.perf_counter() - t0:.1f} s")
        shutil.copyfile(dst, cached)
        return nbformat.read(dst, as_version=4)

    if jobs > 1:
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            return list(pool.map(run, NOTEBOOKS))
    return [run(n) for n in NOTEBOOKS]


def _declares(nb, name: str) -> bool:
    for cell in nb.cells:
        if cell.cell_type == "code" and "parameters" in cell.metadata.get("tags", []):
            return re.search(rf"^\s*{re.escape(name)}\s*[:=]", cell.source, re.M) is not None
    return False


# ---------------------------------------------------------------------------
# 2. merge
# ---------------------------------------------------------------------------
_HEADING = re.compile(r"^(#{1,2})\s+(.*?)\s*$", re.M)
_CAPTION = re.compile(r"\*\*(Figure|Table) \d+\.\*\*")


def _anchor(text: str) -> str:
    """The id nbconvert's HTML exporter gives a Markdown heading."""
    from nbconvert.filters.strings import _convert_header_id

    return _convert_header_id(text)


def _parameters_of(nb) -> list[tuple[str, str, str, str]]:
    """(name, type, default, help) of the notebook's parameters cell."""
    from papermill.translators import PythonTranslator

    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    return [(p.name, p.inferred_type_name, p.default, p.help)
            for p in PythonTranslator.inspect(cell)]


def _md(source: str, tags: list[str] | None = None):
    import nbformat

    cell = nbformat.v4.new_markdown_cell(source)
    if tags:
        cell.metadata["tags"] = tags
    return cell


def _clean_outputs(cell, where: str) -> list:
    keep = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream" and out.get("name") == "stderr":
            text = out.get("text", "").strip()
            if text:
                _log(f"WARNING stderr output dropped from {where}: {text[:300]}")
            continue
        if out.get("output_type") == "error":
            raise RuntimeError(f"error output in {where}: {out.get('ename')}: {out.get('evalue')}")
        out = copy.deepcopy(out)
        if "execution_count" in out:
            out["execution_count"] = None
        md = out.get("metadata")
        if md is not None:
            out["metadata"] = {k: v for k, v in md.items() if k in ("image/png",)}
        keep.append(out)
    return keep


def merge(executed: list, *, epoch: int, commit: str):
    """One notebook: front matter + sections + appendix, deterministic."""
    import nbformat

    from stagesep_core import scanner
    from stagesep_core import plots

    date = _dt.datetime.fromtimestamp(epoch, tz=_dt.timezone.utc).strftime("%Y-%m-%d")
    body = []
    sec = 1  # section 1 is the vehicle data
    toc = [(f"1", "The Scanner vehicle", 1)]
    table1 = plots.vehicle_table(scanner(1), number=0)  # renumbered below
    front_vehicle = _md(
        "# 1 The Scanner vehicle\n\n"
        "All sections study the Scanner configuration of the paper's illustrative example. "
        "Its data (the paper's Table 1, with the OCR's garbled labels corrected) are below; "
        "the initial pitch and yaw rates lie on the circle of Eq. (63), and the paper's three "
        "cases are the points $(q_0, r_0) = (0, 0.078)$, $(-0.0495, 0.0285)$ and "
        "$(0, -0.021)$ rad/s. The paper does not say where the rails end, so the travel of "
        "the shoes until the front shoes come free is an explicit parameter; the rear shoes "
        "come free one shoe spacing later.\n\n" + table1)

    for k, nb in enumerate(executed):
        name = NOTEBOOKS[k]
        sub = 0
        for cell in nb.cells:
            tags = cell.metadata.get("tags", [])
            if cell.cell_type == "markdown":
                src = cell.source

                def number(m):
                    nonlocal sec, sub
                    level, text = len(m.group(1)), m.group(2)
                    if level == 1:
                        sec += 1
                        sub = 0
                        num = f"{sec}"
                    else:
                        sub += 1
                        num = f"{sec}.{sub}"
                    toc.append((num, text, level))
                    return f"{m.group(1)} {num} {text}"

                src = _HEADING.sub(number, src)
                body.append(_md(src))
            elif cell.cell_type == "code":
                if "injected-parameters" in tags or "parameters" in tags:
                    continue
                outs = _clean_outputs(cell, f"{name}")
                if not outs:
                    continue
                new = nbformat.v4.new_code_cell(cell.source)
                new.outputs = outs
                body.append(new)

    # appendix: parameters and build
    sec += 1
    app = [f"# {sec} Appendix: parameters and build\n",
           "Each section is one notebook of `notebooks/`, executed with papermill with the "
           "defaults of its `parameters` cell (listed here; `interactive` is forced to False). "
           "Rerun a section with other values, e.g. "
           "`papermill -k python3 -p case 2 notebooks/02_phase2_hinging.ipynb out.ipynb`.\n"]
    toc.append((f"{sec}", "Appendix: parameters and build", 1))
    for k, nb in enumerate(executed):
        rows = [(f"`{n}`", t, f"`{d}`", h) for n, t, d, h in _parameters_of(nb)]
        app.append(plots.table_markdown(["parameter", "type", "default", "meaning"], rows,
                                        f"Parameters of `{NOTEBOOKS[k]}`.", align="llll",
                                        number=0))
    app.append(f"Built from commit `{commit}` of {date} (the date is the commit's); "
               "numbers and figures are reproducible byte for byte from the same commit.\n")
    appendix = _md("\n".join(app))

    title_html = _md(
        f'<div class="report-title"><h1 class="report-title">{TITLE}</h1>\n'
        f'<p class="report-subtitle">{SUBTITLE}</p>\n'
        f'<p class="report-meta">{AUTHOR} &middot; commit <code>{commit}</code> &middot; {date}</p></div>',
        [HTML_ONLY])
    toc_lines = ["**Contents**\n"]
    for num, text, level in toc:
        indent = "    " if level == 2 else ""
        toc_lines.append(f"{indent}- [{num} {text}](#{_anchor(f'{num} {text}')})")
    toc_cell = _md("\n".join(toc_lines) + "\n", [HTML_ONLY])

    cells = [title_html, toc_cell, front_vehicle] + body + [appendix]

    # renumber captions across the document, in order
    counters = {"Figure": 0, "Table": 0}

    def renum(m):
        counters[m.group(1)] += 1
        return f"**{m.group(1)} {counters[m.group(1)]}.**"

    for cell in cells:
        if cell.cell_type == "markdown":
            cell.source = _CAPTION.sub(renum, cell.source)
        else:
            for out in cell.outputs:
                data = out.get("data", {})
                if "text/markdown" in data:
                    data["text/markdown"] = _CAPTION.sub(renum, data["text/markdown"])

    for i, cell in enumerate(cells):
        cell.id = f"cell-{i:04d}"
        if cell.cell_type == "code":
            cell.execution_count = None
        cell.metadata = {"tags": cell.metadata["tags"]} if cell.metadata.get("tags") else {}

    merged = nbformat.v4.new_notebook()
    merged.cells = cells
    merged.metadata = {
        "kernelspec": {"name": KERNEL, "display_name": "Python 3 (ipykernel)",
                       "language": "python"},
        "language_info": {"name": "python"},
        "title": TITLE,
        "authors": [{"name": AUTHOR}],
        "date": date,
        "stagesep": {"commit": commit},
    }
    return merged, counters


# ---------------------------------------------------------------------------
# 3./4. export
# ---------------------------------------------------------------------------
def export_html(nb, mathjax_js: str) -> str:
    from nbconvert import HTMLExporter

    exp = HTMLExporter(template_name="stagesep_html", extra_template_basedirs=[str(TEMPLATE_DIR)])
    exp.exclude_input = True
    exp.exclude_input_prompt = True
    exp.exclude_output_prompt = True
    exp.embed_images = True
    exp.anchor_link_text = ""
    body, _ = exp.from_notebook_node(nb, resources={"mathjax_inline": mathjax_js,
                                                     "metadata": {"name": REPORT_NAME}})
    if re.search(r"""<(script|link)[^>]+(src|href)=["']?(https?:)?//""", body):
        raise RuntimeError("HTML report references a network resource")
    return body


def export_pdf(nb) -> bytes:
    from nbconvert import PDFExporter
    from nbconvert.preprocessors import TagRemovePreprocessor

    nb = copy.deepcopy(nb)
    nb, _ = TagRemovePreprocessor(remove_cell_tags={HTML_ONLY}, enabled=True).preprocess(nb, {})
    exp = PDFExporter(template_name="stagesep_latex", extra_template_basedirs=[str(TEMPLATE_DIR)])
    exp.exclude_input = True
    exp.exclude_input_prompt = True
    exp.exclude_output_prompt = True
    exp.latex_command = ["xelatex", "-interaction=nonstopmode", "-halt-on-error", "{filename}"]
    exp.verbose = False
    exp.latex_count = 2  # contents page numbers settle after two passes
    pdf, _ = exp.from_notebook_node(nb, resources={"metadata": {"name": REPORT_NAME},
                                                   "subtitle": SUBTITLE})
    return pdf


def _write_atomic(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "reports", help="output folder")
    ap.add_argument("--mathjax", type=Path, default=DEFAULT_MATHJAX,
                    help="MathJax 3 es5/tex-svg-full.js to inline")
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("REPORT_JOBS", "2")),
                    help="notebooks executed at the same time (default 2)")
    ap.add_argument("--no-pdf", action="store_true", help="HTML only")
    ap.add_argument("--no-cache", action="store_true",
                    help="execute every notebook even if its cached execution is current")
    ap.add_argument("--reuse-executed", action="store_true",
                    help="skip execution: merge and export the notebooks executed by the last "
                         "build (.build/report/executed), with its commit and date")
    args = ap.parse_args(argv)
    args.out = args.out.resolve()
    args.mathjax = args.mathjax.resolve()

    if not args.mathjax.is_file():
        print(f"error: MathJax not found at {args.mathjax}; run `make report` (it installs "
              "npm package mathjax@3.2.2 into .build/npm) or pass --mathjax", file=sys.stderr)
        return 2
    if not args.no_pdf:
        missing = [t for t in ("xelatex", "pandoc") if shutil.which(t) is None]
        if missing:
            print(f"error: {', '.join(missing)} not on PATH. Install (Debian/Ubuntu, as root): "
                  "apt-get install -y --no-install-recommends pandoc texlive-xetex "
                  "texlive-fonts-recommended texlive-plain-generic poppler-utils",
                  file=sys.stderr)
            return 2

    info_path = BUILD_DIR / "build-info.json"
    t0 = time.perf_counter()
    if args.reuse_executed:
        import nbformat

        info = json.loads(info_path.read_text())
        epoch, commit = int(info["epoch"]), info["commit"]
        executed = [nbformat.read(BUILD_DIR / "executed" / n, as_version=4) for n in NOTEBOOKS]
    else:
        epoch, commit = source_date_epoch(), git_commit()
        executed = execute_all(args.jobs, use_cache=not args.no_cache)
        info_path.write_text(json.dumps({"epoch": epoch, "commit": commit}) + "\n")
    os.environ["SOURCE_DATE_EPOCH"] = str(epoch)
    os.environ["FORCE_SOURCE_DATE"] = "1"
    t1 = time.perf_counter()
    merged, counts = merge(executed, epoch=epoch, commit=commit)
    import nbformat

    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    if not args.reuse_executed:
        nbformat.write(merged, BUILD_DIR / f"{REPORT_NAME}.ipynb")
    html = export_html(merged, args.mathjax.read_text(encoding="utf-8"))
    out_html = args.out / f"{REPORT_NAME}.html"
    _write_atomic(out_html, html.encode("utf-8"))
    t2 = time.perf_counter()
    _log(f"wrote {out_html.relative_to(ROOT) if out_html.is_relative_to(ROOT) else out_html} "
         f"({len(html) / 1e6:.1f} MB, {counts['Figure']} figures, {counts['Table']} tables)")
    if not args.no_pdf:
        pdf = export_pdf(merged)
        out_pdf = args.out / f"{REPORT_NAME}.pdf"
        _write_atomic(out_pdf, pdf)
        _log(f"wrote {out_pdf.relative_to(ROOT) if out_pdf.is_relative_to(ROOT) else out_pdf} "
             f"({len(pdf) / 1e6:.1f} MB)")
    t3 = time.perf_counter()
    _log(f"times: execute {t1 - t0:.1f} s, merge+HTML {t2 - t1:.1f} s, PDF {t3 - t2:.1f} s, "
         f"total {t3 - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
