"""Benchmark: the exact model on the batch engine with a separation system (issue 16).

Run:  .venv/bin/python benchmarks/bench_separation.py [n_cases]
Prints the engine's warm cost per case, one thread, for the Kestrel example (four springs,
the booster's tail-off) with an upper-stage thrust table added (two tables in all), for
Kestrel without its separation system (dx0 = 3 m/s), for Scanner case 1, and for the
recontact watch (issue 23): a residual thrust that closes the gap, one that coasts to the
30 s horizon and one that ends at once; the spin is varied over the cases so that no two are
alike.  Targets: <= 1 ms a case with four springs and two thrust tables; a case that coasts
to the horizon not more than twice one that ends at once.  The machine may be shared: Scanner case 1 is the load reference
(0.44 ms a case quiet), and the load average is printed.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from stagesep_core import scanner  # noqa: E402
from stagesep_core.engine import get_engine  # noqa: E402
import stagesep_core.models.table  # noqa: E402,F401  (registers the batch models)
from stagesep_core.models.params import params_batch  # noqa: E402
from stagesep_core.inputs.vehicle import SeparationSystem, ThrustTable  # noqa: E402
from stagesep_core.inputs.vehicle_io import load_vehicle  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def vehicles():
    k = load_vehicle(ROOT / "examples" / "kestrel.toml")
    sep = k.separation
    ignition = ThrustTable(time=(0.15, 0.17, 1.0), force=(0.0, 20.0, 20.0))   # lb
    two = k.replace(separation=SeparationSystem(springs=sep.springs,
                                                lower_thrust=sep.lower_thrust,
                                                upper_thrust=ignition))
    plain = k.replace(separation=None, dx0=3.0 / 0.3048)
    # issue 23, the recontact watch: a residual thrust that catches the upper stage (the gap
    # closes at 15.6 s), and one too weak to close it before the 30 s horizon (the watch
    # coasts to it), against the same vehicle whose thrust ends at 0.3 s (a clean end)
    quiet = scanner(1).replace(q0=0.0, r0=0.0, mu=0.0, dx0=5.0, lower_ixz=0.0)
    def residual(force, until):
        return quiet.replace(separation=SeparationSystem(
            lower_thrust=ThrustTable(time=(0.0, until), force=(force, force))))
    return {"Kestrel, 4 springs + 2 thrust tables": two,
            "Kestrel, 4 springs + tail-off": k,
            "Kestrel, no separation system": plain,
            "Scanner case 1": scanner(1),
            "Scanner, 15 lb residual: closes at 15.6 s": residual(15.0, 40.0),
            "Scanner, 4 lb residual: to the 30 s horizon": residual(4.0, 40.0),
            "Scanner, 15 lb for 0.3 s: clean": residual(15.0, 0.3)}


def bench(v, n, repeats=5):
    spins = v.conditions.spin * np.linspace(0.8, 1.2, n)
    P = params_batch([v.replace(spin=float(s)) for s in spins])
    eng = get_engine("exact")
    eng.solve(P[:, :2])                                     # compile / load, warm
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = eng.solve(P)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) / n, min(times) / n, out


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"exact model, batch engine, one thread, {n} cases each; load average {load} "
          f"on {os.cpu_count()} cores")
    print(f"{'vehicle':<40} {'median ms/case':>15} {'best ms/case':>13} {'steps/case':>11} ok")
    for name, v in vehicles().items():
        med, best, out = bench(v, n)
        print(f"{name:<40} {med * 1e3:>15.3f} {best * 1e3:>13.3f} "
              f"{np.mean(out.n_steps):>11.0f} {int(np.sum(out.status == 0))}/{n}")


if __name__ == "__main__":
    main()
