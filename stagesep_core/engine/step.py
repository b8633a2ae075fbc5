"""One Runge-Kutta step, its error norm and the initial step (scipy ``rk.py``'s).

Hairer, Nørsett & Wanner, *Solving ODEs I*, Sec. II.4 (step-size control) and
II.10 (DOP853); the code follows ``scipy.integrate._ivp.rk`` so that the batch
engine takes the steps solve_ivp would.
"""

from __future__ import annotations

import math

from .plugin import model_rhs
from .tableau import A, B, C, E3, E5, N_STAGES


def rk_step(phase, t, y, f, h, P, K, ytmp, y_new, f_new):
    # scipy.integrate._ivp.rk.rk_step with DOP853's tableau; the stage sums
    # run over contiguous rows of K and skip the tableau's zeros.
    n = y.shape[0]
    for i in range(n):
        K[0, i] = f[i]
    for s in range(1, N_STAGES):
        for i in range(n):
            ytmp[i] = 0.0
        for j in range(s):
            a = A[s, j]
            if a != 0.0:
                for i in range(n):
                    ytmp[i] += K[j, i] * a
        for i in range(n):
            ytmp[i] = y[i] + ytmp[i] * h
        model_rhs(phase, t + C[s] * h, ytmp, P, K[s])
    for i in range(n):
        y_new[i] = 0.0
    for j in range(N_STAGES):
        b = B[j]
        if b != 0.0:
            for i in range(n):
                y_new[i] += K[j, i] * b
    for i in range(n):
        y_new[i] = y[i] + h * y_new[i]
    model_rhs(phase, t + h, y_new, P, f_new)
    for i in range(n):
        K[N_STAGES, i] = f_new[i]


def error_norm(K, h, y, y_new, rtol, atol, w5, w3):
    # scipy DOP853._estimate_error_norm (w5, w3: work arrays of n).
    n = y.shape[0]
    for i in range(n):
        w5[i] = 0.0
        w3[i] = 0.0
    for j in range(N_STAGES + 1):
        c5 = E5[j]
        c3 = E3[j]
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


def initial_step(phase, t0, y0, f0, P, interval, rtol, atol, y1, f1):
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
    model_rhs(phase, t0 + h0, y1, P, f1)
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
