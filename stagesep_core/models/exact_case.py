"""The exact model's one-case adaptor: :class:`~stagesep_core.models.exact.ExactModel` as
solve_ivp phases (:class:`~stagesep_core.models.phases.Phase`)."""

from __future__ import annotations

from .exact import ExactModel
from ..vehicle import Vehicle
from .phases import Phase, event

__all__ = ["ExactPhases"]


class ExactPhases:
    """The exact model (:class:`~stagesep_core.models.exact.ExactModel`) as solve_ivp phases."""

    def __init__(self, vehicle: Vehicle):
        self.m = ExactModel(vehicle)
        self.vehicle = vehicle

    def initial_state(self):
        return self.m.initial_state()

    def _outputs(self, phase):
        return lambda t, Y: self.m.outputs(Y, phase)

    def phase1(self) -> Phase:
        return Phase(1, "all shoes on the rails", self.m.phase1_rhs, self._outputs(1),
                     release=event(self.m.front_release, True, 1.0),
                     stall=event(self.m.stall, True, -1.0))

    def phase2(self) -> Phase:
        return Phase(2, "rear shoes only", self.m.phase2_rhs, self._outputs(2),
                     release=event(self.m.rear_release, True, 1.0),
                     stall=event(self.m.stall, True, -1.0))

    def free(self) -> Phase:
        # With the clearance geometry, free flight ends when the aft end leaves the bore.
        exit_event = (event(self.m.aft_end_exit, True, 1.0)
                      if self.vehicle.has_clearance_geometry else None)
        return Phase(3, "free flight", self.m.free_rhs, self._outputs(3), release=exit_event)

    def phase1_to_phase2(self, y):
        return self.m.phase1_to_phase2(y)

    def phase2_to_free(self, y):
        return self.m.phase2_to_free(y)
