#!/usr/bin/env python
"""Build the study report: reports/<vehicle>-study.html and .pdf (default: Scanner).

``--vehicle FILE`` builds the study of a vehicle TOML file instead of the
paper's Scanner: reports/<slug>-study.{html,pdf}, in the file's units; the slug is
the file stem for a file in examples/, else the stem and a short hash of its path
(:func:`report_slug`; ``--print-slug FILE`` prints it).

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

    python reports/build_report.py [--vehicle FILE] [--units US|SI] [--out reports]
                                   [--mathjax PATH] [--jobs N]
"""

from __future__ import annotations

import copy
import hashlib
import json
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
sys.path.insert(0, str(ROOT / "reports"))
import run_notebook  # noqa: E402
from latex_tables import TABLE_MD, latex_table  # noqa: E402
from report_safety import (read_cached, replace_together, reusable,  # noqa: E402
                           vehicle_identity)
from report_merge import (HTML_ONLY, KERNEL, NOTEBOOKS, SUBTITLE,  # noqa: E402,F401
                          TITLE, markdown_cell, merge)
from report_merge import log as _log  # noqa: E402

#: Parameters passed to every notebook for the report (the notebook defaults
#: are the Scanner study; only batch-safety is forced here).
REPORT_PARAMETERS = {"interactive": False}


# ---------------------------------------------------------------------------
# sources and reproducibility
# ---------------------------------------------------------------------------
def core_files() -> list[Path]:
    """Every file of the package, recursively (not the byte-code and numba caches)."""
    return sorted(p for p in (ROOT / "stagesep_core").rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".nbi", ".nbc"))


def report_code_files() -> list[Path]:
    """The report's own code and templates, and the lock file of the environment."""
    files = sorted((ROOT / "reports").glob("*.py")) + [ROOT / "requirements.lock"]
    return files + sorted(p for p in TEMPLATE_DIR.rglob("*") if p.is_file())


def source_files() -> list[Path]:
    """Every file whose change should rebuild the report (also used by tests)."""
    return [NOTEBOOK_DIR / n for n in NOTEBOOKS] + core_files() + report_code_files()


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


def report_slug(vehicle=None) -> str:
    """The report's name before ``-study``: unique per vehicle file path, deterministic.

    ``scanner`` without a file; the file stem slugged (lower case, runs of other
    characters as one dash: ``examples/Kestrel 2.toml`` -> ``kestrel-2``) for a file
    directly in the repository's ``examples/``; otherwise the stem plus the first 8 hex
    digits of the SHA-256 of its resolved path (relative to the repository when inside
    it, so a clone elsewhere names it alike): ``other/kestrel.toml`` ->
    ``kestrel-3f1c9a0b``, never ``kestrel`` of ``examples/kestrel.toml``.  Standard
    library only: the Makefile calls it (``--print-slug FILE``) before the venv exists.
    """
    if vehicle is None:
        return "scanner"
    path = Path(os.path.abspath(vehicle)).resolve()
    stem = re.sub(r"[^a-z0-9]+", "-", path.stem.lower()).strip("-") or "vehicle"
    # the bare slug only where it is the stem itself: Kestrel.toml, kestrel_2.toml, ___.toml
    # and 日本.toml beside kestrel.toml, kestrel-2.toml, vehicle.toml get a hash (issue 25)
    if (path.parent == ROOT / "examples" and stem != "scanner"     # scanner: the default's
            and stem == path.stem and len(stem) <= MAX_SLUG):
        return stem
    shown = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.as_posix()
    # bounded: a 250-character stem made file names the system refuses
    return f"{stem[:MAX_SLUG].rstrip('-')}-{hashlib.sha256(shown.encode('utf-8')).hexdigest()[:8]}"


#: Longest slug kept from a stem (the report's file names stay far below 255 bytes).
MAX_SLUG = 60


def report_name(vehicle=None) -> str:
    """``scanner-study`` or ``<report_slug(vehicle)>-study``."""
    return f"{report_slug(vehicle)}-study"


def _print_slug(argv) -> int:
    """``build_report.py --print-slug FILE``: print :func:`report_slug` (for the Makefile)."""
    if len(argv) != 1 or not argv[0].strip():
        print(f"error: --print-slug = {' '.join(argv)!r}: needs one vehicle file name",
              file=sys.stderr)
        return 2
    print(report_slug(argv[0]))
    return 0



# ---------------------------------------------------------------------------
# 1. execute
# ---------------------------------------------------------------------------
def _shown_path(f: Path) -> str:
    """A file's path in a cache key: relative to the checkout when inside it."""
    f = Path(f).resolve()
    try:
        return f.relative_to(ROOT).as_posix()
    except ValueError:
        return str(f)


def _located(path) -> Path:
    """A notebook's file parameter as the notebook finds it (study.find_file: the current
    folder, the repository root, notebooks/), so the cache key hashes the file it reads."""
    p = Path(path)
    for base in (Path.cwd(), ROOT, NOTEBOOK_DIR):
        if (base / p).is_file():
            return (base / p).resolve()
    return p.resolve()


def _input_files(name: str, params: dict) -> list[Path]:
    """The vehicle and requirements files notebook ``name`` reads (given, or its defaults)."""
    files = []
    vehicle = _located(params["vehicle"]) if params.get("vehicle") else None
    if vehicle is not None:
        files.append(vehicle)
        # its own dispersions beside it (dispersions.dispersions_beside), read by notebook 05
        files.append(vehicle.with_name(vehicle.stem + "-dispersions.toml"))
    if params.get("requirements"):
        files.append(_located(params["requirements"]))
    elif "requirements" in run_notebook.declared_parameters(NOTEBOOK_DIR / name):
        # declared, not given: the study's default file (study.requirements_path)
        files.append(ROOT / "examples" / "scanner-requirements.toml" if vehicle is None
                     else vehicle.with_name(vehicle.stem + "-requirements.toml"))
    return files


def _cache_key(name: str, params: dict) -> str:
    """Hash of everything an executed notebook depends on (its outputs are deterministic):
    the notebook, every file of the package, the report's code and templates, the lock file,
    the vehicle and requirements files (path and content), the parameters, kernel and Python."""
    h = hashlib.sha256()
    files = [NOTEBOOK_DIR / name] + core_files() + report_code_files() + _input_files(name, params)
    for f in files:
        h.update(_shown_path(f).encode() + b"\0" + (f.read_bytes() if f.is_file() else b"") + b"\0")
    shown = {k: (_shown_path(v) if k in ("vehicle", "requirements") and v else v)
             for k, v in params.items()}
    h.update(json.dumps([KERNEL, shown, sys.version], sort_keys=True, default=str).encode())
    return h.hexdigest()[:20]


def execute_all(jobs: int, params: dict, build_dir: Path, use_cache: bool = True) -> list:
    """Execute (or reuse) every notebook with ``params`` (each gets those it declares;
    a parameter no notebook declares is an error)."""
    import nbformat

    exe_dir, cache_dir = build_dir / "executed", BUILD_DIR / "cache"
    exe_dir.mkdir(parents=True, exist_ok=True)
    cache_dir.mkdir(parents=True, exist_ok=True)
    declared = {n: run_notebook.declared_parameters(NOTEBOOK_DIR / n) for n in NOTEBOOKS}
    for k, v in params.items():
        if not any(k in d for d in declared.values()):
            raise run_notebook.UnknownParameter(f"{k} = {v!r}: no notebook of the study has this "
                                                "parameter")

    def run(name: str):
        t0 = time.perf_counter()
        dst = exe_dir / name
        mine = {k: v for k, v in params.items() if k in declared[name]}
        key = _cache_key(name, mine)
        cached = cache_dir / f"{Path(name).stem}-{key}.ipynb"
        if use_cache and cached.is_file():
            nb = read_cached(cached)
            if nb is not None:
                shutil.copyfile(cached, dst)
                _log(f"reused {name} (notebook, core, vehicle and environment unchanged)")
                return nb
        run_notebook.execute(NOTEBOOK_DIR / name, dst, mine)
        _log(f"executed {name} in {time.perf_counter() - t0:.1f} s")
        _write_atomic(cached, dst.read_bytes())     # never a truncated cache entry
        return nbformat.read(dst, as_version=4)

    if jobs > 1:
        pool = ThreadPoolExecutor(max_workers=jobs)
        try:
            return list(pool.map(run, NOTEBOOKS))
        except BaseException:       # Ctrl-C, SIGTERM: do not wait for the running notebooks
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        finally:
            pool.shutdown(wait=False)
    return [run(n) for n in NOTEBOOKS]

# ---------------------------------------------------------------------------
# 3./4. export
# ---------------------------------------------------------------------------
def export_html(nb, mathjax_js: str, name: str) -> str:
    from nbconvert import HTMLExporter

    exp = HTMLExporter(template_name="stagesep_html", extra_template_basedirs=[str(TEMPLATE_DIR)])
    exp.exclude_input = True
    exp.exclude_input_prompt = True
    exp.exclude_output_prompt = True
    exp.embed_images = True
    exp.anchor_link_text = ""
    body, _ = exp.from_notebook_node(nb, resources={"mathjax_inline": mathjax_js,
                                                     "metadata": {"name": name}})
    if re.search(r"""<(script|link)[^>]+(src|href)=["']?(https?:)?//""", body):
        raise RuntimeError("HTML report references a network resource")
    return body


def _pdf_layout(nb) -> None:
    """PDF only: figures with their captions and tables with theirs as floats; the
    contents after the summary page; waiting floats placed before the conclusions."""
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown" and re.match(r"#\s\d+ Conclusions", cell.source):
            cells.append(markdown_cell("\\stagesepfloatbarrier"))
        if cell.cell_type == "code":
            outs = []
            for out in cell.outputs:
                md = out.get("data", {}).get("text/markdown", "")
                if md.startswith("**Figure") and outs and "image/png" in outs[-1].get("data", {}):
                    outs[-1].setdefault("metadata", {})["stagesep_caption"] = md
                    continue
                if md.startswith("**Table"):
                    out["data"] = {"text/latex": latex_table(md)}
                outs.append(out)
            cell.outputs = outs
        if cell.cell_type == "markdown" and "**Table" in cell.source:
            for part in TABLE_MD.split(cell.source):
                if part.strip():
                    cells.append(markdown_cell(latex_table(part) if TABLE_MD.fullmatch(part) else part))
            continue
        summary = cell.cell_type == "markdown" and cell.source.startswith("# Summary")
        if summary:                      # the summary page in a smaller type, to fit one page
            cells.append(markdown_cell("\\begingroup\\small\\setlength{\\parskip}{0.3em}"))
        cells.append(cell)
        if summary:
            cells.append(markdown_cell("\\endgroup\n\\clearpage\n\\tableofcontents\n\\clearpage"))
    nb.cells = cells


def export_pdf(nb, name: str) -> bytes:
    from nbconvert import PDFExporter
    from nbconvert.preprocessors import TagRemovePreprocessor

    nb = copy.deepcopy(nb)
    nb, _ = TagRemovePreprocessor(remove_cell_tags={HTML_ONLY}, enabled=True).preprocess(nb, {})
    _pdf_layout(nb)
    exp = PDFExporter(template_name="stagesep_latex", extra_template_basedirs=[str(TEMPLATE_DIR)])
    exp.exclude_input = True
    exp.exclude_input_prompt = True
    exp.exclude_output_prompt = True
    exp.latex_command = ["xelatex", "-interaction=nonstopmode", "-halt-on-error", "{filename}"]
    exp.verbose = False
    exp.latex_count = 2  # contents page numbers settle after two passes
    pdf, _ = exp.from_notebook_node(nb, resources={"metadata": {"name": name},
                                                   "subtitle": SUBTITLE})
    return pdf


def _write_atomic(path: Path, data: bytes) -> None:
    replace_together({path: data})


def _check_tools(args) -> str | None:
    if not args.mathjax.is_file():
        return (f"MathJax not found at {args.mathjax}; run `make report` (it installs npm "
                "package mathjax@3.2.2 into .build/npm) or pass --mathjax")
    if not args.no_pdf:
        missing = [t for t in ("xelatex", "pandoc") if shutil.which(t) is None]
        if missing:
            return (f"{', '.join(missing)} not on PATH. Install (Debian/Ubuntu, as root): "
                    "apt-get install -y --no-install-recommends pandoc texlive-xetex "
                    "texlive-fonts-recommended texlive-plain-generic poppler-utils")
    return None


def _output_problem(args, name: str, params: dict) -> str:
    """Why the report cannot be written to ``--out`` ('' if it can), before any work: a
    file where the folder should be, a folder that cannot be made or written, an output
    that is not a regular file (a rename would destroy it) or that is one of the inputs."""
    from stagesep_core.atomicio import beside_inputs, check_distinct, check_output_path
    from stagesep_core.inputs.parameters import InputError

    out = args.out
    if out.exists() and not out.is_dir():
        return f"--out = '{out}': is not a folder; give the folder the report is written to"
    existing = next(p for p in (out, *out.parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        return f"--out = '{out}': folder '{existing}' is not writable"
    outputs = {f"--out {name}.{ext}": out / f"{name}.{ext}" for ext in ("html", "pdf")}
    try:
        for flag, path in outputs.items():
            if path.exists():
                check_output_path(path, flag)
        check_distinct(outputs, {"--vehicle": params.get("vehicle"),
                                 "--requirements": params.get("requirements"),
                                 **beside_inputs(params.get("vehicle"))})
    except InputError as exc:
        return str(exc)
    return ""


def _parse(argv):
    ap = run_notebook.OneLineParser(description=__doc__.split("\n\n")[0])   # one-line errors
    ap.add_argument("--vehicle", type=str, default=None,
                    help="vehicle TOML file (default: the paper's Scanner)")
    ap.add_argument("--requirements", type=Path, default=None, metavar="FILE.toml",
                    help="requirements of the verdict (docs/verdicts.md; default: Scanner's "
                         "examples/scanner-requirements.toml, or STEM-requirements.toml beside "
                         "the vehicle file; none: the summary page says how to give them)")
    ap.add_argument("--units", choices=("US", "SI"), default=None,
                    help="units of tables and labels (default: the vehicle file's; Scanner: US)")
    ap.add_argument("--out", type=Path, default=ROOT / "reports", help="output folder")
    ap.add_argument("--mathjax", type=Path, default=DEFAULT_MATHJAX,
                    help="MathJax 3 es5/tex-svg-full.js to inline")
    ap.add_argument("--jobs", type=int, default=os.environ.get("REPORT_JOBS", "2"),  # type applies
                    help="notebooks executed at the same time (default 2)")
    ap.add_argument("--no-pdf", action="store_true", help="HTML only")
    ap.add_argument("--no-cache", action="store_true",
                    help="execute every notebook even if its cached execution is current")
    ap.add_argument("--reuse-executed", action="store_true",
                    help="skip execution: merge and export the notebooks executed by the last "
                         "build of this vehicle, with its commit and date")
    args = ap.parse_args(argv)
    if not 1 <= args.jobs <= 64:
        ap.error(f"--jobs = {args.jobs}: must be a whole number in [1, 64]")
    if args.vehicle is not None:        # Path("") would be the current folder
        if not args.vehicle.strip():
            print("error: --vehicle = '': must be a file name (got an empty string)",
                  file=sys.stderr)
            sys.exit(2)
        args.vehicle = Path(args.vehicle)
    args.out = args.out.resolve()
    args.mathjax = args.mathjax.resolve()
    return args


def main(argv=None) -> int:
    import nbformat

    from stagesep_core import InputError
    from stagesep_core.studies.study import load_study

    args = _parse(argv)
    name = report_name(args.vehicle)
    build_dir = BUILD_DIR / name
    params = dict(REPORT_PARAMETERS)
    if args.vehicle is not None:
        params["vehicle"] = str(args.vehicle.resolve())
    if args.units:
        params["units"] = args.units
    if args.requirements is not None:
        if not args.requirements.is_file():
            print(f"error: --requirements = '{args.requirements}': file not found",
                  file=sys.stderr)
            return 2
        params["requirements"] = str(args.requirements.resolve())
    try:
        study = load_study(params.get("vehicle"), units=args.units)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    problem = _output_problem(args, name, params)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    # the tools after the inputs: a wrong file name is said even where no toolchain is set up
    problem = _check_tools(args)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    info_path = build_dir / "build-info.json"
    t0 = time.perf_counter()
    identity = vehicle_identity(params.get("vehicle"))
    if args.reuse_executed:
        problem = reusable(info_path, build_dir, identity, NOTEBOOKS)
        if problem:
            print(f"error: --reuse-executed: {problem}; build it first without --reuse-executed",
                  file=sys.stderr)
            return 2
        info = json.loads(info_path.read_text())
        epoch, commit = int(info["epoch"]), info["commit"]
        executed = [nbformat.read(build_dir / "executed" / n, as_version=4) for n in NOTEBOOKS]
    else:
        epoch, commit = source_date_epoch(), git_commit()
        # until this build completes there is no build to reuse (an interrupted one would
        # leave half-executed notebooks under the old build's info)
        info_path.unlink(missing_ok=True)
        try:
            executed = execute_all(args.jobs, params, build_dir, use_cache=not args.no_cache)
        except run_notebook.UnknownParameter as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except Exception as exc:  # noqa: BLE001 - a failing notebook: one line
            if getattr(exc, "ename", None) is None:
                raise
            print(f"error: {run_notebook.error_line(exc)}", file=sys.stderr)
            return 2
        _write_atomic(info_path, (json.dumps({"epoch": epoch, "commit": commit,
                                              "vehicle": identity}) + "\n").encode())
    os.environ["SOURCE_DATE_EPOCH"] = str(epoch)
    os.environ["FORCE_SOURCE_DATE"] = "1"
    t1 = time.perf_counter()
    shown = study.source if args.vehicle is not None else ""
    merged, counts = merge(executed, epoch=epoch, commit=commit, study=study, vehicle_arg=shown)
    if not args.reuse_executed:
        nbformat.write(merged, build_dir / f"{name}.ipynb")
    html = export_html(merged, args.mathjax.read_text(encoding="utf-8"), name)
    out_html, out_pdf = args.out / f"{name}.html", args.out / f"{name}.pdf"
    t2 = time.perf_counter()
    files = {out_html: html.encode("utf-8")}
    if not args.no_pdf:                  # both made before either is replaced
        files[out_pdf] = export_pdf(merged, name)
    try:
        replace_together(files)
    except OSError as exc:                 # a full disk: the old report is kept, both files
        print(f"error: cannot write {exc.filename or args.out}: {exc.strerror or exc}; the "
              "report was not replaced (its HTML and PDF are those of the last complete build)",
              file=sys.stderr)
        return 1
    rel = lambda p: p.relative_to(ROOT) if p.is_relative_to(ROOT) else p  # noqa: E731
    _log(f"wrote {rel(out_html)} ({len(html) / 1e6:.1f} MB, {counts['Figure']} figures, "
         f"{counts['Table']} tables)")
    if not args.no_pdf:
        _log(f"wrote {rel(out_pdf)} ({len(files[out_pdf]) / 1e6:.1f} MB)")
    t3 = time.perf_counter()
    _log(f"times: execute {t1 - t0:.1f} s, merge+HTML {t2 - t1:.1f} s, PDF {t3 - t2:.1f} s, "
         f"total {t3 - t0:.1f} s")
    return 0


def _main_guarded(argv=None) -> int:
    """:func:`main` with Ctrl-C, SIGTERM and SIGHUP as one line (the old report kept)."""
    from stagesep_core.signals import Terminated, exit_code, handled_signals

    try:
        with handled_signals():
            return main(argv)
    except KeyboardInterrupt as exc:
        what = f"terminated ({exc.name})" if isinstance(exc, Terminated) else "interrupted"
        print(f"error: {what}; the report was not replaced (its HTML and PDF are those of "
              "the last complete build)", file=sys.stderr, flush=True)
        sys.stdout.flush()
        # notebooks still executing on the pool's threads would be waited for at exit;
        # their kernels end by themselves when this process is gone (ipykernel's parent poller)
        os._exit(exit_code(exc))


if __name__ == "__main__":
    if sys.argv[1:2] == ["--print-slug"]:   # before any import outside the standard library
        sys.exit(_print_slug(sys.argv[2:]))
    if sys.argv[1:2] == ["--print-slug-encoded"]:     # the Makefile's: the path %-encoded
        from urllib.parse import unquote

        sys.exit(_print_slug([unquote(a) for a in sys.argv[2:]]))
    sys.exit(_main_guarded())
