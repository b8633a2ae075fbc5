"""The report's notebook cache key sees the whole core (issue 13, item 8).

The build reuses an executed notebook only if nothing it depends on changed: a change
to a file anywhere under ``stagesep_core/`` (``models/``, ``engine/``, ...) must make the
next build execute again.  Notebook execution is replaced by a copy (the key, not
papermill, is under test), on a scratch copy of the package.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "reports"))
import build_report  # noqa: E402


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    """build_report pointed at a scratch checkout; execution recorded, not run."""
    root = tmp_path / "checkout"
    shutil.copytree(ROOT / "stagesep_core", root / "stagesep_core",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    (root / "examples").mkdir()
    for f in ("requirements.lock", "examples/scanner-requirements.toml", "examples/kestrel.toml"):
        shutil.copyfile(ROOT / f, root / f)
    monkeypatch.setattr(build_report, "ROOT", root)
    monkeypatch.setattr(build_report, "BUILD_DIR", root / ".build" / "report")
    executed = []

    def fake_execute(src, dst, params):
        executed.append(Path(src).name)
        shutil.copyfile(src, dst)

    monkeypatch.setattr(build_report.run_notebook, "execute", fake_execute)
    return root, executed


def _build(root, params=None):
    build_report.execute_all(1, dict(params or {}), root / ".build" / "report" / "x")


@pytest.mark.parametrize("changed", ["stagesep_core/models/exact.py",
                                     "stagesep_core/engine/solve.py",
                                     "stagesep_core/inputs/outputs.py"])
def test_a_change_anywhere_in_the_core_re_executes(scratch, changed):
    root, executed = scratch
    n = len(build_report.NOTEBOOKS)
    _build(root)
    assert len(executed) == n
    _build(root)
    assert len(executed) == n                     # nothing changed: every notebook reused
    with open(root / changed, "a") as fh:
        fh.write("\n# changed\n")
    _build(root)
    assert len(executed) == 2 * n, f"a change to {changed} reused notebooks run on the old code"


def test_byte_code_caches_do_not_change_the_key(scratch):
    root, executed = scratch
    _build(root)
    cache = root / "stagesep_core" / "models" / "__pycache__"
    cache.mkdir(exist_ok=True)
    (cache / "x.nbi").write_bytes(b"numba index")
    _build(root)
    assert len(executed) == len(build_report.NOTEBOOKS)


def test_vehicle_and_requirements_files_are_in_the_key(scratch):
    root, executed = scratch
    vehicle = root / "examples" / "kestrel.toml"
    _build(root, {"vehicle": str(vehicle)})
    n = len(executed)
    with open(vehicle, "a") as fh:
        fh.write("\n# edited\n")
    _build(root, {"vehicle": str(vehicle)})
    assert len(executed) == 2 * n                 # every notebook reads the vehicle
    (root / "examples" / "kestrel-requirements.toml").write_text("[limits]\n")
    _build(root, {"vehicle": str(vehicle)})
    assert executed[2 * n:] == ["05_dispersions_and_margins.ipynb"]   # only 05 reads it


def test_source_files_cover_the_whole_core():
    files = set(build_report.source_files())
    for sub in ("models/exact.py", "engine/solve.py", "cli/run.py"):
        assert ROOT / "stagesep_core" / sub in files, sub
