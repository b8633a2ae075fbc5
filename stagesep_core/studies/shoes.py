"""Compliant guide shoes (issue 27) as a study: the free-play scan and the runs with and
without play that the notebooks and the report draw (no plotting here).

The vehicle's own ``[guide] shoe_stiffness`` and damping are used; a vehicle that states
no stiffness takes :data:`ILLUSTRATIVE_STIFFNESS` and :data:`ILLUSTRATIVE_DAMPING_RATIO`
(documented in docs/shoes.md; the figures say so).
"""

from __future__ import annotations

import numpy as np

from ..inputs.vehicle import Vehicle
from ..runs.simulate import simulate

__all__ = ["ILLUSTRATIVE_STIFFNESS", "ILLUSTRATIVE_DAMPING_RATIO", "shoe_setting",
           "with_play", "free_play_scan", "SCAN_KEYS"]

#: Stiffness (lb/ft) and damping ratio of the figures for a vehicle that states none: a
#: stiff steel shoe in an aluminium rail on a stiff structure (docs/shoes.md, choosing k).
ILLUSTRATIVE_STIFFNESS = 1.0e7
ILLUSTRATIVE_DAMPING_RATIO = 1.0
#: The headline keys of the free-play scan.
SCAN_KEYS = ("upper_lateral_rate_at_rear_release_deg_s", "upper_momentum_pointing_deg",
             "rear_shoe_force_peak_lb", "front_shoe_force_peak_lb", "shoe_impacts")


def shoe_setting(vehicle: Vehicle) -> tuple:
    """(stiffness lb/ft, damping lb s/ft, damping ratio, illustrative?) of the study: the
    vehicle's own, or the illustrative values when it states no stiffness."""
    g = vehicle.guide
    if g.compliant:
        return g.shoe_stiffness, g.shoe_damping, g.shoe_damping_ratio, False
    return ILLUSTRATIVE_STIFFNESS, 0.0, ILLUSTRATIVE_DAMPING_RATIO, True


def with_play(vehicle: Vehicle, free_play: float) -> Vehicle:
    """The vehicle with compliant shoes of the study's setting and free play δ (ft)."""
    k, c_d, zeta, _ = shoe_setting(vehicle)
    return vehicle.replace(shoe_stiffness=k, shoe_free_play=free_play, shoe_damping=c_d,
                           shoe_damping_ratio=zeta)


def free_play_scan(vehicle: Vehicle, free_plays, **options) -> dict:
    """The headline numbers :data:`SCAN_KEYS` against free play (ft), compliant shoes of the
    study's setting; ``"rigid"`` holds the rigid shoes' numbers.  ``options`` go to
    :func:`~stagesep_core.runs.simulate.simulate`."""
    plays = np.asarray(free_plays, dtype=float)
    rows = [simulate(with_play(vehicle, d), free_flight_time=0.0, **options).summary()
            for d in plays]
    rigid = vehicle.replace(shoe_stiffness=None, shoe_free_play=0.0, shoe_damping=0.0,
                            shoe_damping_ratio=0.0)
    out = {"free_play": plays, "illustrative": shoe_setting(vehicle)[3],
           "rigid": simulate(rigid, free_flight_time=0.0, **options).summary()}
    for k in SCAN_KEYS:
        out[k] = np.array([r[k] for r in rows])
    return out
