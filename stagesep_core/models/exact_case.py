"""The exact model's one-case adaptor: :class:`~stagesep_core.models.exact_model.ExactModel` as
solve_ivp phases (:class:`~stagesep_core.models.phases.Phase`)."""

from __future__ import annotations

from .exact_model import ExactModel
from ..inputs.vehicle import Vehicle
from .phases import Phase, event

__all__ = ["ExactPhases"]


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
            exit_event = event(self.m.free_window, True, 1.0)
        else:
            exit_event = (event(self.m.aft_end_exit, True, 1.0)
                          if self.vehicle.has_clearance_geometry else None)
        return Phase(3, "free flight", self.m.free_rhs, self._outputs(3), release=exit_event,
                     kinks=self._kinks(3))

    def _kinks(self, phase):
        """Terminal events at the separation system's jumps and kinks."""
        return tuple(event(f, True, 0.0) for f in self.m.kink_functions(phase))

    def is_recontact(self, t, y) -> bool:
        """Whether free flight ended at a recontact (not at the aft-end exit)."""
        return self.vehicle.has_separation_system and self.m.is_recontact(t, y)

    def phase1_to_phase2(self, y):
        return self.m.phase1_to_phase2(y)

    def phase2_to_free(self, y):
        return self.m.phase2_to_free(y)
