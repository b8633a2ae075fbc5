"""The ``exact`` model with compliant shoes (issue 27) as solve_ivp phases, and its outputs.

:func:`exact_phases` is the ``exact`` model's one-case adaptor: rigid shoes
(:class:`~.exact_case.ExactPhases`, unchanged) unless the vehicle gives
``[guide] shoe_stiffness``; then :class:`CompliantPhases`: phases 1-2 of
:mod:`.exact_compliant`, each shoe's contact switches as restart events (the driver flips
the shoe's mode there, so no step straddles an impact's corner), then the rigid model's
free flight.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from ..inputs.vehicle import Vehicle
from .exact import KANE_WORK, W_SHOE, initial_state, kane, phase1_to_phase2, quat_to_matrix
from .exact_case import ExactPhases
from .exact_compliant import (BETA, COMPLIANT_SIZE, CW_C, CW_ELASTIC, CW_FRICTION, CW_I1,
                              CW_PEN, CW_RHO, CW_SEP, CW_SHOE, CW_SIZE, CW_V1, CW_W1, CY, CZ,
                              DCY, DCZ, DS, IMPACTS, MODE_FRONT, MODE_REAR, ROLL, S, WORK,
                              compliant_kane, compliant_rhs, compliant_to_free,
                              front_station_gap, is_impact, preload_state, rear_station_gap,
                              switch_value)
from .exact_free import FREE_SIZE, circle_max_distance
from .exact_model import OUT_NAMES, ExactModel
from .params import (AFT_END, AFT_RADIUS, IXX2, IXY2, IXZ2, IYY1, IYY2, IYZ2, IZZ1, IZZ2, L1, L30,
                     LOWER_THRUST0, M1, M2, N_SPRINGS, SEP_ON, SHOE_K, SPACING, THRUST_T, TRAVEL,
                     UPPER_THRUST0)
from .phases import Phase, event
from .separation_forces import spring_end, spring_extension, springs_work
from .shoes import OFF, ON

__all__ = ["exact_phases", "CompliantPhases", "rigid_preload_forces", "compliant_outputs",
           "SHOE_OUT_NAMES"]

#: Extra output columns of the compliant phases (after :data:`.exact_model.OUT_NAMES`).
SHOE_OUT_NAMES = ("rear_penetration", "front_penetration", "shoe_impacts", "elastic_energy")


def exact_phases(vehicle: Vehicle):
    """The ``exact`` model's one-case adaptor: compliant shoes if the vehicle states
    ``shoe_stiffness``, else the rigid shoes' :class:`~.exact_case.ExactPhases`."""
    if vehicle.guide.compliant:
        return CompliantPhases(vehicle)
    return ExactPhases(vehicle)


def rigid_preload_forces(P, phase1: bool):
    """The rigid model's shoe forces on the upper stage at t = 0, ((F_y, F_z) rear,
    (F_y, F_z) front), lb: phase 1's multipliers, or phase 2's (front shoe free) when the
    front shoe starts at the rail end."""
    y = np.empty(14)
    initial_state(P, y)
    wk = np.empty(KANE_WORK)
    if phase1:
        kane(y, 1, P, wk)
    else:
        y2 = np.empty(18)
        phase1_to_phase2(0.0, y, P, y2)
        kane(y2, 2, P, wk)
    f1, f2, g1, g2 = wk[W_SHOE:W_SHOE + 4]
    return (g1, f1), (g2, f2)


@njit
def _energy_momentum(v1, w1, i1, v2, w2, i2, rho, m1, m2):
    """Kinetic energy about the system c.g. and the angular momentum about it."""
    mt = m1 + m2
    vcm = (m1 * v1 + m2 * v2) / mt
    t = 0.5 * (m1 * v1 @ v1 + m2 * v2 @ v2 + w1 @ (i1 @ w1) + w2 @ (i2 @ w2))
    h = i1 @ w1 + i2 @ w2 + (m1 * m2 / mt) * np.cross(rho, v1 - v2)
    return t - 0.5 * mt * vcm @ vcm, h


@njit
def compliant_outputs(Y, phase, P, ts):
    """Columns :data:`.exact_model.OUT_NAMES` + :data:`SHOE_OUT_NAMES` of each sample
    (column) of the compliant state ``Y``; ``energy`` is the kinetic energy about the
    system c.g. plus the elastic energy of the shoes that are on."""
    n = Y.shape[1]
    nout = len(OUT_NAMES)
    out = np.zeros((nout + 4, n))
    i2 = np.array([[P[IXX2], -P[IXY2], -P[IXZ2]], [-P[IXY2], P[IYY2], -P[IYZ2]],
                   [-P[IXZ2], -P[IYZ2], P[IZZ2]]])
    geometry = P[AFT_END] == P[AFT_END]
    wk = np.empty(CW_SIZE)
    for j in range(n):
        y = Y[:, j].copy()
        compliant_kane(ts[j], y, phase, P, wk)
        c = wk[CW_C:CW_C + 9].copy().reshape((3, 3))
        rho, v1, w1 = wk[CW_RHO:CW_RHO + 3].copy(), wk[CW_V1:CW_V1 + 3].copy(), wk[CW_W1:CW_W1 + 3].copy()
        i1 = wk[CW_I1:CW_I1 + 9].copy().reshape((3, 3))
        v2, w2 = y[4:7].copy(), y[7:10].copy()
        c2 = quat_to_matrix(y[0:4])
        e, h = _energy_momentum(v1, w1, i1, v2, w2, i2, rho, P[M1], P[M2])
        out[0:3, j] = c.T @ w1
        out[3:6, j] = w2
        out[6, j], out[7, j] = wk[CW_SHOE + 1], wk[CW_SHOE + 3]      # f: z forces
        out[8, j], out[9, j] = wk[CW_SHOE], wk[CW_SHOE + 2]          # g: y forces
        out[10, j], out[11, j], out[12, j] = wk[CW_FRICTION], y[DS], P[L30] + y[S]
        out[13, j] = math.acos(min(1.0, c[0, 0]))
        out[14, j], out[15, j], out[16, j] = y[ROLL], e + wk[CW_ELASTIC], y[WORK]
        out[17:20, j] = c2 @ h
        out[20, j] = 0.0                 # the contact is a force, no constraint to violate
        out[21:24, j] = c2 @ (i1 @ w1)
        if geometry:                     # aft-end centre: J + (l1 − aft_end) x1
            arm = P[L1] - P[AFT_END]
            cy, cz = y[CY] + arm * c[1, 0], y[CZ] + arm * c[2, 0]
            out[24, j] = P[L30] + y[S] + arm * c[0, 0]
            out[25, j] = math.sqrt(cy * cy + cz * cz)
            out[26, j] = circle_max_distance(cy, cz, c[1, 1], c[2, 1], c[1, 2], c[2, 2],
                                             P[AFT_RADIUS])
        if P[SEP_ON] != 0.0 and P[N_SPRINGS] > 0.0:
            out[27, j] = springs_work(P, wk[CW_SEP + 15:])
        out[nout, j], out[nout + 1, j] = wk[CW_PEN], wk[CW_PEN + 1] if phase == 1 else np.nan
        out[nout + 2, j], out[nout + 3, j] = y[IMPACTS], wk[CW_ELASTIC]
    return out


@njit
def _spring_axial(t, y, phase, P, k):
    wk = np.empty(CW_SIZE)
    compliant_kane(t, y, phase, P, wk)
    return wk[CW_SEP + 15 + k]


class CompliantPhases:
    """The ``exact`` model with compliant shoes as solve_ivp phases (issue 27)."""

    def __init__(self, vehicle: Vehicle):
        self.vehicle = vehicle
        self.rigid = ExactModel(vehicle)          # free flight and its outputs
        self.prm = self.rigid.prm
        P = self.prm
        # The contact's time scale τ = (m/k)^½, m a lower bound of a shoe's effective
        # lateral mass (both stages translate and turn about their c.g.s).  A contact lasts
        # about π τ: 40 samples a half period catch an impact's peak to the parabola's
        # accuracy; steps of τ/4 cannot straddle a switching function's excursion.
        arm1 = max(P[L1], abs(P[L1] - P[SPACING]))
        arm2 = P[L30] + P[SPACING] + P[TRAVEL]
        m_eff = 1.0 / (1.0 / P[M1] + 1.0 / P[M2] + arm1 * arm1 / min(P[IYY1], P[IZZ1])
                       + arm2 * arm2 / min(P[IYY2], P[IZZ2]))
        tau = math.sqrt(m_eff / P[SHOE_K])
        self.sample_step, self.max_step = math.pi * tau / 40.0, 0.25 * tau

    def initial_state(self):
        """t = 0: the shoes preloaded with the rigid forces (:func:`preload_state`)."""
        front = self.prm[TRAVEL] > 0.0
        rear, fwd = rigid_preload_forces(self.prm, front)
        y = np.empty(COMPLIANT_SIZE)
        preload_state(self.prm, y, rear[0], rear[1], fwd[0], fwd[1], front)
        return y

    def _phase(self, number, name, release, shoes):
        P = self.prm

        def rhs(t, y):
            return compliant_rhs(y, number, P, t)

        def outputs(t, Y):
            return self._outputs(np.ascontiguousarray(Y, dtype=float), number, t)
        switches = tuple(event(lambda t, y, k=k: switch_value(t, y, k, P), True, -1.0)
                         for k in range(shoes))
        return Phase(number, name, rhs, outputs,
                     release=event(lambda t, y: release(t, y, P), True, 1.0),
                     stall=event(lambda t, y: y[DS], True, -1.0),
                     kinks=tuple(event(f, True, 0.0) for f in self._kinks(number)),
                     switches=switches, switch=self.switch, sample_step=self.sample_step,
                     max_step=self.max_step)

    def phase1(self) -> Phase:
        return self._phase(1, "all shoes on the rails (compliant)", front_station_gap, 2)

    def phase2(self) -> Phase:
        return self._phase(2, "rear shoes only (compliant)", rear_station_gap, 1)

    def free(self) -> Phase:
        """The rigid model's free flight; its outputs carry no shoe impacts (NaN)."""
        phase = ExactPhases(self.vehicle).free()
        rigid = phase.outputs

        def outputs(t, Y):
            d = rigid(t, Y)
            d["shoe_impacts"] = np.full(np.shape(Y)[1], np.nan)
            return d
        phase.outputs = outputs
        return phase

    def _kinks(self, number):
        """Each spring's end of stroke (e* − e) and each thrust knot, as the rigid model's."""
        P, out = self.prm, []
        for k in range(int(P[N_SPRINGS])):
            out.append(lambda t, y, k=k: float(spring_end(P, k) - spring_extension(
                P, k, _spring_axial(t, np.ascontiguousarray(y, dtype=float), number, P, k))))
        for base in (LOWER_THRUST0, UPPER_THRUST0):
            for j in range(int(P[base])):
                knot = P[base + THRUST_T + j] + P[base + 2]
                out.append(lambda t, y, knot=knot: t - knot)
        return out

    def switch(self, t, y, flips):
        """A contact switched: flip the shoes' modes; an off → on at |c| = δ is an impact."""
        y = np.array(y, dtype=float)
        for k in flips:
            slot = MODE_REAR if k == 0 else MODE_FRONT
            if y[slot] == OFF and is_impact(t, y, k, self.prm):
                y[IMPACTS] += 1.0
            y[slot] = ON if y[slot] == OFF else OFF
        return y

    def is_recontact(self, t, y) -> bool:
        return self.vehicle.has_separation_system and self.rigid.is_recontact(t, y)

    def phase1_to_phase2(self, y):
        """Front-shoe release: the same state; the front shoe's stored energy is dropped."""
        y = np.array(y, dtype=float)
        y[MODE_FRONT] = OFF
        return y

    def phase2_to_free(self, y):
        z = np.empty(FREE_SIZE)
        compliant_to_free(0.0, np.ascontiguousarray(y, dtype=float), self.prm, z)
        return z

    def _outputs(self, Y, phase, t):
        ts = np.ascontiguousarray(np.broadcast_to(np.asarray(t, dtype=float), (Y.shape[1],)))
        out = compliant_outputs(Y, phase, self.prm, ts)
        d = {name: out[i] for i, name in enumerate(OUT_NAMES + SHOE_OUT_NAMES)}
        d["angular_momentum"] = np.stack([d.pop("hx"), d.pop("hy"), d.pop("hz")], axis=1)
        d["upper_angular_momentum"] = np.stack([d.pop("h1x"), d.pop("h1y"), d.pop("h1z")], axis=1)
        if not self.vehicle.has_clearance_geometry:
            for k in ("aft_axial", "aft_excursion", "aft_circle_max"):
                d[k] = np.full(out.shape[1], np.nan)
        return d
