"""The report's notebook: the executed notebooks merged into one (issue 13 split it from
build_report.py): the summary page, the vehicle chapter, the notebooks' sections numbered
with their figures and tables, the conclusions and the appendix, deterministically.

Used by :mod:`build_report` (``merge``, ``markdown_cell``, ``appendix`` and the report's constants).
"""

from __future__ import annotations

# The third-party and stagesep_core imports are inside the functions that use them, and only
# there: build_report.py imports this module for ``--print-slug``, which the Makefile runs
# with the system Python before the venv exists (standard library only).
import ast
import copy
import datetime as _dt
import re

import summary as _summary
from report_safety import escape_name

KERNEL = "python3"

#: The notebooks of the study, in report order.
NOTEBOOKS = [
    "01_phase1_forces.ipynb",
    "02_phase2_hinging.ipynb",
    "03_sensitivity_spacing_spin.ipynb",
    "04_paper_vs_physics.ipynb",
    "05_dispersions_and_margins.ipynb",
    "06_separation_system.ipynb",          # issue 16: springs, tail-off, recontact
]


TITLE_OF = "Stage-separation dynamics of the {name} rocket"
TITLE = TITLE_OF.format(name="Scanner")
SUBTITLE = ("An analysis workbook after D. R. Longren, \u201cStage Separation Dynamics of "
            "Spin-Stabilized Rockets\u201d: the paper\u2019s equations as printed, an exact "
            "two-body model, and a corrected reduced model")
AUTHOR = "stagesep workbook"

HTML_ONLY = "report-html-only"
#: Cells about a vehicle's separation system (notebook 06): left out of the report of a
#: vehicle that has none (its chapter then says so in one line, not in empty sections).
NEEDS_SEPARATION = "requires-separation-system"
#: Cells about the paper's own Scanner example (its stated results, the Eq. (63) circle, the
#: rail-length fit): left out of any other vehicle's report, headings included.
NEEDS_PAPER = "requires-paper-example"


def log(msg: str) -> None:
    """One line of the build's progress on stdout."""
    print(f"[report] {msg}", flush=True)


# ---------------------------------------------------------------------------
# 2. merge
# ---------------------------------------------------------------------------
_HEADING = re.compile(r"^(#{1,2})\s+(.*?)\s*$", re.M)
_CAPTION = re.compile(r"\*\*(Figure|Table) \d+\.\*\*")
_REF = re.compile(r"\{(fig|tab|sec):([A-Za-z0-9_-]+)\}")
FINDINGS_MIME = "application/vnd.stagesep.findings+json"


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


def markdown_cell(source: str, tags: list[str] | None = None):
    import nbformat

    cell = nbformat.v4.new_markdown_cell(source)
    if tags:
        cell.metadata["tags"] = tags
    return cell


def _clean_outputs(cell, where: str, findings: dict) -> list:
    """Outputs kept for the report; findings outputs go to ``findings`` (section -> its
    JSON data, read into typed records by :func:`load_findings`)."""
    keep = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream" and out.get("name") == "stderr":
            text = out.get("text", "").strip()
            if text:
                log(f"WARNING stderr output dropped from {where}: {text[:300]}")
            continue
        if out.get("output_type") == "error":
            raise RuntimeError(f"error output in {where}: {out.get('ename')}: {out.get('evalue')}")
        data = out.get("data", {})
        if FINDINGS_MIME in data:
            doc = data[FINDINGS_MIME]
            findings[doc["section"]] = doc["data"]
            continue
        out = copy.deepcopy(out)
        if "execution_count" in out:
            out["execution_count"] = None
        md = out.get("metadata")
        if md is not None:
            out["metadata"] = {k: v for k, v in md.items() if k in ("image/png", "stagesep")}
        keep.append(out)
    return keep


def _sections(executed: list, sec: int, toc: list, findings: dict,
              has_separation: bool = True, is_paper: bool = True) -> tuple[list, dict, int]:
    """The notebooks' cells, headings numbered from ``sec + 1``; ``{NN: section number}``."""
    import nbformat

    body, secmap = [], {}
    for k, nb in enumerate(executed):
        name = NOTEBOOKS[k]
        sub = 0
        for cell in nb.cells:
            tags = cell.metadata.get("tags", [])
            if (NEEDS_SEPARATION in tags and not has_separation
                    or NEEDS_PAPER in tags and not is_paper):
                continue
            if cell.cell_type == "markdown":

                def number(m):
                    nonlocal sec, sub
                    level, text = len(m.group(1)), m.group(2)
                    if level == 1:
                        sec, sub = sec + 1, 0
                        secmap[name[:2]] = sec
                        num = f"{sec}"
                    else:
                        sub += 1
                        num = f"{sec}.{sub}"
                    toc.append((num, text, level))
                    return f"{m.group(1)} {num} {text}"

                # a JupyterLab-only section (tagged in its notebook) is left out of print
                body.append(markdown_cell(_HEADING.sub(number, cell.source),
                                [HTML_ONLY] if HTML_ONLY in tags else None))
            elif cell.cell_type == "code":
                if "injected-parameters" in tags or "parameters" in tags:
                    continue
                outs = _clean_outputs(cell, name, findings)
                if outs:
                    new = nbformat.v4.new_code_cell(cell.source)
                    new.outputs = outs
                    body.append(new)
    return body, secmap, sec


def _number_and_resolve(cells: list, secmap: dict) -> dict:
    """Renumber captions in order, then replace ``{fig:x}``/``{tab:x}``/``{sec:NN}``."""
    counters = {"Figure": 0, "Table": 0}
    labels = {}

    def renum(m):
        counters[m.group(1)] += 1
        return f"**{m.group(1)} {counters[m.group(1)]}.**"

    for cell in cells:
        if cell.cell_type == "markdown":
            cell.source = _CAPTION.sub(renum, cell.source)
        if cell.cell_type != "code":
            continue
        for out in cell.outputs:
            data = out.get("data", {})
            if "text/markdown" in data and _CAPTION.search(data["text/markdown"]):
                data["text/markdown"] = _CAPTION.sub(renum, data["text/markdown"])
                label = out.get("metadata", {}).get("stagesep", {}).get("label")
                if label:
                    kind = "Figure" if label.startswith("fig:") else "Table"
                    labels[label] = str(counters[kind])
            out.get("metadata", {}).pop("stagesep", None)
    labels.update({f"sec:{k}": str(v) for k, v in secmap.items()})

    def ref(m):
        key = f"{m.group(1)}:{m.group(2)}"
        if key not in labels:
            raise RuntimeError(f"reference {{{key}}} to no figure, table or section of the report")
        return labels[key]

    for cell in cells:
        if cell.cell_type == "markdown":
            cell.source = _REF.sub(ref, cell.source)
        elif cell.cell_type == "code":
            for out in cell.outputs:
                data = out.get("data", {})
                if "text/markdown" in data:
                    data["text/markdown"] = _REF.sub(ref, data["text/markdown"])
    return counters


def _front(study, title: str, commit: str, date: str, findings: dict) -> list:
    """Title (HTML), summary page, vehicle section."""
    from stagesep_core import plots
    from stagesep_core.inputs.textsafe import html_text

    b = study.base
    travel = study.fmt(b.guide.phase1_travel, "length", ".3g")
    how = ("`make report REQUIREMENTS=FILE.toml`" if study.is_scanner else
           f"`make report VEHICLE={study.source} REQUIREMENTS=FILE.toml`")
    summary = markdown_cell("# Summary\n\n" + _summary.summary_markdown(findings, study.name,
                                                               f"phase-1 travel {travel}",
                                                               requirements_how=how))
    title_html = markdown_cell(
        f'<div class="report-title"><h1 class="report-title">{html_text(title)}</h1>\n'
        f'<p class="report-subtitle">{SUBTITLE}</p>\n'
        f'<p class="report-meta">{AUTHOR} &middot; commit <code>{commit}</code> &middot; {date}</p></div>',
        [HTML_ONLY])
    if study.is_scanner:
        intro = ("All sections study the Scanner configuration of the paper's illustrative "
                 "example. Its data (the paper's Table 1, with the OCR's garbled labels corrected) "
                 "are in Table {tab:vehicle}; the initial pitch and yaw rates lie on the circle of "
                 "Eq. (63), and the paper's three cases are the points $(q_0, r_0) = (0, 0.078)$, "
                 "$(-0.0495, 0.0285)$ and $(0, -0.021)$ rad/s. The paper does not say where the "
                 "rails end, so the travel of the shoes until the front shoes come free is an "
                 "explicit parameter; the rear shoes come free one shoe spacing later.")
        caption = ("Scanner vehicle data (Table 1 of the paper, labels corrected), and the one "
                   "datum the paper does not give, the rail travel.")
    else:
        intro = (f"All sections study {study.name}, read from the vehicle file "
                 f"`{study.source}` (Table {{tab:vehicle}}, in {study.units} units as the file). "
                 "The parts about the paper's own Scanner example (its stated results, the "
                 "Eq. (63) circle of initial rates, the fit of the rail length to the paper's "
                 "numbers) are left out: the paper gives them for Scanner only.")
        caption = f"{study.name}: vehicle data from `{study.source}`."
    table = plots.vehicle_table(b, caption, number=0, units=study.units,
                                scanner_rows=study.is_scanner)
    front = markdown_cell(f"# 1 The {study.name} vehicle\n\n{intro}\n\n" + table)
    front.metadata["stagesep_label"] = "tab:vehicle"
    return [title_html, summary], front


def _used_values(nb) -> dict:
    """Parameter -> value papermill injected into the executed notebook (its
    ``injected-parameters`` cell), as source text."""
    used = {}
    for c in nb.cells:
        if "injected-parameters" in c.metadata.get("tags", []):
            for node in ast.parse(c.source).body:
                if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
                    used[node.targets[0].id] = ast.get_source_segment(c.source, node.value)
    return used


#: Override parameter -> (part of the vehicle, attribute, quantity): what None resolves to.
_OVERRIDE_OF = {"spin": ("conditions", "spin", "spin"), "mu": ("conditions", "mu", "ratio"),
                "q0": ("conditions", "q0", "spin"), "r0": ("conditions", "r0", "spin"),
                "shoe_spacing": ("guide", "shoe_spacing", "length"),
                "phase1_travel": ("guide", "phase1_travel", "length")}


def shown_value(name: str, text: str, study) -> str:
    """A parameter value as the appendix shows it: the value given (a path relative to the
    project), and for None what it resolved to in this study (never a bare ``None`` where
    the study used a value)."""
    from stagesep_core.studies.workbook.study import requirements_path, shown_path

    if name in ("vehicle", "requirements") and text not in ("None", ""):
        return f"`{shown_path(ast.literal_eval(text))}`"
    if text != "None":
        return f"`{text}`"
    if name == "vehicle":
        return f"`None` ({study.name})"       # short: a wide column wraps every other one
    if name == "units":
        return f"`None` ({study.units})"
    if name == "requirements":
        found = requirements_path(study)
        return f"`None` ({found.name})" if found else "`None` (none: no verdict)"
    if name in _OVERRIDE_OF:
        part, attribute, quantity = _OVERRIDE_OF[name]
        values = {getattr(getattr(v, part), attribute) for v in study.cases.values()}
        if len(values) > 1:
            return "`None` (each case's own)"
        value = values.pop()
        shown = (format(value, ".4g") if quantity == "ratio"
                 else study.fmt(value, quantity, ".4g"))
        return f"`None` ({shown})"
    return "`None`"


def _rerun_example(study) -> str:
    """A rerun command that works for the study's vehicle."""
    head = ".venv/bin/python reports/run_notebook.py notebooks/02_phase2_hinging.ipynb out.ipynb"
    if study.is_scanner:
        return f"`{head} -p cases [2] -p spin 25`"
    spin = 0.9 * study.base.conditions.spin
    return f"`{head} -p vehicle {study.source} -p spin {spin:.3g}`"


def appendix(executed, sec: int, commit: str, date: str, study) -> str:
    from stagesep_core import plots

    app = [f"# {sec} Appendix: parameters and build\n",
           "Each section is one notebook of `notebooks/`, executed with papermill; the tables "
           "list every parameter of its `parameters` cell with the value this build used "
           "(the cell's default unless the build gave it) and `interactive` forced to False. "
           "A parameter a notebook does not declare, a wrong type or a bad value stops the run "
           "with one line naming it. Rerun a section with other values, e.g.\n\n"
           f"{_rerun_example(study)}\n\n"
           "or build the whole study of another vehicle with "
           + ("`make report VEHICLE=examples/kestrel.toml`" if study.is_scanner else
              "`make report VEHICLE=FILE.toml` (`make report`: the paper's Scanner)")
           + " (and its limits with `REQUIREMENTS=FILE.toml`).\n"]
    for k, nb in enumerate(executed):
        used = _used_values(nb)
        rows = [(f"`{n}`", t, shown_value(n, used.get(n, d), study), _escape_angles(h))
                for n, t, d, h in _parameters_of(nb)]
        app.append(plots.table_markdown(["parameter", "type", "value used", "meaning"], rows,
                                        f"Parameters of `{NOTEBOOKS[k]}`.", align="llll",
                                        number=0))
    app.append(f"Built from commit `{commit}` of {date} (the date is the commit's); "
               "numbers and figures are reproducible byte for byte from the same commit.\n")
    return "\n".join(app)


def _escape_angles(text: str) -> str:
    """``<vehicle>`` shown as text, not swallowed as an HTML tag (HTML and PDF)."""
    return text.replace("<", "&lt;").replace(">", "&gt;")


def merge(executed: list, *, epoch: int, commit: str, study, vehicle_arg: str = ""):
    """One notebook: summary + vehicle + sections + conclusions + appendix, deterministic."""
    import nbformat

    date = _dt.datetime.fromtimestamp(epoch, tz=_dt.timezone.utc).strftime("%Y-%m-%d")
    title = TITLE_OF.format(name=study.name)
    toc, findings = [("1", f"The {study.name} vehicle", 1)], {}
    body, secmap, sec = _sections(executed, 1, toc, findings,
                                  has_separation=study.base.has_separation_system,
                                  is_paper=study.is_paper)
    from stagesep_core.studies.workbook.findings import load as load_findings

    findings = load_findings(findings)     # typed: a missing or misspelled finding fails here
    head, front = _front(study, title, commit, date, findings)
    sec += 1
    conclusions = markdown_cell(f"# {sec} Conclusions\n\n"
                      + _summary.conclusions_markdown(findings, study.name))
    toc.append((f"{sec}", "Conclusions", 1))
    sec += 1
    appendix_cell = markdown_cell(appendix(executed, sec, commit, date, study))
    toc.append((f"{sec}", "Appendix: parameters and build", 1))
    toc_lines = ["**Contents**\n"]
    for num, text, level in toc:
        indent = "    " if level == 2 else ""
        toc_lines.append(f"{indent}- [{num} {text}](#{_anchor(f'{num} {text}')})")
    toc_cell = markdown_cell("\n".join(toc_lines) + "\n", [HTML_ONLY])
    # the vehicle table is the first table: label it so the text can refer to it
    front.source = front.source.replace("{tab:vehicle}", "1")
    cells = head + [toc_cell, front] + body + [conclusions, appendix_cell]
    escape_name(cells[1:], study.name)          # cells[0], the HTML title: escaped in _front
    counts = _number_and_resolve(cells, secmap)
    for i, cell in enumerate(cells):
        cell.id = f"cell-{i:04d}"
        if cell.cell_type == "code":
            cell.execution_count = None
        keep = {"tags": cell.metadata["tags"]} if cell.metadata.get("tags") else {}
        if "raw_mimetype" in cell.metadata:
            keep["raw_mimetype"] = cell.metadata["raw_mimetype"]
        cell.metadata = keep
    merged = nbformat.v4.new_notebook()
    merged.cells = cells
    merged.metadata = {
        "kernelspec": {"name": KERNEL, "display_name": "Python 3 (ipykernel)",
                       "language": "python"},
        "language_info": {"name": "python"},
        "title": title,
        "authors": [{"name": AUTHOR}],
        "date": date,
        "stagesep": {"commit": commit,
                     "subject": f"stage separation of the {study.name} vehicle ({study.source})"},
    }
    return merged, counts
