"""The ``exact`` model's outputs (histories) and its one-case object (split from :mod:`.exact`).

:class:`ExactModel` holds one vehicle's parameter vector and gives the one-case path
(:mod:`stagesep_core.runs.simulate`) the right-hand sides, hand-offs, events and output columns.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .exact import (KANE_WORK, PHASE1_SIZE, PHASE2_SIZE, W_C, W_I1, W_RHO, W_SHOE, W_TAU, W_V1,
                    W_W1, aft_end_phase2, front_release, initial_state, kane, phase1_rhs,
                    phase1_to_phase2, phase2_rhs, phase2_to_free_state, quat_to_matrix,
                    rear_release, spring_extensions, spring_work_rails, stall)
from .exact_free import (FREE_SIZE, aft_end_exit, aft_end_free, free_rhs, gap_and_speed,
                         spring_work_free, watch_end, watch_outcome)
from .params import (AFT_END, EY1, EY2, EZ1, EZ2, IXX1, IXX2, IXY1, IXY2, IXZ1, IXZ2, IYY1,
                     IYY2, IYZ1, IYZ2, IZZ1, IZZ2, L1, L30, LOWER_THRUST0, M1, M2, N_SPRINGS,
                     SPACING, THRUST, THRUST_T, UPPER_THRUST0, params_from_vehicle)
from .separation_forces import spring_end

__all__ = ["ExactModel", "OUT_NAMES"]


#: Output columns of :func:`_outputs`.
OUT_NAMES = ("p1", "q1", "r1", "p2", "q2", "r2", "f1", "f2", "g1", "g2", "friction",
             "dx", "l3", "relative_angle", "roll", "energy", "friction_work",
             "hx", "hy", "hz", "constraint_residual",
             "h1x", "h1y", "h1z", "aft_axial", "aft_excursion", "aft_circle_max",
             "spring_work", "watch_gap", "watch_gap_speed")


@njit
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


@njit
def _inertia1(prm):
    """Upper-stage inertia matrix in its body axes, Eq. (2) convention (−products off the diagonal)."""
    return np.array([[prm[IXX1], -prm[IXY1], -prm[IXZ1]], [-prm[IXY1], prm[IYY1], -prm[IYZ1]],
                     [-prm[IXZ1], -prm[IYZ1], prm[IZZ1]]])


@njit
def _inertia2(prm):
    """Lower-stage inertia matrix in its body axes, Eq. (2) convention (−products off the diagonal)."""
    return np.array([[prm[IXX2], -prm[IXY2], -prm[IXZ2]], [-prm[IXY2], prm[IYY2], -prm[IYZ2]],
                     [-prm[IXZ2], -prm[IYZ2], prm[IZZ2]]])


@njit
def _energy_h(v1, w1, i1, v2, w2, i2, rho, m1, m2):
    """Kinetic energy about the system c.g. and angular momentum about it."""
    mt = m1 + m2
    vcm = (m1 * v1 + m2 * v2) / mt
    t = 0.5 * (m1 * v1 @ v1 + m2 * v2 @ v2 + w1 @ (i1 @ w1) + w2 @ (i2 @ w2))
    h = i1 @ w1 + i2 @ w2 + (m1 * m2 / mt) * _cross(rho, v1 - v2)
    return t - 0.5 * mt * vcm @ vcm, h


@njit
def _outputs(Y, phase, prm, ts):
    """Output columns :data:`OUT_NAMES` for each sample (column) of ``Y``."""
    n = Y.shape[1]
    out = np.zeros((len(OUT_NAMES), n))
    ex = np.array([1.0, 0.0, 0.0])
    i1b, i2 = _inertia1(prm), _inertia2(prm)
    m1, m2 = prm[M1], prm[M2]
    e1 = np.array([0.0, prm[EY1], prm[EZ1]])
    e2 = np.array([0.0, prm[EY2], prm[EZ2]])
    geometry = prm[AFT_END] == prm[AFT_END]
    wk = np.empty(KANE_WORK)
    for j in range(n):
        y = Y[:, j].copy()
        if phase == 3:
            c1, c2 = quat_to_matrix(y[0:4]), quat_to_matrix(y[10:14])
            w1b, w2b = y[7:10], y[17:20]
            v1i, v2i = c1 @ y[4:7], c2 @ y[14:17]
            w1i, w2i = c1 @ w1b, c2 @ w2b
            i1i = c1 @ i1b @ c1.T
            e, h = _energy_h(v1i, w1i, i1i, v2i, w2i, c2 @ i2 @ c2.T, y[20:23].copy(), m1, m2)
            # Rear-shoe station along, and speed relative to, the lower stage's axis.
            arm = c1 @ (prm[L1] * ex + e1)
            d = c2.T @ (y[20:23] - arm) + e2
            dv = c2.T @ (v1i + _cross(w1i, -arm) - v2i) - _cross(w2b.copy(), d - e2)
            cosang = min(1.0, max(-1.0, c1[0, 0] * c2[0, 0] + c1[1, 0] * c2[1, 0] + c1[2, 0] * c2[2, 0]))
            out[0:3, j] = w1b
            out[3:6, j] = w2b
            out[11, j], out[12, j] = dv[0], d[0]
            out[13, j] = math.acos(cosang)
            out[14, j], out[15, j], out[16, j] = y[23], e, y[24]
            out[17:20, j] = h
            out[21:24, j] = i1i @ w1i
            if geometry:
                out[24, j], out[25, j], out[26, j] = aft_end_free(y, prm)
            out[27, j] = spring_work_free(ts[j], y, prm)
            out[28, j], out[29, j] = gap_and_speed(y, prm)      # the recontact watch's gap
            continue
        kane(y, phase, prm, wk, ts[j])
        shoe, tau = wk[W_SHOE:W_SHOE + 4], wk[W_TAU]
        c = wk[W_C:W_C + 9].copy().reshape((3, 3))
        rho, v1, w1 = wk[W_RHO:W_RHO + 3].copy(), wk[W_V1:W_V1 + 3].copy(), wk[W_W1:W_W1 + 3].copy()
        i1 = wk[W_I1:W_I1 + 9].copy().reshape((3, 3))
        v2, w2, s, ds = y[4:7].copy(), y[7:10].copy(), y[10], y[11]
        c2 = quat_to_matrix(y[0:4])
        w1b = c.T @ w1
        e, h = _energy_h(v1, w1, i1, v2, w2, i2, rho, m1, m2)
        # Residual: lateral velocity of each shoe in contact relative to its rail
        # point, from the bodies' own velocities (shoes and rails on the geometric axes).
        rail_v = v2 + _cross(w2, (prm[L30] + s) * ex - e2) + ds * ex
        shoe_v = v1 + _cross(w1, -(c @ (prm[L1] * ex + e1)))
        resid = max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2]))
        if phase == 1:
            rail_v = v2 + _cross(w2, (prm[L30] + prm[SPACING] + s) * ex - e2) + ds * ex
            shoe_v = v1 + _cross(w1, -(c @ ((prm[L1] - prm[SPACING]) * ex + e1)))
            resid = max(resid, max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2])))
            rel, roll, work = 0.0, y[12], y[13]
        else:
            rel, roll, work = math.acos(min(1.0, c[0, 0])), y[16], y[17]
        out[0:3, j] = w1b
        out[3:6, j] = w2
        out[6:10, j] = shoe
        out[10, j], out[11, j], out[12, j] = tau, ds, prm[L30] + s
        out[13, j], out[14, j], out[15, j], out[16, j] = rel, roll, e, work
        out[17:20, j] = c2 @ h
        out[20, j] = resid
        out[21:24, j] = c2 @ (i1 @ w1)
        if geometry:
            out[24, j], out[25, j], out[26, j] = aft_end_phase2(wk, s, prm)
        out[27, j] = spring_work_rails(wk, prm)
        out[28, j], out[29, j] = math.nan, math.nan
    return out


class ExactModel:
    """Right-hand sides, hand-offs, events and outputs of the exact model for one vehicle."""

    def __init__(self, vehicle):
        self.vehicle = vehicle
        self.prm = params_from_vehicle(vehicle)

    def initial_state(self):
        """t = 0: see :func:`initial_state`."""
        y = np.empty(PHASE1_SIZE)
        initial_state(self.prm, y)
        return y

    def phase1_rhs(self, t, y):
        """All shoes on the rails: generalized speeds [v2, ω2, ṡ]."""
        return phase1_rhs(y, self.prm, t)

    def phase2_rhs(self, t, y):
        """Rear shoes only: generalized speeds [v2, ω2, ṡ, β̇, γ̇]."""
        return phase2_rhs(y, self.prm, t)

    def free_rhs(self, t, z):
        """Free flight: each stage torque-free."""
        return free_rhs(z, self.prm, t)

    # ------------------------------------------------------------ hand-offs
    def phase1_to_phase2(self, y):
        """Front-shoe release: see :func:`phase1_to_phase2`."""
        z = np.empty(PHASE2_SIZE)
        phase1_to_phase2(0.0, y, self.prm, z)
        return z

    def phase2_to_free(self, y):
        """Rear-shoe release: see :func:`phase2_to_free_state`."""
        z = np.empty(FREE_SIZE)
        phase2_to_free_state(0.0, np.ascontiguousarray(y, dtype=float), self.prm, z)
        return z

    def aft_end_exit(self, t, z):
        """Free-flight event: the aft end passes the lower stage's forward end (rising)."""
        return aft_end_exit(t, z, self.prm)

    def kink_functions(self, phase):
        """Functions ``g(t, y)`` of phase ``phase`` that cross 0 where the separation forces
        jump or kink: each spring's end of stroke (e* − e), each thrust-table knot (issue 16)."""
        from .params import SPRING0  # noqa: F401 (layout documented there)

        P = self.prm
        out = []
        for k in range(int(P[N_SPRINGS])):
            end = (lambda t, y, k=k: float(spring_end(P, k) - spring_extensions(
                t, np.ascontiguousarray(y, dtype=float), phase, P)[k]))
            end.ends_separation = True       # the separation is complete after the last one
            out.append(end)
        for base in (LOWER_THRUST0, UPPER_THRUST0):
            for j in range(int(P[base + THRUST.n])):
                knot = P[base + THRUST_T + j] + P[base + THRUST.time_shift]
                out.append(lambda t, y, knot=knot: t - knot)
        return out

    def watch_end(self, t, z, exited, stop_at_exit):
        """Free-flight event with a separation system: see :func:`watch_end`."""
        return watch_end(t, np.ascontiguousarray(z, dtype=float), self.prm, exited, stop_at_exit)

    def watch_outcome(self, t, z, exited):
        """How the recontact watch ended: see :func:`watch_outcome`."""
        return int(watch_outcome(t, np.ascontiguousarray(z, dtype=float), self.prm, exited))

    def gap_speed(self, z):
        """The recontact watch's gap rate (its point's axial speed), ft/s."""
        return float(gap_and_speed(np.ascontiguousarray(z, dtype=float), self.prm)[1])

    # ----------------------------------------------------------------- events
    def front_release(self, t, y):
        """Phase-1 event: front shoes reach the rail end, s − phase1_travel (rising)."""
        return front_release(t, y, self.prm)

    def rear_release(self, t, y):
        """Phase-2 event: rear shoes reach the rail end, s − (travel + spacing) (rising)."""
        return rear_release(t, y, self.prm)

    def stall(self, t, y):
        """Event: the sliding stops (binding), Δẋ = 0 (falling)."""
        return stall(t, y, self.prm)

    # ---------------------------------------------------------------- outputs
    def outputs(self, Y, phase, t=None):
        """Histories at the samples (columns) of ``Y``: dict of arrays.

        ``angular_momentum`` is about the system c.g. in inertial axes, shape (n, 3);
        ``upper_angular_momentum`` the upper stage's about its own c.g., inertial axes;
        ``aft_*`` the aft end's axial station, radial excursion and the aft-end circle's
        largest distance from the lower stage's geometric axis (NaN without the geometry).
        """
        Y = np.ascontiguousarray(Y, dtype=float)
        ts = np.zeros(Y.shape[1]) if t is None else np.ascontiguousarray(np.broadcast_to(
            np.asarray(t, dtype=float), (Y.shape[1],)))
        out = _outputs(Y, phase, self.prm, ts)
        d = {name: out[i] for i, name in enumerate(OUT_NAMES)}
        d["angular_momentum"] = np.stack([d.pop("hx"), d.pop("hy"), d.pop("hz")], axis=1)
        d["upper_angular_momentum"] = np.stack([d.pop("h1x"), d.pop("h1y"), d.pop("h1z")], axis=1)
        if not self.vehicle.has_clearance_geometry:
            for k in ("aft_axial", "aft_excursion", "aft_circle_max"):
                d[k] = np.full(out.shape[1], np.nan)
        return d
