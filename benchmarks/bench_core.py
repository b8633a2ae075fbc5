"""Benchmark: one Scanner case through all phases, warm, in-process, per model.

Run:  .venv/bin/python benchmarks/bench_core.py   (or `make bench`)
Prints the median and best wall time of `simulate(scanner(case), model)` over
repeats, after a warm-up run (numba compilation and caches excluded).
"""

from __future__ import annotations

import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from stagesep_core import scanner, simulate  # noqa: E402


def bench(model: str, case: int, repeats: int = 15) -> tuple[float, float]:
    v = scanner(case)
    simulate(v, model=model)  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(v, model=model)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main() -> None:
    print(f"{'model':<10} {'case':>4} {'median ms':>10} {'best ms':>8}")
    for model in ("exact", "corrected", "longren"):
        for case in (1, 2, 3):
            med, best = bench(model, case)
            print(f"{model:<10} {case:>4} {med * 1e3:>10.1f} {best * 1e3:>8.1f}")
    t0 = time.perf_counter()
    simulate(scanner(1), model="exact", free_flight_time=0.0)
    print(f"exact, case 1, no free flight: {(time.perf_counter() - t0) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
