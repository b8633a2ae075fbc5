"""Benchmark of the batch engine (exact and corrected) against the one-case path.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweeps.py [--quick] [--cold]

Prints, for each batch model, the wall time per case of a spin x shoe-spacing
sweep on the batch engine in this thread and on a 2-thread executor, and of the
one-case path ``simulate(vehicle, model, free_flight_time=0)`` (solve_ivp's
DOP853 at rtol 1e-10, run on a subset of the cases and taken per case), with
the speed-up and the largest relative disagreement over that subset (every
headline key, relative to max(|one-case value|, 1e-6)); every ratio comes from
one run of this script.  Then the whole commands of issue "engine" (fresh
interpreter, numba cache warm):

* ``stagesep sweep --shoe-spacing 1.27:7.62:100 --spin 20:40:100 --out FILE``  (target < 10 s)
* ``stagesep montecarlo --samples 100000 --seed 1 --out FILE``                 (target < 120 s)

``--cold`` also measures the first compile of each engine (empty numba cache,
fresh interpreter).  ``--quick`` runs smaller sizes and skips the commands.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

from stagesep_core import engine, scanner, simulate  # noqa: E402
from stagesep_core.models.headline import HEADLINE_KEYS  # noqa: E402
from stagesep_core.studies.sweeps import sweep  # noqa: E402


def _best(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _grid(n):
    side = int(round(np.sqrt(n)))
    return dict(spin=np.linspace(15, 45, side), shoe_spacing=np.linspace(1.27, 7.62, n // side))


def one_case(model, rows, subset):
    """(seconds per case, worst relative disagreement) of the one-case path on ``subset`` rows."""
    idx = np.unique(np.linspace(0, len(rows.data) - 1, subset).round().astype(int))
    vehicles = [scanner(1, spin=rows.data[i, 1], shoe_spacing=rows.data[i, 2]) for i in idx]
    t0 = time.perf_counter()
    ref = np.array([[s[k] for k in HEADLINE_KEYS] for s in
                    (simulate(v, model=model, free_flight_time=0.0).summary() for v in vehicles)])
    dt = (time.perf_counter() - t0) / len(vehicles)
    got = rows.data[idx, 5:]
    worst = float(np.nanmax(np.abs(got - ref) / np.maximum(np.abs(ref), 1e-6)))
    return dt, worst


def bench_models(n, subset):
    print(f"\n== per case: spin x shoe-spacing sweep of {n} cases (Scanner case 1) ==")
    print(f"{'model':<10}{'1 thread':>12}{'2 threads':>12}{'one-case':>12}"
          f"{'x (1 thr)':>11}{'x (2 thr)':>11}{'worst rel':>11}")
    for model in engine.batch_models():
        engine.get_engine(model).compile()
        kw = dict(_grid(n), model=model, progress=False)
        t1, res = _best(lambda: sweep(**kw), 2)
        with ThreadPoolExecutor(2) as ex:
            t2, res2 = _best(lambda: sweep(executor=ex, **kw), 2)
        assert np.array_equal(res.data, res2.data, equal_nan=True)
        t_one, worst = one_case(model, res, subset)
        n_cases = len(res)
        print(f"{model:<10}{t1 / n_cases * 1e6:>10.0f}us{t2 / n_cases * 1e6:>10.0f}us"
              f"{t_one * 1e3:>10.1f}ms{t_one / (t1 / n_cases):>10.0f}x{t_one / (t2 / n_cases):>10.0f}x"
              f"{worst:>11.1e}")


def _command(args, label, target):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.csv")
        cmd = [sys.executable, "-m", "stagesep_core", *args, "--out", out, "--no-progress"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        dt = time.perf_counter() - t0
        ok = "ok" if proc.returncode == 0 else f"exit {proc.returncode}: {proc.stderr.strip()[-200:]}"
        print(f"{label:<72}{dt:>7.1f} s  (target < {target} s)  {ok}")


def bench_commands():
    print("\n== whole commands (fresh interpreter, numba cache warm, 2 workers) ==")
    _command(["sweep", "--shoe-spacing", "1.27:7.62:100", "--spin", "20:40:100"],
             "stagesep sweep --shoe-spacing 1.27:7.62:100 --spin 20:40:100 (exact)", 10)
    _command(["montecarlo", "--samples", "100000", "--seed", "1"],
             "stagesep montecarlo --samples 100000 --seed 1 (exact)", 120)


def bench_cold():
    print("\n== first compile (empty numba cache, fresh interpreter) ==")
    for model in engine.batch_models():
        with tempfile.TemporaryDirectory() as cache:
            code = ("import time; t=time.perf_counter(); from stagesep_core import engine; "
                    f"e = engine.get_engine({model!r}); c = e.compile(); "
                    "print(f'{c:.1f} {time.perf_counter() - t:.1f}')")
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            run = lambda: subprocess.run([sys.executable, "-c", code], capture_output=True,  # noqa: E731
                                         text=True, env=env, cwd=ROOT).stdout.split()
            cold = run()
            warm = run()
            print(f"{model:<10} first compile {cold[0]:>6} s (import + compile {cold[1]} s); "
                  f"cached load {warm[0]} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes, no whole commands")
    ap.add_argument("--cold", action="store_true", help="also time the first compile")
    a = ap.parse_args()
    print(f"stagesep batch-engine benchmark; {os.cpu_count()} CPUs; "
          f"default rtol exact {engine.get_engine('exact').model.default_rtol:g}, "
          f"corrected {engine.DEFAULT_RTOL:g}")
    bench_models(400 if a.quick else 10_000, 20 if a.quick else 100)
    if not a.quick:
        bench_commands()
    if a.cold:
        bench_cold()


if __name__ == "__main__":
    main()
