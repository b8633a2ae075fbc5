#!/usr/bin/env python
"""Re-execute the workbook notebooks and store their golden outputs.

Policy (enforced by tests/test_notebook_hygiene.py): notebooks are committed
with the outputs of the ``# NBVAL_CHECK_OUTPUT`` cells only (and their
execution counts, without which nbval ignores them), which
``pytest --nbval-lax`` compares against a fresh run; every other cell is
stored without outputs.  Run this after a deliberate change of a number in the
core or a notebook, review the diff (``git diff notebooks/``), and commit it::

    python reports/refresh_golden.py            # all notebooks
    python reports/refresh_golden.py 02_phase2_hinging.ipynb
    python reports/refresh_golden.py --check    # exit 1 if a golden output would change

Kernel ``python3``, working directory ``notebooks/`` (as nbval), defaults of
each notebook's ``parameters`` cell.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "reports"))
import run_notebook  # noqa: E402  (reports/ is no package)
NOTEBOOK_DIR = ROOT / "notebooks"
MARK = "# NBVAL_CHECK_OUTPUT"
KERNEL = "python3"
NB_METADATA = {
    "kernelspec": {"name": KERNEL, "display_name": "Python 3 (ipykernel)", "language": "python"},
    "language_info": {"name": "python", "pygments_lexer": "ipython3"},
}


def is_checked(cell) -> bool:
    return cell.cell_type == "code" and MARK in cell.source


def _clean_output(out, count):
    out = copy.deepcopy(out)
    if "execution_count" in out:
        out["execution_count"] = count
    if "metadata" in out:
        out["metadata"] = {}
    return out


def normalise(nb, executed=None):
    """Keep sources, ids and tags; golden outputs from ``executed`` (same cells)."""
    n_code = 0
    for i, cell in enumerate(nb.cells):
        tags = cell.metadata.get("tags")
        cell.metadata = {"tags": tags} if tags else {}
        if cell.cell_type != "code":
            continue
        n_code += 1
        cell.execution_count = None
        if is_checked(cell):
            # nbval ignores the outputs of a cell whose execution_count is None
            # ("unrun"): checked cells carry their position among the code cells.
            cell.execution_count = n_code
            if executed is not None:
                cell.outputs = [_clean_output(o, n_code) for o in executed.cells[i].get("outputs", [])
                                if not (o.get("output_type") == "stream"
                                        and o.get("name") == "stderr")]
        else:
            cell.outputs = []
    title = nb.metadata.get("title")
    nb.metadata = copy.deepcopy(NB_METADATA)
    if title:
        nb.metadata["title"] = title
    return nb


def execute(path: Path):
    return run_notebook.execute(path, None, {})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("notebooks", nargs="*", help="notebook names (default: all)")
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if a stored golden output differs")
    args = ap.parse_args(argv)
    paths = ([NOTEBOOK_DIR / n for n in args.notebooks] if args.notebooks
             else sorted(NOTEBOOK_DIR.glob("[0-9]*.ipynb")))
    changed = []
    for path in paths:
        t0 = time.perf_counter()
        nb = nbformat.read(path, as_version=4)
        executed = execute(path)
        errors = [o for c in executed.cells for o in c.get("outputs", [])
                  if o.get("output_type") == "error"]
        if errors:
            print(f"{path.name}: cell error {errors[0].get('ename')}: {errors[0].get('evalue')}",
                  file=sys.stderr)
            return 2
        new = normalise(copy.deepcopy(nb), executed)
        before = nbformat.writes(nb)
        after = nbformat.writes(new)
        status = "unchanged" if before == after else "changed"
        if before != after:
            changed.append(path.name)
            if not args.check:
                path.write_text(after if after.endswith("\n") else after + "\n", encoding="utf-8")
        print(f"{path.name}: golden outputs {status} ({time.perf_counter() - t0:.1f} s)")
    if args.check and changed:
        print("golden outputs differ: " + ", ".join(changed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
