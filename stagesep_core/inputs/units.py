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

import math

import numpy as np

from .outputs import OUTPUTS
from .parameters import FT_M, SLUG_KG, InputError
from .tomlio import read_toml

__all__ = ["SYSTEMS", "QUANTITIES", "HEADLINE_QUANTITY", "check_system", "unit",
           "factor", "to_display", "from_display", "headline_unit", "headline_value",
           "LBF_N", "DEG", "column", "unit_suffix", "quantity_of", "file_system"]

SYSTEMS = ("US", "SI")

#: degrees per radian (the one conversion factor of angles and rates to their display units)
DEG = 180.0 / math.pi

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
    "stiffness": ("lb/ft", "N/m", LBF_N / FT_M),          # issue 27: the shoes' contact
    "damping": ("lb s/ft", "N s/m", LBF_N / FT_M),
}

#: Quantity of each headline key of :meth:`SeparationResult.summary` (from the outputs registry).
HEADLINE_QUANTITY = {o.key: o.quantity for o in OUTPUTS}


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


#: Unit suffixes of column names (the core's units), longest first: (US suffix,
#: quantity, SI suffix).  The one table that reads a unit from a name.
_SUFFIXES = (("_lb_s_per_ft", "damping", "_N_s_per_m"), ("_lb_per_ft", "stiffness", "_N_per_m"),
             ("_slug_ft2", "inertia", "_kg_m2"), ("_ft_lb", "moment", "_N_m"),
             ("_deg_s", "rate", "_deg_s"), ("_rad_s", "spin", "_rad_s"), ("_ft_s", "speed", "_m_s"),
             ("_slug", "mass", "_kg"), ("_deg", "angle", "_deg"), ("_pct", "percent", "_pct"),
             ("_lb", "force", "_N"), ("_ft", "length", "_m"), ("_s", "time", "_s"))


#: SI suffix of a quantity that shares its US unit suffix with another (``_ft_lb``: a moment
#: in N m, an energy in J).
_SI_SUFFIX_OF = {"energy": "_J"}


def unit_suffix(name: str) -> tuple:
    """(US unit suffix, quantity) of a column name (``"dx0_ft_s"`` -> ``("_ft_s", "speed")``),
    ``("", None)`` for a name without one."""
    for suffix, quantity, _ in _SUFFIXES:
        if name.endswith(suffix):
            return suffix, quantity
    return "", None


def quantity_of(name: str):
    """Quantity of a headline key (the outputs registry) or, for any other name, of its
    unit suffix; None for a name without one."""
    return HEADLINE_QUANTITY.get(name) or unit_suffix(name)[1]


def column(name: str, system: str) -> tuple[str, float]:
    """A table column in ``system``: (name with its unit suffix, factor from the core's
    value).  ``"tipoff_moment_peak_ft_lb"`` -> ``("tipoff_moment_peak_N_m", 1.3558)`` in SI;
    names without a US unit suffix (s, deg, deg/s, rad/s, %) are unchanged."""
    if check_system(system) == "US":
        return name, 1.0
    for suffix, quantity, si in _SUFFIXES:
        if name.endswith(suffix):
            q = HEADLINE_QUANTITY.get(name, quantity)   # ft lb: a moment (N m) or an energy (J)
            return name[: -len(suffix)] + _SI_SUFFIX_OF.get(q, si), factor(q, "SI")
    return name, 1.0


def file_system(path) -> str:
    """The unit system a vehicle file declares ("US" if it cannot be read: the loader
    then reports the real problem)."""
    try:
        system = read_toml(path).get("units")
    except InputError:
        return "US"
    return system if system in SYSTEMS else "US"
