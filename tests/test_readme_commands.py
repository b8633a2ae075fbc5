"""Every command of the README's quick start and of the report's appendix runs as written.

The ``make`` lines (``make report``, ``make report VEHICLE=...``, ``make test``) are run by
``.ci/run``; the others are executed here from the project folder.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "reports"))
import build_report  # noqa: E402
import report_merge  # noqa: E402


def _quick_start() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("## Quick start", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    return [line.split("  #")[0].strip() for line in block.splitlines() if line.strip()]


def _appendix() -> list[str]:
    from stagesep_core.studies.workbook.study import load_study

    cmds = []
    for vehicle in (None, "examples/kestrel.toml"):     # the rerun example fits each vehicle
        text = report_merge.appendix([], 7, "c", "d", load_study(vehicle))
        cmds += re.findall(r"`(\.venv/bin/python [^`]+)`", text)
    return cmds


COMMANDS = [c for c in _quick_start() + _appendix() if not c.startswith("make ")]
#: Commands that execute a notebook (nbval already runs each one in make test): CI only.
_RUN_NOTEBOOK = [pytest.param(c, marks=pytest.mark.slow) if "run_notebook.py" in c else c
                 for c in COMMANDS]


def test_quick_start_lists_the_builds():
    lines = _quick_start()
    assert "make report" in lines and "make report VEHICLE=examples/kestrel.toml" in lines
    assert len(COMMANDS) >= 4


@pytest.mark.parametrize("command", _RUN_NOTEBOOK)
def test_command_runs(command, tmp_path):
    # output files of the examples (/tmp/sweep.csv, out.ipynb) go to the test's folder
    argv = [str(tmp_path / Path(a).name) if a.startswith("/tmp/") or a == "out.ipynb" else a
            for a in shlex.split(command)]
    exe = ROOT / argv[0]
    assert exe.exists(), f"{argv[0]} missing (run make venv)"
    # the project's own interpreter (the venv's stagesep script imports the same package)
    if argv[0] == ".venv/bin/stagesep":
        argv = [sys.executable, "-m", "stagesep_core"] + argv[1:]
    elif argv[0] == ".venv/bin/python":
        argv = [sys.executable] + argv[1:]
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{command}\n{proc.stdout[-1500:]}\n{proc.stderr[-1500:]}"
    assert "Traceback" not in proc.stderr and "Warning" not in proc.stderr, proc.stderr[-1500:]


@pytest.mark.slow          # four notebook kernels (about 20 s): CI
def test_bad_notebook_parameters_stop_with_one_line(tmp_path):
    nb = "notebooks/02_phase2_hinging.ipynb"
    for args, name in [(["-p", "vehicl", "x.toml"], "vehicl"), (["-p", "spin", "-5"], "spin"),
                       (["-p", "cases", "[7]"], "cases"), (["-p", "mu", "abc"], "mu")]:
        proc = subprocess.run([sys.executable, "reports/run_notebook.py", nb,
                               str(tmp_path / "o.ipynb"), *args], cwd=ROOT, capture_output=True,
                              text=True, timeout=300)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and re.search(rf"\b{name} = ", lines[0]), proc.stderr
