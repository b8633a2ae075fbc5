"""Maxima of observables over a phase, of the continuous solution (not of samples).

The step pair with the highest parabolic estimate of the peak is re-taken
from its stored start for its dense output, which Brent's bounded method (the
algorithm of ``scipy.optimize.fminbound``) then maximizes.
"""

from __future__ import annotations

import numpy as np

from .dense import dense_eval, step_dense
from .jumps import copy_sides, set_sides
from .plugin import N_JUMP, model_obs
from .tableau import GOLD, PEAK_BOTH, PEAK_EDGE, PEAK_XTOL, SQRT_EPS

# Bracket of each observable's best peak candidate: columns of ``brt`` (times,
# values), rows of ``bry`` (the states and derivatives the steps start from) and of
# ``brs`` (the jumps' sides the steps were taken with, :mod:`.jumps`: a step is re-taken
# on its own branch).
BR_BEST, BR_LO, BR_MID, BR_HI, BR_TS, BR_G, BR_SMAX = range(7)
N_BRT = 7
BY_YLO, BY_FLO, BY_YMID, BY_FMID = range(4)


def obs_at(phase, j, tau, t0, y0, F, t1, P, yv, ov):
    """Observable j at tau in [t0, t1], on the dense output F of that step."""
    dense_eval(F, y0, (tau - t0) / (t1 - t0), yv)
    model_obs(phase, tau, yv, P, ov)
    return ov[j]


def parabola_peak(ta, ga, tb, gb, tc, gc):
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


def refine_max(phase, j, t0, y0, F, t1, t_end, edge, g_edge, P, yv, ov):
    """Maximum of observable j over [t0, t_end], part of the step [t0, t1]
    with dense output F: Brent's bounded method (the algorithm of
    scipy.optimize.fminbound) on u = t - t0.  ``edge`` = 1 (2): the candidate
    is the sample at t0 (t_end), of value g_edge; if the observable falls
    away from it, that is the maximum."""
    width = t_end - t0
    if width <= 0.0:
        return -np.inf
    if edge != 0:
        inner = t0 + PEAK_EDGE * width if edge == 1 else t_end - PEAK_EDGE * width
        if obs_at(phase, j, inner, t0, y0, F, t1, P, yv, ov) <= g_edge:
            return g_edge
    xatol = PEAK_XTOL * width
    a = 0.0
    b = width
    fulc = a + GOLD * (b - a)
    nfc = fulc
    xf = fulc
    rat = 0.0
    e = 0.0
    x = xf
    fx = -obs_at(phase, j, t0 + x, t0, y0, F, t1, P, yv, ov)
    ffulc = fx
    fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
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
            rat = GOLD * e
        si = 1.0 if rat >= 0.0 else -1.0
        x = xf + si * max(abs(rat), tol1)
        fu = -obs_at(phase, j, t0 + x, t0, y0, F, t1, P, yv, ov)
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
        tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= 100:
            break
    return -fx


def new_brackets(nobs, n, ob):
    """Empty brackets (nobs × N_BRT, nobs × 4 × n, nobs × 2 × N_JUMP); the phase's first
    sample ``ob`` as maxima."""
    brt = np.zeros((max(nobs, 1), N_BRT))
    bry = np.zeros((max(nobs, 1), 4, n))
    brs = np.zeros((max(nobs, 1), 2, max(N_JUMP, 1)))
    for j in range(nobs):
        brt[j, BR_BEST] = -np.inf
        brt[j, BR_SMAX] = ob[j]
    return brt, bry, brs


def keep_sides(brs, j, sda, sdb):
    """Store the sides of a bracket's two steps (from a, from b) in row j of ``brs``."""
    for k in range(N_JUMP):
        brs[j, 0, k] = sda[k]
        brs[j, 1, k] = sdb[k]


def track_peaks(nobs, have_a, ta, ya, fa, oa, t, y, f, ob, t_new, oc, brt, bry, sda, sdb, brs):
    """After an accepted step to (t_new, oc): keep, per observable, the sample pair
    whose parabola through (a, b, c) has the highest vertex (its bracket [a, b, c];
    ``sda``, ``sdb``: the jumps' sides of the steps from a and from b)."""
    n = y.shape[0]
    for j in range(nobs):
        if oc[j] > brt[j, BR_SMAX]:
            brt[j, BR_SMAX] = oc[j]
        if have_a:
            score, ts = parabola_peak(ta, oa[j], t, ob[j], t_new, oc[j])
        else:
            score = ob[j]
            ts = t
        if score > brt[j, BR_BEST]:
            brt[j, BR_BEST] = score
            brt[j, BR_TS] = ts
            brt[j, BR_G] = ob[j]
            brt[j, BR_MID] = t
            brt[j, BR_HI] = t_new
            keep_sides(brs, j, sda if have_a else sdb, sdb)
            for i in range(n):
                bry[j, BY_YMID, i] = y[i]
                bry[j, BY_FMID, i] = f[i]
            if have_a:
                brt[j, BR_LO] = ta
                for i in range(n):
                    bry[j, BY_YLO, i] = ya[i]
                    bry[j, BY_FLO, i] = fa[i]
            else:
                brt[j, BR_LO] = t
                for i in range(n):
                    bry[j, BY_YLO, i] = y[i]
                    bry[j, BY_FLO, i] = f[i]


def close_brackets(nobs, have_a, ta, ya, fa, t, y, f, ob, brt, bry, sda, brs):
    """The last sample (the event point) as a boundary candidate, bracket [a, b]
    (``sda``: the jumps' sides of the last step)."""
    n = y.shape[0]
    for j in range(nobs):
        if have_a and ob[j] > brt[j, BR_BEST]:
            brt[j, BR_BEST] = ob[j]
            brt[j, BR_TS] = t
            brt[j, BR_G] = ob[j]
            brt[j, BR_LO] = ta
            brt[j, BR_MID] = t
            brt[j, BR_HI] = t
            keep_sides(brs, j, sda, sda)
            for i in range(n):
                bry[j, BY_YLO, i] = ya[i]
                bry[j, BY_FLO, i] = fa[i]
                bry[j, BY_YMID, i] = y[i]
                bry[j, BY_FMID, i] = f[i]


def refine_peaks(phase, nobs, refine, brt, bry, brs, ev_t0, ev_t1, t_end, y_ev0, F_ev, P, K,
                 ytmp, yv, fv, ov, peaks):
    """Each maximum refined on the step(s) of its bracket [lo, mid, hi] that hold the
    parabola's vertex (both when it is near mid); fills ``peaks``.

    The event step [ev_t0, ev_t1] (cut at t_end, starting from y_ev0) has its dense
    output F_ev already; other steps are re-taken, and two dense outputs are cached
    because observables often peak in the same step.  Each step is re-taken with the
    jumps' sides it was taken with (``brs``); P's own are restored at the end.
    """
    n = ytmp.shape[0]
    F = np.empty((7, n))
    F2 = np.empty((7, n))
    ca0 = np.nan                       # two cached dense outputs: F on [ca0, ca1],
    ca1 = np.nan                       # F2 on [cb0, cb1]; `use_a` picks the next slot
    cb0 = np.nan
    cb1 = np.nan
    use_a = True
    final = np.empty(max(N_JUMP, 1))
    copy_sides(P, final)
    for j in range(nobs):
        pk = brt[j, BR_SMAX]
        if refine:
            lo = brt[j, BR_LO]
            mid = brt[j, BR_MID]
            hi = brt[j, BR_HI]
            ts = brt[j, BR_TS]
            near = PEAK_BOTH * max(mid - lo, hi - mid)
            for half in range(2):
                if half == 0:
                    if not (mid > lo and ts < mid + near):
                        continue
                    s0, s1, edge, row_y, row_f = lo, mid, 2 if hi == mid else 0, BY_YLO, BY_FLO
                else:
                    if not (hi > mid and ts > mid - near):
                        continue
                    s0, s1, edge, row_y, row_f = mid, hi, 1 if lo == mid else 0, BY_YMID, BY_FMID
                set_sides(P, brs[j, half])
                if s0 == ev_t0 and s1 == t_end:        # the event step: its dense output exists
                    v = refine_max(phase, j, s0, y_ev0, F_ev, ev_t1, s1, edge, brt[j, BR_G],
                                   P, yv, ov)
                else:
                    if s0 == ca0 and s1 == ca1:
                        Fs = F
                    elif s0 == cb0 and s1 == cb1:
                        Fs = F2
                    else:
                        Fs = F if use_a else F2
                        step_dense(phase, s0, bry[j, row_y], bry[j, row_f], s1, P, K, ytmp, yv,
                                   fv, Fs)
                        if use_a:
                            ca0 = s0
                            ca1 = s1
                        else:
                            cb0 = s0
                            cb1 = s1
                        use_a = not use_a
                    v = refine_max(phase, j, s0, bry[j, row_y], Fs, s1, s1, edge, brt[j, BR_G],
                                   P, yv, ov)
                if v > pk:
                    pk = v
        peaks[j] = pk
    set_sides(P, final)
