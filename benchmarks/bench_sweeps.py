"""Benchmark of the batch engine, sweeps and Monte Carlo against the per-case path.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweeps.py [--quick] [--cold]

For N = 1, 100, 10^4 sweep cases (a spin x shoe-spacing grid) and N = 1, 100,
10^4, 10^5 Monte Carlo samples it prints the wall time per case of

* the batch engine (``stagesep_core.sweeps.sweep`` / ``montecarlo.monte_carlo``,
  in this thread, and on a 2-thread ``ThreadPoolExecutor``), and
* the per-case ``solve_ivp`` loop over the same model: the one-case path
  ``simulate(vehicle, model="corrected", free_flight_time=0)`` (its DOP853,
  rtol 1e-10, with its compiled kernels), run on at most 100 of the cases and
  extrapolated per case,

with the largest relative disagreement between them over those cases (every
headline key; relative to max(|one-case value|, 1e-9)).  A second baseline, a
bare two-phase ``solve_ivp`` loop (events only, no sampling, rtol 1e-8 like the
engine), bounds the per-case path from below.  Then the whole commands of the
targets (fresh interpreter, numba cache warm):

* ``stagesep sweep --spin 20:40:100 --shoe-spacing 2:6:100 --out FILE``  (target < 5 s)
* ``stagesep montecarlo --samples 100000 --seed 1 --out FILE``           (target < 60 s)

``--cold`` also measures the first compile of the engine (empty numba cache).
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
from scipy.integrate import solve_ivp  # noqa: E402

from stagesep_core import batch, kernels as K, montecarlo as mc, scanner, simulate  # noqa: E402
from stagesep_core.result import HEADLINE_KEYS  # noqa: E402
from stagesep_core.sweeps import sweep  # noqa: E402

SUBSET = 100


def _timeit(fn, repeat=1):
    best = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _rel(a, b):
    return np.abs(a - b) / np.maximum(np.abs(b), 1e-9)


def one_case_loop(vehicles):
    """(seconds per case, rows) of the one-case path."""
    t0 = time.perf_counter()
    rows = [simulate(v, model="corrected", free_flight_time=0.0).summary() for v in vehicles]
    dt = (time.perf_counter() - t0) / len(vehicles)
    return dt, np.array([[r[k] for k in HEADLINE_KEYS] for r in rows])


def bare_loop(vehicles, rtol=1e-8, atol=1e-12):
    """Seconds per case of a bare two-phase solve_ivp loop (events only)."""
    from stagesep_core.kernels import compiled as _compiled

    r1, r2 = _compiled("corrected_phase1_rhs"), _compiled("corrected_phase2_rhs")
    t0 = time.perf_counter()
    for v in vehicles:
        P = K.params_from_vehicle(v)

        def ev1(t, y):
            return y[3] - P[K.TRAVEL]

        def ev2(t, y):
            return y[5] - P[K.TRAVEL] - P[K.SPACING]
        ev1.terminal = ev2.terminal = True
        ev1.direction = ev2.direction = 1.0
        y0 = np.array(K.phase1_initial(P), dtype=float)
        s1 = solve_ivp(lambda t, y: np.array(r1(t, y, P)), (0.0, 60.0), y0, method="DOP853",
                       rtol=rtol, atol=atol, events=ev1)
        y1 = np.array(K.phase1_to_phase2(tuple(s1.y[:, -1])), dtype=float)
        solve_ivp(lambda t, y: np.array(r2(t, y, P)), (s1.t[-1], s1.t[-1] + 60.0), y1,
                  method="DOP853", rtol=rtol, atol=atol, events=ev2)
    return (time.perf_counter() - t0) / len(vehicles)


def grid_shape(n):
    side = int(round(np.sqrt(n)))
    return side, n // side


def bench_sweeps(ns, table):
    print("\n== sweeps: spin x shoe-spacing grids, model corrected ==")
    for n in ns:
        a, b = grid_shape(n)
        kw = dict(spin=np.linspace(20, 40, a), shoe_spacing=np.linspace(2, 6, b), progress=False)
        t1, res = _timeit(lambda: sweep(**kw), repeat=3 if n <= 100 else 1)
        with ThreadPoolExecutor(2) as ex:
            t2, res2 = _timeit(lambda: sweep(executor=ex, **kw), repeat=3 if n <= 100 else 1)
        assert np.array_equal(res.data, res2.data, equal_nan=True)
        idx = np.unique(np.linspace(0, n - 1, min(n, SUBSET)).round().astype(int))
        vehicles = [scanner(1, spin=res.data[i, 1], shoe_spacing=res.data[i, 2]) for i in idx]
        t_loop, ref = one_case_loop(vehicles)
        t_bare = bare_loop(vehicles[: min(len(vehicles), 30)])
        worst = float(np.nanmax(_rel(res.data[idx, 5:], ref)))
        table.append(("sweep", n, t1 / n, t2 / n, t_loop, t_bare, len(vehicles), worst))
        _print_row(table[-1])


def bench_mc(ns, table):
    print("\n== Monte Carlo: default dispersions, model corrected ==")
    for n in ns:
        t1, res = _timeit(lambda: mc.monte_carlo(n, 1, progress=False), repeat=3 if n <= 100 else 1)
        if n >= 10 ** 5:
            t2, res2 = t1, res   # 10^5: measured on 2 threads only (below)
            with ThreadPoolExecutor(2) as ex:
                t2, res2 = _timeit(lambda: mc.monte_carlo(n, 1, executor=ex, progress=False))
            t1 = float("nan")
        else:
            with ThreadPoolExecutor(2) as ex:
                t2, res2 = _timeit(lambda: mc.monte_carlo(n, 1, executor=ex, progress=False),
                                   repeat=3 if n <= 100 else 1)
            assert np.array_equal(res.data, res2.data, equal_nan=True)
        res = res2
        idx = np.unique(np.linspace(0, n - 1, min(n, SUBSET)).round().astype(int))
        idx = idx[res.ok[idx]]
        nin = len(mc.INPUT_COLUMNS)
        vehicles = [mc.sample_vehicle(res.data[i, :nin], scanner(1)) for i in idx]
        t_loop, ref = one_case_loop(vehicles)
        t_bare = bare_loop(vehicles[: min(len(vehicles), 30)])
        worst = float(np.nanmax(_rel(res.data[idx, nin:], ref)))
        table.append(("montecarlo", n, t1 / n, t2 / n, t_loop, t_bare, len(vehicles), worst))
        _print_row(table[-1])


HEADER = (f"{'what':<11}{'N':>8}{'batch 1 thr':>14}{'batch 2 thr':>14}{'solve_ivp loop':>16}"
          f"{'bare loop':>12}{'speed-up':>10}{'(2 thr)':>9}{'loop on':>9}{'max rel diff':>14}")


def _print_row(row):
    what, n, b1, b2, loop, bare, n_loop, worst = row
    su1 = loop / b1 if b1 == b1 else float("nan")
    print(f"{what:<11}{n:>8}{b1 * 1e6:>11.1f} us{b2 * 1e6:>11.1f} us{loop * 1e3:>13.2f} ms"
          f"{bare * 1e3:>9.2f} ms{su1:>9.0f}x{loop / b2:>8.0f}x{n_loop:>9}{worst:>14.2e}")


def bench_dask():
    try:
        import distributed
    except ImportError:
        print("\n(dask.distributed not installed: no LocalCluster run)")
        return
    print("\n== dask: LocalCluster(n_workers=2, processes=True, threads_per_worker=1) ==")
    kw = dict(spin=np.linspace(20, 40, 100), shoe_spacing=np.linspace(2, 6, 100), progress=False)
    t0 = time.perf_counter()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        t_up = time.perf_counter() - t0
        t1, res = _timeit(lambda: sweep(executor=client.get_executor(), **kw))
        t2, _ = _timeit(lambda: sweep(executor=client.get_executor(), **kw))
    ref = sweep(**kw)
    same = np.array_equal(res.data, ref.data, equal_nan=True)
    print(f"  cluster start {t_up:.2f} s; 10^4-case sweep: first {t1:.2f} s (workers load the "
          f"engine), again {t2:.2f} s = {t2 / 1e4 * 1e6:.0f} us/case; identical to serial: {same}")


def run_command(argv):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "stagesep_core"] + argv, cwd=ROOT,
                       capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")))
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        print(p.stderr)
        raise SystemExit(f"command failed: {argv}")
    return dt


def bench_commands():
    print("\n== whole commands (fresh interpreter, numba cache warm, default 2 worker threads) ==")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "map.csv")
        argv = ["sweep", "--spin", "20:40:100", "--shoe-spacing", "2:6:100", "--out", out,
                "--no-progress"]
        dt = run_command(argv)
        print(f"  stagesep sweep --spin 20:40:100 --shoe-spacing 2:6:100 --out map.csv: {dt:6.2f} s"
              f"  (target < 5 s: {'PASS' if dt < 5 else 'FAIL'})")
        dt0 = run_command(["sweep", "--spin", "29.8", "--out", os.path.join(tmp, "one.csv"),
                           "--no-progress"])
        print(f"  stagesep sweep --spin 29.8 --out one.csv (start-up + 1 case):        {dt0:6.2f} s")
        out = os.path.join(tmp, "mc.csv")
        argv = ["montecarlo", "--samples", "100000", "--seed", "1", "--out", out, "--no-progress"]
        dt = run_command(argv)
        print(f"  stagesep montecarlo --samples 100000 --seed 1 --out mc.csv:           {dt:6.2f} s"
              f"  (target < 60 s: {'PASS' if dt < 60 else 'FAIL'})")


def bench_cold():
    print("\n== first compile of the engine (empty numba cache) ==")
    with tempfile.TemporaryDirectory() as tmp:
        code = ("import time; t=time.perf_counter(); from stagesep_core import batch; "
                "e=batch.get_engine('corrected'); c=e.compile(); "
                "print(f'{c:.1f}')")
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp, PYTHONPATH=ROOT)
        cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, check=True).stdout.strip()
        warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, check=True).stdout.strip()
        print(f"  compile (cold cache): {cold} s;  load (warm cache): {warm} s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="N up to 10^4 only, no whole commands")
    ap.add_argument("--cold", action="store_true", help="also time the first compile")
    args = ap.parse_args(argv)
    eng = batch.get_engine("corrected")
    print(f"engine load (this process): {eng.compile():.2f} s; cpus: {os.cpu_count()}; "
          f"load average {os.getloadavg()[0]:.2f} (other work on the machine slows both sides); "
          f"batch rtol {batch.DEFAULT_RTOL:g}, one-case path rtol 1e-10")
    simulate(scanner(1), model="corrected")            # warm the one-case path too
    print(f"per-case loop: the one-case path on <= {SUBSET} of the cases, extrapolated per case;"
          " 'bare loop': 2 solve_ivp calls, events only, <= 30 cases")
    print(HEADER)
    table = []
    bench_sweeps([1, 100, 10 ** 4], table)
    bench_mc([1, 100, 10 ** 4] + ([] if args.quick else [10 ** 5]), table)
    if not args.quick:
        bench_dask()
        bench_commands()
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    if args.cold:
        bench_cold()
    worst = max(r[-1] for r in table)
    print(f"\nlargest relative disagreement batch vs one-case path: {worst:.2e} "
          f"(target <= 1e-3: {'PASS' if worst <= 1e-3 else 'FAIL'})")
    big = [r for r in table if r[1] >= 10 ** 4]
    su = min(r[4] / r[2] for r in big if r[2] == r[2])
    su2 = min(r[4] / r[3] for r in big)
    print(f"speed-up per case at N >= 10^4 vs the one-case solve_ivp loop: >= {su:.0f}x on one "
          f"thread, >= {su2:.0f}x on two (target >= 100x)")


if __name__ == "__main__":
    main()
