"""Batch engine: many separations at once, each with its own release events.

The one-case path (:func:`stagesep_core.simulate`) integrates one vehicle with
``scipy.integrate.solve_ivp``; its cost is dominated by solve_ivp's per-step
Python overhead (tens of ms a case).  This module integrates a whole batch of
parameter vectors in compiled code, each case with its own adaptive steps and
its own events, one case after another (chunks of cases run in parallel on an
executor: the compiled code releases the GIL):

* **integrator** -- the explicit Runge-Kutta 8(5,3) pair of Dormand & Prince
  (DOP853) with the very coefficients, error norm, step-size control and
  initial-step choice of ``solve_ivp(method="DOP853")``; compiled with numba
  (``cache=True``, so the compile is paid once per machine);
  default ``rtol = 1e-7`` (:data:`DEFAULT_RTOL`; the one-case path uses 1e-10:
  the headline numbers of the two differ by < 1e-4 relative, 10x below the
  1e-3 required, see ``benchmarks/bench_sweeps.py``; pass ``rtol=1e-10`` for
  the one-case path's accuracy at ~2x the cost);
* **events** (front-, rear-shoe release; a stall, Δẋ → 0) -- a sign change of
  the event function over an accepted step is located, as solve_ivp does, on
  the step's 7th-order dense output (Illinois regula falsi to 4 eps in the
  step fraction); the phase ends at the interpolated state;
* **kinks** -- the friction of Eq. (26), μ(|f1| + |f2| + |g1| + |g2|), has a
  kink wherever a shoe force changes sign; a step rejected across one is
  re-aimed at the kink (parabola through the force values) instead of being
  shrunk blindly, which saves about a third of the steps;
* **peaks** -- "peak over a phase" numbers are maxima of the continuous
  solution, not of step samples: the step pair with the highest parabolic
  estimate of the peak is re-taken from its stored start for its dense output,
  which Brent's bounded method then maximizes.

A *model* is a :class:`BatchModel`: two phases (phase 1 until the first event,
phase 2 until the second), their right-hand sides written as numba-compilable
functions that fill output arrays, and a ``headline`` function that turns the
event states and the peaks into one output row.  :func:`corrected_model`
builds the model of ``stagesep_core.kernels`` (the ``corrected`` reduced
equations: phase 1 = all shoes on the rails, event = front-shoe release,
phase 2 = rear shoes only, event = rear-shoe release); the analytic test
problems of ``tests/test_batch.py`` use the same machinery.

Compilation and caching
-----------------------
numba's cache is keyed on the source file of the function it compiles, so a
function that merely *calls* a changed kernel would keep stale machine code.
The engine therefore compiles, for each model, copies of the engine functions
of this module whose qualified names carry a fingerprint of the model's source
files (and of this file, numba's and numpy's versions): change any of them and
a fresh compile happens; stale cache files of the same model are removed.
First compile ≈ 15-25 s on the 2-core machine, a cached load ≈ 0.3 s
(``benchmarks/bench_sweeps.py --cold``).  The engine is built lazily, on
first use; set ``NUMBA_CACHE_DIR`` where the package directory is read-only.
"""

from __future__ import annotations

import glob
import hashlib
import inspect
import math
import os
import threading
import time
import types
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .vehicle import InputError

__all__ = [
    "BatchModel",
    "BatchEngine",
    "BatchOutput",
    "corrected_model",
    "get_engine",
    "simulate_batch",
    "params_for",
    "DEFAULT_RTOL",
    "DEFAULT_ATOL",
    "STATUS_TEXT",
]

#: Default relative tolerance of the batch integrator (DOP853 error norm).
DEFAULT_RTOL = 1e-7
#: Default absolute tolerance of the batch integrator.
DEFAULT_ATOL = 1e-12
#: Default bound on the time of each phase, s: a case whose event does not
#: happen by then is flagged (status 1 or 11), its row set to NaN.
DEFAULT_T_MAX = 60.0

#: Meaning of the per-case status codes returned by the engine.
STATUS_TEXT = {
    0: "ok",
    1: "phase 1: no event before t_max",
    2: "phase 1: step size underflow",
    3: "phase 1: separation stalled (binding): sliding stopped before front release",
    11: "phase 2: no event before t_max",
    12: "phase 2: step size underflow",
    13: "phase 2: separation stalled (binding): sliding stopped before rear release",
}

# --------------------------------------------------------------------------
# DOP853 coefficients: exactly solve_ivp's (scipy.integrate._ivp.dop853_coefficients).
# --------------------------------------------------------------------------
try:
    from scipy.integrate._ivp import dop853_coefficients as _dop
except Exception:  # pragma: no cover - scipy is a hard dependency of the package
    raise
_NS = int(_dop.N_STAGES)                                  # 12 stages
_A = np.ascontiguousarray(_dop.A[:_NS, :_NS], dtype=np.float64)
_B = np.ascontiguousarray(_dop.B, dtype=np.float64)
_C = np.ascontiguousarray(_dop.C[:_NS], dtype=np.float64)
_E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
_SAFETY = 0.9                  # scipy.integrate._ivp.rk.SAFETY
_MIN_FACTOR = 0.2              # rk.MIN_FACTOR
_MAX_FACTOR = 10.0             # rk.MAX_FACTOR
_ERR_EXP = -1.0 / 8.0          # -1 / (error_estimator_order + 1), DOP853
_AX = np.ascontiguousarray(_dop.A[_NS + 1:, :], dtype=np.float64)   # dense-output stages
_CX = np.ascontiguousarray(_dop.C[_NS + 1:], dtype=np.float64)
_D = np.ascontiguousarray(_dop.D, dtype=np.float64)
_EVENT_XTOL = 4 * 2.220446049250313e-16   # event root tolerance, step fraction (brentq's 4 eps)
_KINK_MIN = 1e-6               # kink aiming: smallest step fraction
_KINK_AIMS = 3                 # kink aims per step, at most
_KINK_OVERSHOOT = 1e-3         # aim this fraction past the estimated kink
_PEAK_XTOL = 1e-4              # Brent tolerance, as a fraction of the bracket width
_PEAK_BOTH = 0.15              # vertex this close to the middle sample: refine both steps
_PEAK_EDGE = 1e-3              # probe offset (fraction of the bracket) of a boundary maximum
_FASTMATH = {"contract", "arcp", "nsz"}  # FMA contraction etc.; no "nnan"/"ninf" (NaN must propagate)
_GOLD = 0.5 * (3.0 - math.sqrt(5.0))
_SQRT_EPS = math.sqrt(2.220446049250313e-16)

# Names the engine functions look up; each built engine binds its own model.
_m_init1 = _m_rhs1 = _m_event1 = _m_to2 = _m_rhs2 = _m_event2 = None
_m_obs1 = _m_obs2 = _m_headline = _m_stall1 = _m_stall2 = _m_switch1 = _m_switch2 = None
_M_NSW1 = _M_NSW2 = 0
_M_FIRST_STEP = 0.0
_M_NOBS1 = _M_NOBS2 = _M_N1 = _M_N2 = _M_NOUT = 0


# ==========================================================================
# Engine functions (templates).  They are never called as Python: the
# builder copies them with a model's globals and compiles the copies.
# ==========================================================================
def _e_rhs(phase, t, y, P, dy):
    if phase == 1:
        _m_rhs1(t, y, P, dy)
    else:
        _m_rhs2(t, y, P, dy)


def _e_event(phase, t, y, P):
    if phase == 1:
        return _m_event1(t, y, P)
    return _m_event2(t, y, P)


def _e_stall(phase, t, y, P):
    if phase == 1:
        return _m_stall1(t, y, P)
    return _m_stall2(t, y, P)


def _e_switch(phase, t, y, P, out):
    if phase == 1:
        _m_switch1(t, y, P, out)
    else:
        _m_switch2(t, y, P, out)


def _e_obs(phase, t, y, P, out):
    if phase == 1:
        _m_obs1(t, y, P, out)
    else:
        _m_obs2(t, y, P, out)


def _e_rk_step(phase, t, y, f, h, P, K, ytmp, y_new, f_new):
    # scipy.integrate._ivp.rk.rk_step with DOP853's tableau; the stage sums
    # run over contiguous rows of K and skip the tableau's zeros.
    n = y.shape[0]
    for i in range(n):
        K[0, i] = f[i]
    for s in range(1, _NS):
        for i in range(n):
            ytmp[i] = 0.0
        for j in range(s):
            a = _A[s, j]
            if a != 0.0:
                for i in range(n):
                    ytmp[i] += K[j, i] * a
        for i in range(n):
            ytmp[i] = y[i] + ytmp[i] * h
        _e_rhs(phase, t + _C[s] * h, ytmp, P, K[s])
    for i in range(n):
        y_new[i] = 0.0
    for j in range(_NS):
        b = _B[j]
        if b != 0.0:
            for i in range(n):
                y_new[i] += K[j, i] * b
    for i in range(n):
        y_new[i] = y[i] + h * y_new[i]
    _e_rhs(phase, t + h, y_new, P, f_new)
    for i in range(n):
        K[_NS, i] = f_new[i]


def _e_error_norm(K, h, y, y_new, rtol, atol, w5, w3):
    # scipy DOP853._estimate_error_norm (w5, w3: work arrays of n).
    n = y.shape[0]
    for i in range(n):
        w5[i] = 0.0
        w3[i] = 0.0
    for j in range(_NS + 1):
        c5 = _E5[j]
        c3 = _E3[j]
        if c5 != 0.0 or c3 != 0.0:
            for i in range(n):
                w5[i] += K[j, i] * c5
                w3[i] += K[j, i] * c3
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = w5[i] / sc
        a3 = w3[i] / sc
        e5 += a5 * a5
        e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    denom = e5 + 0.01 * e3
    return abs(h) * e5 / math.sqrt(denom * n)


def _e_initial_step(phase, t0, y0, f0, P, interval, rtol, atol, y1, f1):
    # scipy.integrate._ivp.common.select_initial_step, order 7, max_step = inf.
    n = y0.shape[0]
    if interval <= 0.0:
        return 0.0
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + abs(y0[i]) * rtol
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    _e_rhs(phase, t0 + h0, y1, P, f1)
    d2 = 0.0
    for i in range(n):
        sc = atol + abs(y0[i]) * rtol
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, interval)


def _e_dense(phase, t, y, f, y_new, f_new, h, P, K, ytmp, F):
    """DOP853's 7th-order dense output of the step (t, y) -> (t + h, y_new)
    whose stages are in K[0:13]: three more stages, then the interpolant
    coefficients F (scipy DOP853._dense_output_impl)."""
    n = y.shape[0]
    for s3 in range(3):
        s = _NS + 1 + s3
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _AX[s3, j]
            ytmp[i] = y[i] + acc * h
        _e_rhs(phase, t + _CX[s3] * h, ytmp, P, K[s])
    for i in range(n):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * f[i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + f[i])
        for r in range(4):
            acc = 0.0
            for j in range(_NS + 4):
                acc += _D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


def _e_dense_eval(F, y_old, x, out):
    """Interpolant at step fraction x (scipy Dop853DenseOutput._call_impl)."""
    n = y_old.shape[0]
    for i in range(n):
        v = 0.0
        for r in range(7):
            v += F[6 - r, i]
            if r % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i] = v + y_old[i]


def _e_locate(phase, t, y, h, g0, g1, P, F, y_out):
    """Event time in (t, t+h] on the dense output F of the step; leaves
    y(t_e) (interpolated, as solve_ivp does) in y_out."""
    a = 0.0
    ga = g0
    b = 1.0
    gb = g1
    side = 0
    th = 1.0
    th_prev = -1.0
    for _ in range(200):
        th = (a * gb - b * ga) / (gb - ga)
        if not (a < th < b):
            th = 0.5 * (a + b)
        _e_dense_eval(F, y, th, y_out)
        gt = _e_event(phase, t + th * h, y_out, P)
        if gt == 0.0 or abs(th - th_prev) <= _EVENT_XTOL or (b - a) <= _EVENT_XTOL:
            break
        th_prev = th
        if (gt > 0.0) == (gb > 0.0):
            b = th
            gb = gt
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a = th
            ga = gt
            if side == 1:
                gb *= 0.5
            side = 1
    return t + th * h


def _e_obs_at(phase, j, tau, t0, y0, F, t1, P, yv, ov):
    """Observable j at tau in [t0, t1], on the dense output F of that step."""
    _e_dense_eval(F, y0, (tau - t0) / (t1 - t0), yv)
    _e_obs(phase, tau, yv, P, ov)
    return ov[j]


def _e_step_dense(phase, t0, y0, f0, t1, P, K, ytmp, yv, fv, F):
    """Dense output F of the step t0 -> t1, re-taken from its stored start
    (same inputs, same result as during the integration)."""
    _e_rk_step(phase, t0, y0, f0, t1 - t0, P, K, ytmp, yv, fv)
    _e_dense(phase, t0, y0, f0, yv, fv, t1 - t0, P, K, ytmp, F)


def _e_refine(phase, j, t0, y0, F, t1, t_end, edge, g_edge, P, yv, ov):
    """Maximum of observable j over [t0, t_end], part of the step [t0, t1]
    with dense output F: Brent's bounded method (the algorithm of
    scipy.optimize.fminbound) on u = t - t0.  ``edge`` = 1 (2): the candidate
    is the sample at t0 (t_end), of value g_edge; if the observable falls
    away from it, that is the maximum."""
    width = t_end - t0
    if width <= 0.0:
        return -np.inf
    if edge != 0:
        inner = t0 + _PEAK_EDGE * width if edge == 1 else t_end - _PEAK_EDGE * width
        if _e_obs_at(phase, j, inner, t0, y0, F, t1, P, yv, ov) <= g_edge:
            return g_edge
    xatol = _PEAK_XTOL * width
    a = 0.0
    b = width
    fulc = a + _GOLD * (b - a)
    nfc = fulc
    xf = fulc
    rat = 0.0
    e = 0.0
    x = xf
    fx = -_e_obs_at(phase, j, t0 + x, t0, y0, F, t1, P, yv, ov)
    ffulc = fx
    fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    num = 1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):
                rat = p / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    si = 1.0 if xm - xf >= 0.0 else -1.0
                    rat = tol1 * si
            else:
                golden = True
        if golden:
            if xf >= xm:
                e = a - xf
            else:
                e = b - xf
            rat = _GOLD * e
        si = 1.0 if rat >= 0.0 else -1.0
        x = xf + si * max(abs(rat), tol1)
        fu = -_e_obs_at(phase, j, t0 + x, t0, y0, F, t1, P, yv, ov)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc = nfc
            ffulc = fnfc
            nfc = xf
            fnfc = fx
            xf = x
            fx = fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc = nfc
                ffulc = fnfc
                nfc = x
                fnfc = fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc = x
                ffulc = fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= 100:
            break
    return -fx


def _e_kink_root(ta, sa, tb, sb, tc, sc, have_a):
    """Step fraction in (0, 1] of (tb, tc] where a switch function crosses zero:
    root of the parabola through (ta, sa), (tb, sb), (tc, sc) (sb, sc of
    opposite signs), or of the chord without a previous point."""
    h = tc - tb
    lin = sb / (sb - sc)
    if not have_a or ta >= tb:
        return lin
    # s(x) = sb + b1 x + a2 x (x - 1) on x = (t - tb) / h, through the three points
    b1 = sc - sb
    xa = (ta - tb) / h
    den = xa * (xa - 1.0)
    if den == 0.0:
        return lin
    a2 = (sa - sb - b1 * xa) / den
    if a2 == 0.0:
        return lin
    # a2 x^2 + (b1 - a2) x + sb = 0, root in (0, 1)
    bq = b1 - a2
    disc = bq * bq - 4.0 * a2 * sb
    if disc < 0.0:
        return lin
    sq = math.sqrt(disc)
    q = -0.5 * (bq + (sq if bq >= 0.0 else -sq))
    best = 2.0
    if q != 0.0:
        r1 = q / a2
        r2 = sb / q
        if 0.0 < r1 <= 1.0 and r1 < best:
            best = r1
        if 0.0 < r2 <= 1.0 and r2 < best:
            best = r2
    return best if best <= 1.0 else lin


def _e_parabola_peak(ta, ga, tb, gb, tc, gc):
    """(peak value, its time) of the parabola through three samples; (gb, tb)
    if b is not a local maximum."""
    if not (gb >= ga and gb >= gc):
        return gb, tb
    d1 = (gb - ga) / (tb - ta)
    d2 = (gc - gb) / (tc - tb)
    a2 = (d2 - d1) / (tc - ta)
    if not a2 < 0.0:
        return gb, tb
    ts = 0.5 * (ta + tb) - d1 / (2.0 * a2)
    if ts < ta or ts > tc:
        return gb, tb
    return ga + d1 * (ts - ta) + a2 * (ts - ta) * (ts - tb), ts


def _e_phase(phase, t0, y0, P, rtol, atol, t_max, refine, peaks, y_end):
    """Integrate one phase from (t0, y0) to its event; fill peaks, y_end.

    Returns (t_event, n_steps, status)."""
    n = y0.shape[0]
    nobs = _M_NOBS1 if phase == 1 else _M_NOBS2
    nsw = _M_NSW1 if phase == 1 else _M_NSW2
    sw = np.empty(max(nsw, 1))
    swn = np.empty(max(nsw, 1))
    swa = np.empty(max(nsw, 1))
    K = np.empty((_NS + 4, n))         # 13 stages + 3 of the dense output
    F = np.empty((7, n))
    F2 = np.empty((7, n))
    F_ev = np.empty((7, n))            # dense output of the step holding the event
    ev_t0 = np.nan
    ev_t1 = np.nan
    ytmp = np.empty(n)
    y = y0.copy()
    f = np.empty(n)
    y_new = np.empty(n)
    f_new = np.empty(n)
    yv = np.empty(n)
    fv = np.empty(n)
    ov = np.empty(max(nobs, 1))
    # samples a (previous), b (current), c (new)
    ya = np.empty(n)
    fa = np.empty(n)
    oa = np.empty(max(nobs, 1))
    ob = np.empty(max(nobs, 1))
    oc = np.empty(max(nobs, 1))
    best = np.full(max(nobs, 1), -np.inf)
    smax = np.full(max(nobs, 1), -np.inf)
    br_tlo = np.zeros(max(nobs, 1))
    br_tmid = np.zeros(max(nobs, 1))
    br_thi = np.zeros(max(nobs, 1))
    br_ts = np.zeros(max(nobs, 1))
    br_g = np.zeros(max(nobs, 1))
    br_ylo = np.zeros((max(nobs, 1), n))
    br_flo = np.zeros((max(nobs, 1), n))
    br_ymid = np.zeros((max(nobs, 1), n))
    br_fmid = np.zeros((max(nobs, 1), n))

    t = t0
    _e_rhs(phase, t, y, P, f)
    _e_obs(phase, t, y, P, ob)
    for j in range(nobs):
        smax[j] = ob[j]
    g = _e_event(phase, t, y, P)
    gs = _e_stall(phase, t, y, P)
    if g >= 0.0:
        # Already at the event (e.g. zero phase-1 travel): the phase is empty.
        for j in range(nobs):
            peaks[j] = ob[j]
        for i in range(n):
            y_end[i] = y[i]
        return t, 0, 0
    if _M_FIRST_STEP > 0.0:
        h_abs = min(_M_FIRST_STEP, t_max - t)
    else:
        h_abs = _e_initial_step(phase, t, y, f, P, t_max - t, rtol, atol, y_new, f_new)
    _e_switch(phase, t, y, P, sw)
    ta = t
    have_a = False
    n_steps = 0
    status = 0
    while True:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        kink_try = False
        n_aims = 0
        h_resume = 0.0
        t_new = t
        while True:
            if h_abs < min_step:
                status = 2
                break
            h = h_abs
            t_new = t + h
            if t_new > t_max:
                t_new = t_max
                h = t_new - t
                h_abs = abs(h)
            _e_rk_step(phase, t, y, f, h, P, K, ytmp, y_new, f_new)
            en = _e_error_norm(K, h, y, y_new, rtol, atol, yv, fv)
            if en < 1.0:
                if en == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * en ** _ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                if kink_try:
                    # stepped onto a kink: resume with the step size wanted before it
                    h_abs = max(h_abs, h_resume)
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * en ** _ERR_EXP)
            kink_try = False
            if nsw > 0 and n_aims < _KINK_AIMS:
                # Rejected step: if a switch function (e.g. a shoe force inside
                # |f| of Eq. 26) changes sign in it, the right-hand side has a
                # kink there; aim the next attempt at the kink instead of
                # shrinking blindly -- a step that ends at a kink is smooth, so
                # it passes, and the one after it starts past the kink.  The
                # kink time is the root of the parabola through the switch
                # values at the previous and current points and the rejected end.
                n_aims += 1
                _e_switch(phase, t_new, y_new, P, swn)
                th_k = 2.0
                for k in range(nsw):
                    if (sw[k] > 0.0 and swn[k] <= 0.0) or (sw[k] < 0.0 and swn[k] >= 0.0):
                        th = _e_kink_root(ta, swa[k], t, sw[k], t_new, swn[k], have_a)
                        if th < th_k:
                            th_k = th
                if _KINK_MIN < th_k < 1.0:
                    if h_resume == 0.0:
                        h_resume = h
                    h_abs = th_k * h * (1.0 + _KINK_OVERSHOOT)
                    kink_try = True
            rejected = True
        if status != 0:
            break
        n_steps += 1
        g_new = _e_event(phase, t_new, y_new, P)
        gs_new = _e_stall(phase, t_new, y_new, P)
        crossed = g < 0.0 and g_new >= 0.0        # rising, as solve_ivp's direction=+1
        if crossed:
            h_step = t_new - t
            _e_dense(phase, t, y, f, y_new, f_new, h_step, P, K, ytmp, F_ev)
            ev_t0 = t
            ev_t1 = t + h_step
            t_new = _e_locate(phase, t, y, h_step, g, g_new, P, F_ev, yv)
            for i in range(n):
                y_new[i] = yv[i]
            _e_rhs(phase, t_new, y_new, P, f_new)
            gs_new = _e_stall(phase, t_new, y_new, P)
        if gs > 0.0 and gs_new <= 0.0:
            # falling stall event before (or at) the release: the sliding stopped
            status = 3
            break
        # new sample c = (t_new, y_new)
        _e_obs(phase, t_new, y_new, P, oc)
        for j in range(nobs):
            if oc[j] > smax[j]:
                smax[j] = oc[j]
            if have_a:
                score, ts = _e_parabola_peak(ta, oa[j], t, ob[j], t_new, oc[j])
            else:
                score = ob[j]
                ts = t
            if score > best[j]:
                best[j] = score
                br_ts[j] = ts
                br_g[j] = ob[j]
                br_tmid[j] = t
                br_thi[j] = t_new
                for i in range(n):
                    br_ymid[j, i] = y[i]
                    br_fmid[j, i] = f[i]
                if have_a:
                    br_tlo[j] = ta
                    for i in range(n):
                        br_ylo[j, i] = ya[i]
                        br_flo[j, i] = fa[i]
                else:
                    br_tlo[j] = t
                    for i in range(n):
                        br_ylo[j, i] = y[i]
                        br_flo[j, i] = f[i]
        # shift a <- b <- c
        ta = t
        for i in range(n):
            ya[i] = y[i]
            fa[i] = f[i]
            y[i] = y_new[i]
            f[i] = f_new[i]
        for j in range(nobs):
            oa[j] = ob[j]
            ob[j] = oc[j]
        have_a = True
        t = t_new
        g = g_new
        gs = gs_new
        if nsw > 0:
            for k in range(nsw):
                swa[k] = sw[k]
            _e_switch(phase, t, y, P, sw)
        if crossed:
            break
        if t >= t_max:
            status = 1
            break
    # the last sample (event point) as a boundary candidate, bracket [a, b]
    for j in range(nobs):
        if have_a and ob[j] > best[j]:
            best[j] = ob[j]
            br_ts[j] = t
            br_g[j] = ob[j]
            br_tlo[j] = ta
            br_tmid[j] = t
            br_thi[j] = t
            for i in range(n):
                br_ylo[j, i] = ya[i]
                br_flo[j, i] = fa[i]
                br_ymid[j, i] = y[i]
                br_fmid[j, i] = f[i]
    # Refine each maximum on the step(s) of its bracket [lo, mid, hi] that
    # hold the parabola's vertex (both when it is near mid); dense outputs
    # are shared between observables that peak in the same step.
    ca0 = np.nan                       # two cached dense outputs: F on [ca0, ca1],
    ca1 = np.nan                       # F2 on [cb0, cb1]; `use_a` picks the next slot
    cb0 = np.nan
    cb1 = np.nan
    use_a = True
    for j in range(nobs):
        pk = smax[j]
        if refine and status == 0:
            lo = br_tlo[j]
            mid = br_tmid[j]
            hi = br_thi[j]
            ts = br_ts[j]
            near = _PEAK_BOTH * max(mid - lo, hi - mid)
            for half in range(2):
                if half == 0:
                    if not (mid > lo and ts < mid + near):
                        continue
                    s0 = lo
                    s1 = mid
                    edge = 2 if hi == mid else 0
                else:
                    if not (hi > mid and ts > mid - near):
                        continue
                    s0 = mid
                    s1 = hi
                    edge = 1 if lo == mid else 0
                if s0 == ev_t0 and s1 == t:        # the event step: its dense output exists
                    v = _e_refine(phase, j, s0, ya, F_ev, ev_t1, s1, edge, br_g[j],
                                  P, yv, ov)
                else:
                    if s0 == ca0 and s1 == ca1:
                        Fs = F
                    elif s0 == cb0 and s1 == cb1:
                        Fs = F2
                    else:
                        Fs = F if use_a else F2
                        if half == 0:
                            _e_step_dense(phase, s0, br_ylo[j], br_flo[j], s1, P, K, ytmp, yv,
                                          fv, Fs)
                        else:
                            _e_step_dense(phase, s0, br_ymid[j], br_fmid[j], s1, P, K, ytmp, yv,
                                          fv, Fs)
                        if use_a:
                            ca0 = s0
                            ca1 = s1
                        else:
                            cb0 = s0
                            cb1 = s1
                        use_a = not use_a
                    if half == 0:
                        v = _e_refine(phase, j, s0, br_ylo[j], Fs, s1, s1, edge, br_g[j], P, yv, ov)
                    else:
                        v = _e_refine(phase, j, s0, br_ymid[j], Fs, s1, s1, edge, br_g[j], P, yv,
                                      ov)
                if v > pk:
                    pk = v
        peaks[j] = pk
    for i in range(n):
        y_end[i] = y[i]
    return t, n_steps, status


def _e_solve(P2d, rtol, atol, t_max, refine, out, status, n_steps):
    """All cases of a (n_params, n_cases) parameter array, one after another:
    phase 1, hand-off, phase 2, headline row.  (One function, not a per-case
    function inside a loop: each level of calls costs numba seconds of LLVM
    at the first compile.)"""
    n_cases = P2d.shape[1]
    n_par = P2d.shape[0]
    P = np.empty(n_par)
    y1 = np.empty(_M_N1)
    y1e = np.empty(_M_N1)
    pk1 = np.empty(max(_M_NOBS1, 1))
    y2 = np.empty(_M_N2)
    y2e = np.empty(_M_N2)
    pk2 = np.empty(max(_M_NOBS2, 1))
    for c in range(n_cases):
        for k in range(n_par):
            P[k] = P2d[k, c]
        row = out[c]
        _m_init1(P, y1)
        t1 = 0.0
        t2 = 0.0
        steps = 0
        st = 0
        # A loop, not two calls: the phase number stays a run-time integer, so
        # each engine function is compiled once (not once per literal phase).
        for phase in range(1, 3):
            if phase == 1:
                t1, ns, st = _e_phase(phase, 0.0, y1, P, rtol, atol, t_max, refine, pk1, y1e)
            else:
                _m_to2(t1, y1e, P, y2)
                t2, ns, st = _e_phase(phase, t1, y2, P, rtol, atol, t1 + t_max, refine, pk2, y2e)
            steps += ns
            if st != 0:
                st += 10 * (phase - 1)
                break
        if st == 0:
            _m_headline(t1, y1e, y2, t2, y2e, pk1, pk2, P, row)
        else:
            for k in range(row.shape[0]):
                row[k] = np.nan
        status[c] = st
        n_steps[c] = steps


_ENGINE_FUNCS = ("_e_rhs", "_e_event", "_e_stall", "_e_switch", "_e_obs", "_e_rk_step", "_e_error_norm",
                 "_e_initial_step", "_e_dense", "_e_dense_eval", "_e_locate",
                 "_e_obs_at", "_e_step_dense", "_e_refine",
                 "_e_parabola_peak", "_e_kink_root", "_e_phase", "_e_solve")


# ==========================================================================
# Models and the engine builder
# ==========================================================================
@dataclass(frozen=True)
class BatchModel:
    """A two-phase separation model in the form the batch engine compiles.

    All functions must be numba-compilable (plain functions are compiled with
    ``numba.njit``); states and parameters are 1-D float64 arrays.

    Parameters
    ----------
    name : str
        Identifier (used in cache file names: letters, digits, underscore).
    n_phase1, n_phase2 : int
        Number of states of phase 1 and phase 2.
    columns : tuple of str
        Names of the values ``headline`` writes, in order.
    init1 : callable
        ``init1(P, y)`` fills the phase-1 state at t = 0.
    rhs1, rhs2 : callable
        ``rhs(t, y, P, dy)`` fills the derivatives.
    event1, event2 : callable
        ``event(t, y, P) -> float``; a phase ends where it changes sign
        (front-, rear-shoe release).
    to2 : callable
        ``to2(t, y1, P, y2)`` fills the phase-2 state from phase 1's final one.
    stall1, stall2 : callable or None
        ``stall(t, y, P) -> float``; if it falls through zero before the
        phase's event, the case is flagged as stalled (status 3 or 13).
    switch1, switch2 : callable or None
        ``switch(t, y, P, out)`` fills ``n_switch`` functions whose sign
        changes are kinks of the right-hand side (the shoe forces inside
        Eq. 26's |f|); used to aim a rejected step at the kink.
    first_step : float or None
        First step of each phase, s; None: solve_ivp's heuristic (Hairer's),
        which starts far too small when states begin at zero with a tiny
        ``atol`` (s, roll, work here) and then needs ~5 steps to grow.
    obs1, obs2 : callable or None
        ``obs(t, y, P, out)`` fills the ``n_obs`` observables whose maximum over
        the phase is wanted (friction, tip-off moment, ...).
    n_obs1, n_obs2 : int
        Number of observables of each phase.
    headline : callable
        ``headline(t1, y1_end, y2_start, t2, y2_end, peaks1, peaks2, P, out)``
        fills one output row (``len(columns)`` values).
    sources : tuple of str
        Files whose content the compiled engine depends on (fingerprinted).
    param_names : tuple of str
        Layout of the parameter vector (for error messages and documentation).
    """

    name: str
    n_phase1: int
    n_phase2: int
    columns: tuple
    init1: Callable
    rhs1: Callable
    event1: Callable
    to2: Callable
    rhs2: Callable
    event2: Callable
    headline: Callable
    obs1: Callable | None = None
    obs2: Callable | None = None
    n_obs1: int = 0
    n_obs2: int = 0
    stall1: Callable | None = None
    stall2: Callable | None = None
    switch1: Callable | None = None
    switch2: Callable | None = None
    n_switch1: int = 0
    n_switch2: int = 0
    first_step: float | None = None
    sources: tuple = ()
    param_names: tuple = ()


def _noop_obs(t, y, P, out):
    pass


def _never_stall(t, y, P):
    return 1.0


@dataclass
class BatchOutput:
    """Raw engine output for a parameter batch.

    Attributes
    ----------
    columns : tuple of str
        Column names of ``data``.
    data : ndarray, shape (n_cases, n_columns)
        One row per case; NaN where the case failed (see ``status``).
    status : ndarray of int, shape (n_cases,)
        0 = ok, else a code of :data:`STATUS_TEXT`.
    n_steps : ndarray of int, shape (n_cases,)
        Accepted integration steps, both phases.
    """

    columns: tuple
    data: np.ndarray
    status: np.ndarray
    n_steps: np.ndarray

    def column(self, key: str) -> np.ndarray:
        """Values of one column."""
        return self.data[:, self.columns.index(key)]


def _fingerprint(model: BatchModel) -> str:
    try:
        import numba
        version = numba.__version__
    except ImportError:  # pragma: no cover
        version = "no numba"
    h = hashlib.sha256()
    for path in (__file__,) + tuple(model.sources):
        with open(path, "rb") as fh:
            h.update(fh.read())
    h.update(version.encode())
    h.update(np.__version__.encode())
    h.update(model.name.encode())
    # settings frozen into the machine code as constants
    h.update(repr((model.n_phase1, model.n_phase2, model.n_obs1, model.n_obs2,
                   model.n_switch1, model.n_switch2, model.first_step,
                   tuple(model.columns))).encode())
    return h.hexdigest()[:12]


def _jit(fn, default=_noop_obs):
    import numba

    if fn is None:
        fn = default
    if hasattr(fn, "py_func"):  # already a numba dispatcher
        return fn
    return numba.njit(error_model="numpy")(fn)


class BatchEngine:
    """The batch integrator of one :class:`BatchModel`.

    Built lazily: the first :meth:`solve` (or :meth:`compile`) compiles or
    loads from numba's cache.  The build is thread-safe and the compiled
    function releases the GIL, so a ``ThreadPoolExecutor`` runs chunks on
    several cores.

    Parameters
    ----------
    model : BatchModel
    compiled : bool
        False runs the very same engine functions as plain Python (no numba,
        no compile; ~1000x slower): for checking the algorithm on small
        problems, and the fallback when numba is missing.
    """

    def __init__(self, model: BatchModel, compiled: bool | None = None):
        self.model = model
        if compiled is None:
            try:
                import numba  # noqa: F401
                compiled = True
            except ImportError:  # pragma: no cover
                compiled = False
        self.compiled = bool(compiled)
        self._solve = None
        self._lock = threading.Lock()
        self.compile_seconds = None

    def _namespace_for(self, compiled=True):
        """Globals of the engine functions bound to this model; with
        ``compiled=False`` the engine functions stay plain Python."""
        m = self.model
        fp = _fingerprint(m)
        g = dict(globals())
        jit = _jit if compiled else (lambda fn, default=_noop_obs: default if fn is None else
                                     getattr(fn, "py_func", fn))
        g.update(
            _m_init1=jit(m.init1), _m_rhs1=jit(m.rhs1), _m_event1=jit(m.event1),
            _m_to2=jit(m.to2), _m_rhs2=jit(m.rhs2), _m_event2=jit(m.event2),
            _m_obs1=jit(m.obs1), _m_obs2=jit(m.obs2), _m_headline=jit(m.headline),
            _m_stall1=jit(m.stall1, _never_stall), _m_stall2=jit(m.stall2, _never_stall),
            _m_switch1=jit(m.switch1), _m_switch2=jit(m.switch2),
            _M_NSW1=int(m.n_switch1 if m.switch1 is not None else 0),
            _M_NSW2=int(m.n_switch2 if m.switch2 is not None else 0),
            _M_N1=int(m.n_phase1), _M_N2=int(m.n_phase2),
            _M_NOBS1=int(m.n_obs1 if m.obs1 is not None else 0),
            _M_NOBS2=int(m.n_obs2 if m.obs2 is not None else 0),
            _M_NOUT=len(m.columns),
            _M_FIRST_STEP=float(m.first_step or 0.0),
        )
        prefix = f"engine_{m.name}_{fp}"
        for name in _ENGINE_FUNCS:
            src = globals()[name]
            fn = types.FunctionType(src.__code__, g, name, src.__defaults__, None)
            fn.__qualname__ = f"{prefix}.{name}"
            fn.__module__ = __name__
            fn.__doc__ = src.__doc__
            if compiled:
                import numba

                fn = numba.njit(cache=True, nogil=True, error_model="numpy",
                                fastmath=_FASTMATH)(fn)
            g[name] = fn
        return g, fp

    def _build(self):
        g, fp = self._namespace_for(compiled=self.compiled)
        disp = g["_e_solve"]
        self._namespace = g
        if self.compiled:
            _prune_stale_cache(disp, self.model.name, fp)
        return disp

    def compile(self) -> float:
        """Build (compile or load from cache) now; returns the seconds it took."""
        with self._lock:
            if self._solve is None:
                t0 = time.perf_counter()
                disp = self._build()
                n = self.model
                P = np.zeros((max(len(n.param_names), 1), 0))
                out = np.empty((0, len(n.columns)))
                disp(P, DEFAULT_RTOL, DEFAULT_ATOL, DEFAULT_T_MAX, True, out,
                     np.empty(0, np.int64), np.empty(0, np.int64))
                self._solve = disp
                self.compile_seconds = time.perf_counter() - t0
        return self.compile_seconds

    def solve(self, P, *, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, t_max=DEFAULT_T_MAX,
              refine_peaks=True) -> BatchOutput:
        """Integrate every column of ``P``.

        Parameters
        ----------
        P : array_like, shape (n_params, n_cases)
            Parameter vectors, one column per case.
        rtol, atol : float
            DOP853 tolerances (as ``solve_ivp``'s, scalar ``atol``).
        t_max : float
            Bound on each phase's duration, s.
        refine_peaks : bool
            Refine phase maxima between steps (else: maxima of step samples).

        Returns
        -------
        BatchOutput
        """
        P = np.ascontiguousarray(np.asarray(P, dtype=np.float64))
        if P.ndim == 1:
            P = P[:, None]
        if P.ndim != 2:
            raise InputError("P", P.shape, "must be (n_params, n_cases)")
        npar = len(self.model.param_names)
        if npar and P.shape[0] != npar:
            raise InputError("P", P.shape, f"must have {npar} rows ({', '.join(self.model.param_names)})")
        for name, val in (("rtol", rtol), ("atol", atol)):
            if not (float(val) > 0.0 and math.isfinite(float(val))):
                raise InputError(name, val, "must be a finite number > 0")
        if not (float(t_max) > 0.0):
            raise InputError("t_max", t_max, "must be > 0 s")
        self.compile()
        n = P.shape[1]
        out = np.empty((n, len(self.model.columns)))
        status = np.zeros(n, np.int64)
        steps = np.zeros(n, np.int64)
        self._solve(P, float(rtol), float(atol), float(t_max), bool(refine_peaks), out,
                    status, steps)
        return BatchOutput(tuple(self.model.columns), out, status, steps)


def _prune_stale_cache(disp, name, fp):
    """Remove numba cache files of older builds of the same model."""
    try:
        path = disp.stats.cache_path
    except Exception:  # pragma: no cover
        return
    if not path or not os.path.isdir(path):
        return
    stem = os.path.splitext(os.path.basename(__file__))[0]
    for f in glob.glob(os.path.join(path, f"{stem}.engine_{name}_*")):
        if f"engine_{name}_{fp}." not in os.path.basename(f):
            try:
                os.remove(f)
            except OSError:
                pass


_ENGINES: dict = {}
_ENGINES_LOCK = threading.Lock()


def get_engine(model: BatchModel | str = "corrected") -> BatchEngine:
    """The (process-wide, lazily built) engine of a model.

    Parameters
    ----------
    model : BatchModel or {"corrected"}
        A model, or the name of a built-in one.
    """
    if isinstance(model, str):
        if model not in _BUILTIN:
            raise InputError("model", model,
                             f"the batch engine has: {', '.join(sorted(_BUILTIN))}")
        model = _BUILTIN[model]()
    with _ENGINES_LOCK:
        eng = _ENGINES.get(model.name)
        if eng is None or eng.model is not model and eng.model != model:
            eng = BatchEngine(model)
            _ENGINES[model.name] = eng
    return eng


# ==========================================================================
# The corrected model of stagesep_core.kernels
# ==========================================================================
from . import kernels as _kn  # noqa: E402



def _kernel(name):
    """Kernel ``name`` as the one-case path compiles it (shared, numba-cached)."""
    return _kn.compiled(name)


_I_P, _I_Q, _I_R, _I_S, _I_DX, _I_ROLL, _I_WORK = range(7)


def _c_init1(P, y):
    y[0] = P[_kn.P0]
    y[1] = P[_kn.Q0]
    y[2] = P[_kn.R0]
    y[3] = 0.0
    y[4] = P[_kn.DX0]
    y[5] = 0.0
    y[6] = 0.0


def _c_rhs1(t, y, P, dy):
    d = _k_c_phase1_rhs(t, y, P)
    for i in range(7):
        dy[i] = d[i]


def _c_event1(t, y, P):
    return _k_front_release(t, y, P)


def _c_to2(t, y1, P, y2):
    z = _k_phase1_to_phase2(y1)
    for i in range(13):
        y2[i] = z[i]


def _c_rhs2(t, y, P, dy):
    d = _k_c_phase2_rhs(t, y, P)
    for i in range(13):
        dy[i] = d[i]


def _c_event2(t, y, P):
    return _k_rear_release(t, y, P)


def _c_stall1(t, y, P):
    return y[4]          # Δẋ: sliding stops (simulate's phase-1 stall event)


def _c_stall2(t, y, P):
    return y[6]          # Δẋ in phase 2


def _c_switch1(t, y, P, out):
    # the four shoe forces: kinks of μ(|f1| + |f2| + |g1| + |g2|), Eq. (26)
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = _k_combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = _k_corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P)
    out[0] = f1
    out[1] = f2
    out[2] = g1
    out[3] = g2


def _c_switch2(t, y, P, out):
    f1, g1 = _k_corrected_phase2_forces(y, P)
    out[0] = f1
    out[1] = g1


def _c_obs1(t, y, P, out):
    # friction force of phase 1, Eq. (26)
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = _k_combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = _k_corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P)
    out[0] = _k_friction_force(P[_kn.MU], f1, f2, g1, g2)      # Eq. (26)


def _c_obs2(t, y, P, out):
    # upper lateral rate, friction, tip-off moment of phase 2
    f1, g1 = _k_corrected_phase2_forces(y, P)
    out[0] = _k_lateral_rate(y[1], y[2])
    out[1] = _k_friction_force(P[_kn.MU], f1, 0.0, g1, 0.0)    # Eq. (26), f2 = g2 = 0
    out[2] = _k_tipoff_moment(f1, g1, P)                      # Eq. (61)


_DEG = 180.0 / math.pi
#: First step of each phase of the corrected model, s (the steps settle near
#: 0.01-0.02 s at rtol 1e-8; a too large first step is merely rejected).
_C_FIRST_STEP = 2e-3


def _c_headline(t1, y1e, y2s, t2, y2e, pk1, pk2, P, out):
    # Same definitions as stagesep_core.result.SeparationResult.summary().
    out[0] = t1
    out[1] = t2
    out[2] = (y2e[7] - y2s[7]) * _DEG
    out[3] = _k_lateral_rate(y2s[1], y2s[2]) * _DEG
    out[4] = pk2[0] * _DEG
    lat = _k_lateral_rate(y2e[1], y2e[2])
    out[5] = lat * _DEG
    out[6] = _k_lateral_rate(y2e[3], y2e[4]) * _DEG
    out[7] = _k_relative_angle(y2e[8], y2e[9]) * _DEG
    dx0 = P[_kn.DX0]
    out[8] = 100.0 * (dx0 - y2e[6]) / dx0
    out[9] = pk1[0]
    out[10] = pk2[1]
    out[11] = pk2[2]
    out[12] = _k_coning_angle(y2e[0], y2e[1], y2e[2], P) * _DEG   # Eq. (60)


def corrected_model() -> BatchModel:
    """The ``corrected`` reduced model (``stagesep_core.kernels``) as a :class:`BatchModel`.

    Output columns are :data:`stagesep_core.result.HEADLINE_KEYS`.
    """
    from .result import HEADLINE_KEYS

    g = globals()
    g["_k_c_phase1_rhs"] = _kernel("corrected_phase1_rhs")
    g["_k_c_phase2_rhs"] = _kernel("corrected_phase2_rhs")
    g["_k_front_release"] = _kernel("front_release")
    g["_k_rear_release"] = _kernel("rear_release")
    g["_k_phase1_to_phase2"] = _kernel("phase1_to_phase2")
    g["_k_combined_body_rates"] = _kernel("combined_body_rates")
    g["_k_corrected_phase1_forces"] = _kernel("corrected_phase1_forces")
    g["_k_corrected_phase2_forces"] = _kernel("corrected_phase2_forces")
    for name in ("friction_force", "lateral_rate", "tipoff_moment", "relative_angle", "coning_angle"):
        g["_k_" + name] = _kernel(name)
    if len(_kn.PHASE1_STATES) != 7 or len(_kn.PHASE2_STATES) != 13:
        raise RuntimeError("stagesep_core.kernels state layout changed; update batch.py")
    return BatchModel(
        name="corrected",
        n_phase1=len(_kn.PHASE1_STATES), n_phase2=len(_kn.PHASE2_STATES),
        columns=tuple(HEADLINE_KEYS),
        init1=_c_init1, rhs1=_c_rhs1, event1=_c_event1, to2=_c_to2,
        rhs2=_c_rhs2, event2=_c_event2,
        obs1=_c_obs1, n_obs1=1, obs2=_c_obs2, n_obs2=3,
        stall1=_c_stall1, stall2=_c_stall2,
        switch1=_c_switch1, n_switch1=4, switch2=_c_switch2, n_switch2=2,
        first_step=_C_FIRST_STEP,
        headline=_c_headline,
        sources=(inspect.getfile(_kn),),
        param_names=tuple(_kn.PARAM_NAMES),
    )


_BUILTIN = {"corrected": corrected_model}
_CORRECTED = None


def params_for(vehicles: Sequence) -> np.ndarray:
    """Parameter array (n_params, n_cases) of vehicles, layout ``kernels.PARAM_NAMES``."""
    vehicles = list(vehicles)
    if not vehicles:
        return np.zeros((len(_kn.PARAM_NAMES), 0))
    return _kn.params_batch(vehicles)


def simulate_batch(vehicles_or_params, model: str = "corrected", **options) -> BatchOutput:
    """Headline numbers of many cases with the batch engine.

    Parameters
    ----------
    vehicles_or_params : sequence of Vehicle, or ndarray (n_params, n_cases)
        The cases.
    model : {"corrected"}
        Model (the batch engine has the corrected model).
    **options
        ``rtol``, ``atol``, ``t_max``, ``refine_peaks`` of :meth:`BatchEngine.solve`.

    Returns
    -------
    BatchOutput
        Columns :data:`stagesep_core.result.HEADLINE_KEYS`.
    """
    global _CORRECTED
    if isinstance(vehicles_or_params, np.ndarray):
        P = vehicles_or_params
    else:
        P = params_for(vehicles_or_params)
    if model != "corrected":
        raise InputError("model", model, "the batch engine has: corrected")
    if _CORRECTED is None:
        _CORRECTED = get_engine("corrected")
    return _CORRECTED.solve(P, **options)
