"""The reduced models' one-case adaptor: ``longren`` and ``corrected`` as solve_ivp phases.

The phases (:class:`~stagesep_core.models.phases.Phase`) wrap the compiled kernels of
:mod:`.reduced` (Eqs. 1-62); :func:`stagesep_core.runs.simulate` integrates them.
"""

from __future__ import annotations

import numpy as np

from . import reduced as K
from .compiled import kernel
from .params import check_reduced, params_from_vehicle
from ..inputs.vehicle import Vehicle
from .phases import Phase, event

__all__ = ["ReducedPhases"]


class ReducedPhases:
    """``longren`` (printed) or ``corrected`` reduced equations, via :mod:`stagesep_core.models.reduced`."""

    def __init__(self, vehicle: Vehicle, printed: bool):
        self.vehicle = vehicle
        self.printed = printed
        self.P = params_from_vehicle(vehicle)
        kind = "longren" if printed else "corrected"
        check_reduced(self.P, kind)             # axisymmetric stages on their axes only
        self.rhs1 = kernel(f"{kind}_phase1_rhs")
        self.rhs2 = kernel(f"{kind}_phase2_rhs")
        self.rhs3 = kernel("free_flight_rhs")

    def initial_state(self):
        return np.array(K.phase1_initial(self.P), dtype=float)

    def phase1(self) -> Phase:
        P = self.P

        def rhs(t, y):
            return np.array(self.rhs1(t, y, P))

        def outputs(t, Y):
            p, q, r, s, dx, roll, work = Y
            if self.printed:
                f1, f2, g1, g2 = K.longren_phase1_forces(p, q, r, s, dx, P)
            else:
                pd, qd, rd, _ = K.combined_body_rates(p, q, r, s, dx, P)
                f1, f2, g1, g2 = K.corrected_phase1_forces(p, q, r, s, dx, pd, qd, rd, P)
            zero = np.zeros_like(t)
            return dict(p1=p, q1=q, r1=r, p2=p, q2=q, r2=r, f1=f1, f2=f2, g1=g1, g2=g2,
                        friction=K.friction_force(P[K.MU], f1, f2, g1, g2), dx=dx,
                        l3=P[K.L30] + s, relative_angle=zero, roll=roll, friction_work=work)

        return Phase(1, "all shoes on the rails", rhs, outputs,
                     release=event(lambda t, y: K.front_release(t, y, P), True, 1.0),
                     stall=event(lambda t, y: y[4], True, -1.0))

    def _relative_angle(self, Y):
        if self.printed:
            return K.printed_relative_angle(Y[10], Y[11])   # Eqs. (58)-(59)
        return K.relative_angle(Y[8], Y[9])

    def phase2(self) -> Phase:
        P = self.P
        forces = K.longren_phase2_forces if self.printed else K.corrected_phase2_forces

        def rhs(t, y):
            return np.array(self.rhs2(t, y, P))

        def outputs(t, Y):
            f1, g1 = forces(Y, P)
            zero = np.zeros_like(t)
            return dict(p1=Y[0], q1=Y[1], r1=Y[2], p2=Y[0], q2=Y[3], r2=Y[4], f1=f1, f2=zero,
                        g1=g1, g2=zero, friction=K.friction_force(P[K.MU], f1, zero, g1, zero),
                        dx=Y[6], l3=P[K.L30] + Y[5], relative_angle=self._relative_angle(Y),
                        roll=Y[7], friction_work=Y[12])

        return Phase(2, "rear shoes only", rhs, outputs,
                     release=event(lambda t, y: K.rear_release(t, y, P), True, 1.0),
                     stall=event(lambda t, y: y[6], True, -1.0))

    def free(self) -> Phase:
        P = self.P

        def rhs(t, y):
            return np.array(self.rhs3(t, y, P))

        def outputs(t, Y):
            zero = np.zeros_like(t)
            if self.printed:
                rel = K.printed_relative_angle(Y[12], Y[13])
            else:
                rel = K.relative_angle(Y[10], Y[11])
            return dict(p1=Y[0], q1=Y[1], r1=Y[2], p2=Y[3], q2=Y[4], r2=Y[5], f1=zero, f2=zero,
                        g1=zero, g2=zero, friction=zero, dx=Y[7], l3=P[K.L30] + Y[6],
                        relative_angle=rel, roll=Y[8], friction_work=Y[14])

        return Phase(3, "free flight", rhs, outputs)

    def phase1_to_phase2(self, y):
        return np.array(K.phase1_to_phase2(tuple(y)), dtype=float)

    def phase2_to_free(self, y):
        return np.array(K.phase2_to_free(tuple(y)), dtype=float)
