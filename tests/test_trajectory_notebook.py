"""Notebook 07 (staging inside a trajectory, issue 26): the workbook's hygiene rules that apply
to an example document of its own (not the study report: no vehicle/units overrides, no golden
cells; ``make trajectory`` executes it with the extra, in CI too), and that ``make test``'s nbval
run leaves it out (it needs RocketPy)."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

import test_notebook_hygiene as hygiene

ROOT = Path(__file__).resolve().parent.parent
NB = ROOT / "notebooks" / "07_staging_in_trajectory.ipynb"


def test_it_is_the_example_the_study_set_leaves_out():
    assert NB.name in hygiene.EXAMPLE_NOTEBOOKS and NB not in hygiene.NOTEBOOKS
    # make test's nbval run (its command line) does not collect it
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "--collect-only", "-p",
                          "no:cacheprovider", "--nbval-lax", "--nbval-current-env", "notebooks/"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "06_separation_system.ipynb" in out.stdout and NB.name not in out.stdout


@pytest.mark.parametrize("check", ["test_valid_and_kernel", "test_one_parameters_cell_typed_and_commented",
                                   "test_no_equations_in_notebooks"])
def test_workbook_hygiene(check):
    getattr(hygiene, check)(NB)


def test_committed_without_outputs_and_opens_as_a_section():
    nb = nbformat.read(NB, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.execution_count is None and not cell.outputs
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# ")
    code = "".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "T.require_rocketpy()" in code and "plots.setup(" in code


def test_the_parameters_defaults_are_the_make_target_run():
    from papermill.translators import PythonTranslator

    nb = nbformat.read(NB, as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    names = [p.name for p in PythonTranslator.inspect(cell)]
    assert names[0] == "vehicle" and "roll_offset_deg" in names
    assert (ROOT / "notebooks" / "../examples/kestrel.toml").is_file()
