#!/usr/bin/env bash
# Issue 7, item 6: `pip install .` in a bare venv, then `stagesep sweep ...` works.
# Every package imported at run time must be declared in pyproject.toml: a bare
# venv (no requirements.lock, no editable install) gets only those.
# Usage: tests/ci/bare_install.sh [PYTHON]   (default python3.11; needs PyPI)
# Never point it at the project's shared .venv: it makes its own, in a temp dir.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${1:-python3.11}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$PY" -m venv "$work/venv"
bin="$work/venv/bin"
"$bin/python" -m pip install -q --upgrade pip
"$bin/python" -m pip install -q .            # a real (non-editable) install of this tree
cd "$work"                                   # away from the source tree: the installed copy runs
export OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg NUMBA_CACHE_DIR="$work/numba-cache"
"$bin/stagesep" run --model corrected --json > run.json
"$bin/python" -c "import json; d = json.load(open('run.json')); assert d['t_rear_release_s'] > 0"
"$bin/stagesep" sweep --spin 20:40:3 --shoe-spacing 2.541,5.082 --out sweep.csv --workers 1
rows=$(($(wc -l < sweep.csv) - 1))
test "$rows" -eq 6 || { echo "[bare-install] expected 6 rows, got $rows" >&2; exit 1; }
if grep -v ',ok$' sweep.csv | tail -n +2 | grep -q .; then
    echo "[bare-install] rows without numbers:" >&2; cat sweep.csv >&2; exit 1
fi
# progress bar (tqdm) path: a bar on stderr is allowed, a failure is not
"$bin/stagesep" montecarlo --samples 8 --seed 1 --out mc.csv --workers 1 > mc.txt
grep -q "8 samples" mc.txt
set +e; "$bin/stagesep" run --spin -1 2> err.txt; rc=$?; set -e
test "$rc" -eq 2 && grep -q "spin = -1.0" err.txt
echo "[bare-install] pip install . + stagesep run/sweep/montecarlo: ok"
