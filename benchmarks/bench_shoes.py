"""Benchmark: compliant guide shoes (issue 27) against rigid ones, warm, in-process.

Run:  .venv/bin/python benchmarks/bench_shoes.py
Scanner case 1 (phase1_travel 2.541 ft) on the one-case path (``simulate``, default rtol,
no free flight): rigid shoes, then compliant shoes at k = 1e6, 1e7, 1e8 lb/ft with
c_d = 2√(k m12) and δ = 0, 0.001, 0.004 ft.  Prints the median wall time a case, ms, and
the integrator's steps a case (phases 1-2: accepted and rejected DOP853 steps, counted from
the right-hand side's evaluations, 12 a step) and its restarts at the contact switches.
The batch engine does not take compliant shoes yet (docs/shoes.md); its rigid cases are
timed by benchmarks/bench_sweeps.py.
"""

from __future__ import annotations

import math
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from stagesep_core import scanner, simulate  # noqa: E402
from stagesep_core.models import exact_compliant_case as _case  # noqa: E402


class _Counter:
    """Counts the compliant right-hand side's evaluations and the switches (bench only)."""

    def __init__(self):
        self.rhs, self.switches = 0, 0
        self._rhs, self._switch = _case.compliant_rhs, _case.CompliantPhases.switch

    def __enter__(self):
        counter = self

        def rhs(*args):
            counter.rhs += 1
            return counter._rhs(*args)

        def switch(phases, t, y, flips):
            counter.switches += 1
            return counter._switch(phases, t, y, flips)
        _case.compliant_rhs, _case.CompliantPhases.switch = rhs, switch
        return self

    def __exit__(self, *exc):
        _case.compliant_rhs, _case.CompliantPhases.switch = self._rhs, self._switch


def bench(v, repeats: int = 5):
    simulate(v, free_flight_time=0.0)              # warm-up (numba compilation)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(v, free_flight_time=0.0)
        times.append(time.perf_counter() - t0)
    with _Counter() as c:
        simulate(v, free_flight_time=0.0)
    return statistics.median(times), c.rhs / 12.0, c.switches


def main() -> None:
    v = scanner(case=1).replace(phase1_travel=2.541)
    print(f"{'shoes':<28} {'median ms':>10} {'steps':>8} {'switches':>9}")
    ms, _, _ = bench(v)
    print(f"{'rigid':<28} {ms * 1e3:>10.1f} {'-':>8} {'-':>9}")
    for k in (1e6, 1e7, 1e8):
        for delta in (0.0, 0.001, 0.004):
            c_d = 2.0 * math.sqrt(k * v.reduced_mass)
            ms, steps, switches = bench(v.replace(shoe_stiffness=k, shoe_free_play=delta,
                                                  shoe_damping=c_d))
            label = f"k {k:.0e} lb/ft, d {delta:g} ft"
            print(f"{label:<28} {ms * 1e3:>10.1f} {steps:>8.0f} {switches:>9d}")


if __name__ == "__main__":
    main()
