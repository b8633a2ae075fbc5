"""DOP853's 7th-order dense output of a step (scipy ``Dop853DenseOutput``)."""

from __future__ import annotations

from .plugin import model_rhs
from .step import rk_step
from .tableau import A_DENSE, C_DENSE, D_DENSE, N_STAGES


def dense_stages(phase, t, y, f, y_new, f_new, h, P, K, ytmp, F):
    """DOP853's 7th-order dense output of the step (t, y) -> (t + h, y_new)
    whose stages are in K[0:13]: three more stages, then the interpolant
    coefficients F (scipy DOP853._dense_output_impl)."""
    n = y.shape[0]
    for s3 in range(3):
        s = N_STAGES + 1 + s3
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * A_DENSE[s3, j]
            ytmp[i] = y[i] + acc * h
        model_rhs(phase, t + C_DENSE[s3] * h, ytmp, P, K[s])
    for i in range(n):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * f[i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + f[i])
        for r in range(4):
            acc = 0.0
            for j in range(N_STAGES + 4):
                acc += D_DENSE[r, j] * K[j, i]
            F[3 + r, i] = h * acc


def dense_eval(F, y_old, x, out):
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


def step_dense(phase, t0, y0, f0, t1, P, K, ytmp, yv, fv, F):
    """Dense output F of the step t0 -> t1, re-taken from its stored start
    (same inputs, same result as during the integration)."""
    rk_step(phase, t0, y0, f0, t1 - t0, P, K, ytmp, yv, fv)
    dense_stages(phase, t0, y0, f0, yv, fv, t1 - t0, P, K, ytmp, F)
