"""Studies of a separation system (notebook 06; issue 16): the computations behind its
figures, run through :mod:`.sampling` (the figures in
:mod:`stagesep_core.figures.plots_separation` only draw their results)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..inputs.outputs import HEADLINE_KEYS
from ..inputs.vehicle import SeparationSystem
from ..models.table import DEFAULT_MODEL
from .sampling import run_vehicles

__all__ = ["quiet_vehicle", "mismatch_tipoff", "tail_off_margin"]


def quiet_vehicle(vehicle):
    """The vehicle without imbalance (lower I_xz), initial lateral rates or thrust tables:
    what is left of the tip-off comes from the springs alone."""
    sep = SeparationSystem(springs=vehicle.separation.springs)
    return vehicle.replace(lower_ixz=0.0, q0=0.0, r0=0.0, separation=sep)


def _column(data, key):
    return data[:, HEADLINE_KEYS.index(key)]


def mismatch_tipoff(vehicle, mismatch_pct) -> dict:
    """Upper lateral rate at rear release (deg/s) when one spring's force is off by each
    percentage of ``mismatch_pct`` (the others as given), on :func:`quiet_vehicle`."""
    base = quiet_vehicle(vehicle)
    springs = base.separation.springs
    cases = []
    for pct in mismatch_pct:
        first = dataclasses.replace(springs[0], force=springs[0].force * (1.0 + pct / 100.0))
        cases.append(base.replace(separation=SeparationSystem(springs=(first,) + springs[1:])))
    data, status = run_vehicles(cases, DEFAULT_MODEL)
    return {"mismatch_pct": np.asarray(mismatch_pct, float),
            "rate_deg_s": _column(data, "upper_lateral_rate_at_rear_release_deg_s"),
            "coning_deg": _column(data, "coning_angle_at_rear_release_deg"),
            "status": status}


def tail_off_margin(vehicle, levels) -> dict:
    """Status, separation velocity and recontact time when the lower stage's thrust table
    is scaled by each factor of ``levels`` (the first factor that fails: the margin)."""
    sep = vehicle.separation
    table = sep.lower_thrust
    cases = [vehicle.replace(separation=dataclasses.replace(
        sep, lower_thrust=dataclasses.replace(table, level=float(k)))) for k in levels]
    data, status = run_vehicles(cases, DEFAULT_MODEL)
    bad = np.flatnonzero(status != 0)
    return {"levels": np.asarray(levels, float), "status": status,
            "separation_velocity_ft_s": _column(data, "separation_velocity_ft_s"),
            "t_recontact_s": _column(data, "t_recontact_s"),
            "first_failing_level": float(levels[bad[0]]) if bad.size else float("nan")}
