"""The exact model's one-case adaptor: :class:`~stagesep_core.models.exact_model.ExactModel` as
solve_ivp phases (:class:`~stagesep_core.models.phases.Phase`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .exact_free import WATCH_AFT_END, WATCH_RAILS
from .exact_model import ExactModel
from ..inputs.vehicle import Vehicle
from .phases import Phase, event

__all__ = ["ExactPhases", "FreeEnd"]


@dataclass
class FreeEnd:
    """What ended a leg of free flight: the aft-end exit (the leg ``then`` goes on with its
    event), the recontact watch's end (:data:`.exact_free.WATCH_RAILS`, ...), or nothing
    more to do (``then`` None)."""

    t_exit: float = math.nan
    t_recontact: float = math.nan
    outcome: int = -1
    closing_velocity: float = math.nan
    then: object = None


class ExactPhases:
    """The exact model (:class:`~stagesep_core.models.exact_model.ExactModel`) as solve_ivp phases."""

    def __init__(self, vehicle: Vehicle):
        self.m = ExactModel(vehicle)
        self.vehicle = vehicle

    def initial_state(self):
        return self.m.initial_state()

    def _outputs(self, phase):
        return lambda t, Y: self.m.outputs(Y, phase, t)

    def phase1(self) -> Phase:
        return Phase(1, "all shoes on the rails", self.m.phase1_rhs, self._outputs(1),
                     release=event(self.m.front_release, True, 1.0),
                     stall=event(self.m.stall, True, -1.0), kinks=self._kinks(1))

    def phase2(self) -> Phase:
        return Phase(2, "rear shoes only", self.m.phase2_rhs, self._outputs(2),
                     release=event(self.m.rear_release, True, 1.0),
                     stall=event(self.m.stall, True, -1.0), kinks=self._kinks(2))

    def free(self) -> Phase:
        # With the clearance geometry, free flight ends when the aft end leaves the bore;
        # with a separation system also at a recontact (exact.free_window).
        if self.vehicle.has_separation_system:
            # the recontact watch (issue 23); first leg until the aft-end exit (free_end)
            exit_event = self._watch(exited=False)
        else:
            exit_event = (event(self.m.aft_end_exit, True, 1.0)
                          if self.vehicle.has_clearance_geometry else None)
        return Phase(3, "free flight", self.m.free_rhs, self._outputs(3), release=exit_event,
                     kinks=self._kinks(3))

    def _kinks(self, phase):
        """Terminal events at the separation system's jumps and kinks."""
        return tuple(event(f, True, 0.0) for f in self.m.kink_functions(phase))

    def _watch(self, exited):
        geometry = self.vehicle.has_clearance_geometry
        return event(lambda t, y: self.m.watch_end(t, y, exited, geometry and not exited),
                     True, 1.0)

    def free_end(self, t, y, exited: bool = False) -> FreeEnd:
        """What ended the free-flight leg at (t, y) (the first leg: ``exited`` False)."""
        v = self.vehicle
        if not v.has_separation_system:
            return FreeEnd(t_exit=t if v.has_clearance_geometry else math.nan)
        outcome = self.m.watch_outcome(t, y, exited)
        if v.has_clearance_geometry and not exited and self.m.aft_end_exit(t, y) >= -1e-9 \
                and outcome != WATCH_RAILS:
            # the aft end left the lower stage: the watch goes on, now also at the aft end
            return FreeEnd(t_exit=t, then=self._watch(exited=True))
        end = FreeEnd(outcome=outcome)
        if outcome in (WATCH_RAILS, WATCH_AFT_END):
            end.t_recontact = t
            end.closing_velocity = -self.m.gap_speed(y)
        return end

    def phase1_to_phase2(self, y):
        return self.m.phase1_to_phase2(y)

    def phase2_to_free(self, y):
        return self.m.phase2_to_free(y)
