"""Hygiene of the workbook notebooks (notebooks/*.ipynb).

Policy: notebooks are committed with the outputs of their ``# NBVAL_CHECK_OUTPUT``
cells only (golden outputs, with the cell's execution count, compared by ``pytest --nbval-lax notebooks/``; refresh
them with ``make golden``), every other cell without outputs; one ``parameters``
cell of typed, commented defaults; kernel ``python3``; no equations in the
notebooks (the physics lives in ``stagesep_core``).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
NB_DIR = ROOT / "notebooks"
#: Example documents of their own (own HTML, not the study report; their hygiene:
#: tests/test_trajectory_notebook.py): notebook 07 needs the extra stagesep[trajectory].
EXAMPLE_NOTEBOOKS = ("07_staging_in_trajectory.ipynb",)
NOTEBOOKS = sorted(p for p in NB_DIR.glob("[0-9]*.ipynb") if p.name not in EXAMPLE_NOTEBOOKS)
MARK = "# NBVAL_CHECK_OUTPUT"
ALLOW = "# HYGIENE-ALLOW:"

sys.path.insert(0, str(ROOT / "reports"))
import build_report  # noqa: E402

#: Calls that would mean an equation is being written in a notebook.  A cell
#: may use them only if it says why on a ``# HYGIENE-ALLOW: reason`` line.
PHYSICS_CALLS = re.compile(
    r"\b(np|numpy|math)\.(sin|cos|tan|arcsin|arccos|arctan2?|asin|acos|atan2?|hypot|sqrt|exp|"
    r"log|cross|dot|einsum|gradient|trapz|trapezoid|cumsum)\s*\(")
FORBIDDEN = [
    (re.compile(r"^\s*(async\s+)?def\s", re.M), "a function definition (put logic in stagesep_core)"),
    (re.compile(r"^\s*class\s", re.M), "a class definition (put logic in stagesep_core)"),
    (re.compile(r"^\s*(import|from)\s+scipy", re.M), "scipy (integration belongs in stagesep_core)"),
    (re.compile(r"solve_ivp|odeint"), "an ODE solver call (belongs in stagesep_core)"),
    (re.compile(r"^\s*[%!]", re.M), "a magic or shell command (breaks papermill/nbval portability)"),
    (re.compile(r"import\s+matplotlib\.pyplot|from\s+matplotlib\s+import\s+pyplot"),
     "pyplot (use stagesep_core.figures.plots)"),
]
PARAM_LINE = re.compile(r"^(?P<name>[a-z_][a-z0-9_]*)\s*:\s*(?P<type>[A-Za-z_][\w\[\], |]*)\s*=\s*"
                        r"(?P<value>.+?)\s+#\s*(?P<comment>\S.*)$")


def _load(path: Path):
    return nbformat.read(path, as_version=4)


def _code(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def test_notebook_set_matches_report():
    names = [p.name for p in NOTEBOOKS]
    assert names == build_report.NOTEBOOKS, (
        f"notebooks/ holds {names}; the report (reports/build_report.py NOTEBOOKS) merges "
        f"{build_report.NOTEBOOKS}: keep them the same")


@pytest.fixture(params=NOTEBOOKS, ids=lambda p: p.name)
def nb_path(request):
    return request.param


def test_valid_and_kernel(nb_path):
    nb = _load(nb_path)
    nbformat.validate(nb)
    ks = nb.metadata.get("kernelspec", {})
    assert ks.get("name") == "python3", f"{nb_path.name}: kernelspec {ks.get('name')!r}, want python3"
    assert ks.get("language") == "python"
    assert "widgets" not in nb.metadata, f"{nb_path.name}: widget state stored in metadata"
    ids = [c.get("id") for c in nb.cells]
    assert len(set(ids)) == len(ids), f"{nb_path.name}: duplicate cell ids"


def test_one_parameters_cell_typed_and_commented(nb_path):
    nb = _load(nb_path)
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, f"{nb_path.name}: {len(tagged)} cells tagged 'parameters', want 1"
    cell = tagged[0]
    assert cell.cell_type == "code"
    assert _code(nb)[0] is cell, f"{nb_path.name}: the parameters cell must be the first code cell"
    names = []
    for line in cell.source.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = PARAM_LINE.match(line)
        assert m, (f"{nb_path.name}: parameter line {line!r} must read "
                   "'name: type = default  # comment'")
        names.append(m["name"])
    assert names, f"{nb_path.name}: the parameters cell defines nothing"
    assert len(set(names)) == len(names), f"{nb_path.name}: parameter defined twice"
    # papermill must read the same parameters (it skips lines with a second '=')
    from papermill.translators import PythonTranslator

    seen = [(p.name, p.inferred_type_name, p.help) for p in PythonTranslator.inspect(cell)]
    assert [n for n, _, _ in seen] == names, (
        f"{nb_path.name}: papermill reads parameters {[n for n, _, _ in seen]}, expected {names} "
        "(no '=' inside the comment)")
    for name, type_name, help_ in seen:
        assert type_name != "None" and help_, f"{nb_path.name}: parameter {name} lacks type or comment"


def test_outputs_only_in_checked_cells(nb_path):
    nb = _load(nb_path)
    checked = 0
    for i, cell in enumerate(_code(nb)):
        if MARK in cell.source:
            checked += 1
            # nbval treats a cell with execution_count None as unrun and refuses its outputs
            assert cell.execution_count == i + 1, (
                f"{nb_path.name} code cell {i}: golden cell needs execution_count {i + 1}; "
                "run `make golden`")
            assert cell.outputs, (f"{nb_path.name} code cell {i}: NBVAL_CHECK_OUTPUT cell without "
                                  "its golden output; run `make golden`")
            for out in cell.outputs:
                assert out.output_type != "error", f"{nb_path.name} code cell {i}: error stored"
                assert not (out.output_type == "stream" and out.name == "stderr"), (
                    f"{nb_path.name} code cell {i}: stderr stored as golden output")
                assert "image/png" not in out.get("data", {}), (
                    f"{nb_path.name} code cell {i}: figures in a checked cell (nbval skips them; "
                    "keep checked cells to tables)")
        else:
            assert cell.execution_count is None, (
                f"{nb_path.name} code cell {i}: execution_count stored; run `make golden`")
            assert not cell.outputs, (f"{nb_path.name} code cell {i}: outputs stored outside a "
                                      "NBVAL_CHECK_OUTPUT cell; run `make golden`")
    assert checked >= 1, f"{nb_path.name}: no NBVAL_CHECK_OUTPUT cell guards its key numbers"


def test_no_equations_in_notebooks(nb_path):
    nb = _load(nb_path)
    for i, cell in enumerate(_code(nb)):
        for pattern, what in FORBIDDEN:
            assert not pattern.search(cell.source), f"{nb_path.name} code cell {i}: {what}"
        if PHYSICS_CALLS.search(cell.source):
            reason = re.search(re.escape(ALLOW) + r"\s*(\S.{9,})", cell.source)
            assert reason, (f"{nb_path.name} code cell {i}: math call "
                            f"{PHYSICS_CALLS.search(cell.source).group(0)!r} in a notebook; the "
                            "equations live in stagesep_core (or explain with "
                            f"'{ALLOW} reason')")
        assert "stagesep_core" in "".join(c.source for c in _code(nb))


def test_structure_for_the_report(nb_path):
    nb = _load(nb_path)
    first = nb.cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# "), (
        f"{nb_path.name}: must open with a markdown cell '# Title' (a report section)")
    h1 = [line for c in nb.cells if c.cell_type == "markdown"
          for line in c.source.splitlines() if re.match(r"^#\s", line)]
    assert len(h1) == 1, f"{nb_path.name}: {len(h1)} level-1 headings, want 1 (the section title)"
    for c in nb.cells:
        if c.cell_type == "markdown":
            for line in c.source.splitlines():
                m = re.match(r"^(#{1,6})\s+(.*)$", line)
                if m:
                    assert len(m.group(1)) <= 2, f"{nb_path.name}: heading deeper than '##': {line!r}"
                    assert "$" not in m.group(2), f"{nb_path.name}: math in a heading: {line!r}"
    src = "".join(c.source for c in _code(nb))
    assert "plots.setup(S.units)" in src, f"{nb_path.name}: call plots.setup(S.units) (figure style, units)"


def test_interactive_cell_is_skipped_in_batch():
    nb = _load(NB_DIR / "03_sensitivity_spacing_spin.ipynb")
    params = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    assert re.search(r"^interactive\s*:\s*bool\s*=\s*False\b", params.source, re.M)
    cells = [c for c in _code(nb) if "plots.explorer(" in c.source]
    assert len(cells) == 1 and cells[0].source.lstrip().startswith("if interactive:")


def test_every_notebook_takes_a_vehicle_and_checks_its_parameters(nb_path):
    """vehicle, units and the overrides in every notebook; every parameter has a rule in
    stagesep_core.studies.workbook.study.RULES; the cell after the parameters checks them (study.setup)."""
    from papermill.translators import PythonTranslator

    from stagesep_core import study

    nb = _load(nb_path)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    names = [p.name for p in PythonTranslator.inspect(cell)]
    for need in ["vehicle", "units", *study.OVERRIDES]:
        assert need in names, f"{nb_path.name}: parameter {need} missing"
    for name in names:
        assert name in study.RULES, f"{nb_path.name}: parameter {name} has no rule in study.RULES"
    nxt = _code(nb)[1]
    assert "study.setup(globals())" in nxt.source, (
        f"{nb_path.name}: the cell after the parameters must call study.setup(globals())")
    # the defaults pass the checks
    ns = {"In": []}
    exec(compile(cell.source, nb_path.name, "exec"), ns)  # noqa: S102 - the notebook's own defaults
    study.setup(ns)
