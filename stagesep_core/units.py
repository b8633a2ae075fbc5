"""US customary and SI presentation of results (conversion at the edges only).

The core computes in slug, ft, s, lb, rad.  Reports, tables and plot labels
show a result either in US units (as the paper) or in SI (for a vehicle given
in SI): this module maps each quantity to its unit in both systems and the
factor from the core's unit to SI.  Angles and rates stay in deg and deg/s,
times in s, in both systems.

>>> from stagesep_core import units
>>> units.unit("force", "SI"), units.to_display(100.0, "force", "SI")
('N', 444.8221615260501)
>>> units.headline_unit("tipoff_moment_peak_ft_lb", "SI")
'N m'
"""

from __future__ import annotations

import numpy as np

from .vehicle import InputError
from .vehicle_io import FT_M, SLUG_KG

__all__ = ["SYSTEMS", "QUANTITIES", "HEADLINE_QUANTITY", "check_system", "unit",
           "factor", "to_display", "from_display", "headline_unit", "headline_value",
           "LBF_N"]

SYSTEMS = ("US", "SI")

#: newtons per pound-force (NIST SP 811: 1 lbf = 4.448 221 615 260 5 N)
LBF_N = 4.4482216152605

#: quantity -> (US unit, SI unit, SI value of one US unit)
QUANTITIES = {
    "time": ("s", "s", 1.0),
    "angle": ("deg", "deg", 1.0),
    "rate": ("deg/s", "deg/s", 1.0),
    "spin": ("rad/s", "rad/s", 1.0),
    "percent": ("%", "%", 1.0),
    "ratio": ("-", "-", 1.0),
    "length": ("ft", "m", FT_M),
    "speed": ("ft/s", "m/s", FT_M),
    "mass": ("slug", "kg", SLUG_KG),
    "inertia": ("slug ft^2", "kg m^2", SLUG_KG * FT_M**2),
    "force": ("lb", "N", LBF_N),
    "moment": ("ft lb", "N m", LBF_N * FT_M),
    "energy": ("ft lb", "J", LBF_N * FT_M),
}

#: Quantity of each headline key of :meth:`SeparationResult.summary`.
HEADLINE_QUANTITY = {
    "t_front_release_s": "time",
    "t_rear_release_s": "time",
    "roll_between_releases_deg": "angle",
    "upper_lateral_rate_at_front_release_deg_s": "rate",
    "upper_lateral_rate_peak_deg_s": "rate",
    "upper_lateral_rate_at_rear_release_deg_s": "rate",
    "lower_lateral_rate_at_rear_release_deg_s": "rate",
    "relative_angle_at_rear_release_deg": "angle",
    "separation_velocity_decrease_pct": "percent",
    "friction_peak_phase1_lb": "force",
    "friction_peak_phase2_lb": "force",
    "tipoff_moment_peak_ft_lb": "moment",
    "coning_angle_at_rear_release_deg": "angle",
    "upper_momentum_pointing_deg": "angle",
    "upper_coning_half_angle_deg": "angle",
    "aft_end_radial_excursion_max_ft": "length",
    "clearance_min_ft": "length",
    "t_aft_end_exit_s": "time",
    # separation system (issue 16)
    "separation_velocity_ft_s": "speed",
    "spring_energy_ft_lb": "energy",
    "t_recontact_s": "time",
}


def check_system(system: str) -> str:
    """``system`` if it is "US" or "SI", else :class:`InputError`."""
    if system not in SYSTEMS:
        raise InputError("units", system, 'must be "US" (slug, ft, lb) or "SI" (kg, m, N)')
    return system


def _entry(quantity: str):
    try:
        return QUANTITIES[quantity]
    except KeyError:
        raise InputError("quantity", quantity, f"must be one of {', '.join(QUANTITIES)}") from None


def unit(quantity: str, system: str) -> str:
    """Unit of ``quantity`` in ``system`` ("US" or "SI"), plain text (``slug ft^2``)."""
    us, si, _ = _entry(quantity)
    return si if check_system(system) == "SI" else us


def factor(quantity: str, system: str) -> float:
    """Display value per core value of ``quantity`` (1 in US units)."""
    _, _, f = _entry(quantity)
    return f if check_system(system) == "SI" else 1.0


def to_display(value, quantity: str, system: str):
    """A core value (or array) of ``quantity`` in the units of ``system``."""
    f = factor(quantity, system)
    return value * f if f != 1.0 else value


def from_display(value, quantity: str, system: str):
    """A value given in the units of ``system`` converted to the core's unit."""
    f = factor(quantity, system)
    return value / f if f != 1.0 else value


def headline_unit(key: str, system: str) -> str:
    """Unit of a headline key in ``system``."""
    return unit(HEADLINE_QUANTITY[key], system)


def headline_value(key: str, value, system: str):
    """A headline value (core units, as in ``summary()``) in ``system``; NaN/None kept."""
    if value is None:
        return None
    return to_display(np.float64(value), HEADLINE_QUANTITY[key], system).item()


#: Unit suffixes of column names (the core's units), longest first, and their quantity.
_SUFFIXES = (("_slug_ft2", "inertia", "_kg_m2"), ("_ft_lb", "moment", "_N_m"),
             ("_ft_s", "speed", "_m_s"), ("_slug", "mass", "_kg"), ("_lb", "force", "_N"),
             ("_ft", "length", "_m"))


def column(name: str, system: str) -> tuple[str, float]:
    """A table column in ``system``: (name with its unit suffix, factor from the core's
    value).  ``"tipoff_moment_peak_ft_lb"`` -> ``("tipoff_moment_peak_N_m", 1.3558)`` in SI;
    names without a US unit suffix (s, deg, deg/s, rad/s, %) are unchanged."""
    if check_system(system) == "US":
        return name, 1.0
    for suffix, quantity, si in _SUFFIXES:
        if name.endswith(suffix):
            return name[: -len(suffix)] + si, factor(quantity, "SI")
    return name, 1.0


def file_system(path) -> str:
    """The unit system a vehicle file declares ("US" if it cannot be read: the loader
    then reports the real problem)."""
    import tomllib
    from pathlib import Path

    try:
        system = tomllib.loads(Path(path).read_text(encoding="utf-8")).get("units")
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return "US"
    return system if system in SYSTEMS else "US"
