"""Speed of the verdict and of the Sobol indices (issue 15 targets; prints, asserts nothing).

    .venv/bin/python benchmarks/verdict_speed.py [--sobol-n 1024]

1. ``check(samples="auto")`` on Scanner case 1, default dispersions, exact model (target:
   a decided verdict under 60 s on 2 cores; the first call includes the numba compile,
   so it is run twice and both are printed);
2. Sobol indices of every output over the default dispersions at base N (runs N (d + 2));
   the cost of N = 10^4 is extrapolated linearly from the measured one (target < 5 min).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from stagesep_core import scanner
from stagesep_core.studies.contributions import sobol_indices
from stagesep_core.studies.verdict import check

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sobol-n", type=int, default=1024)
    args = ap.parse_args()
    req = ROOT / "examples" / "scanner-requirements.toml"
    for attempt in ("first (with compile)", "second"):
        t = time.perf_counter()
        with ThreadPoolExecutor(2) as ex:
            v = check(scanner(1), req, samples="auto", seed=1, progress=False, executor=ex)
        dt = time.perf_counter() - t
        print(f"check --samples auto, Scanner, {attempt}: {dt:.1f} s, stopped at "
              f"N = {v.sequential['stopped_at']} ({v.sequential['reason']}), outcome {v.outcome}")
    t = time.perf_counter()
    with ThreadPoolExecutor(2) as ex:              # the batch engine releases the GIL
        res = sobol_indices(scanner(1), samples=args.sobol_n, progress=False, executor=ex)
    dt = time.perf_counter() - t
    runs = next(iter(res.values())).runs
    d = len(next(iter(res.values())).rows)
    print(f"Sobol indices, {len(res)} outputs x {d} inputs, N = {args.sobol_n}: {runs} runs "
          f"in {dt:.1f} s ({1e6 * dt / runs:.0f} us a run); N = 10^4 would take about "
          f"{dt * 1e4 / args.sobol_n / 60:.1f} min")


if __name__ == "__main__":
    main()
