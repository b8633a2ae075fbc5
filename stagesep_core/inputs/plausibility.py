"""Plausibility of a vehicle's numbers: a file written in the other unit system.

A vehicle file in SI read as US (or the reverse) is self-consistent -- every
ratio of lengths is the same -- but its stages' bulk density is not: numbers in
kg and kg m^2 read as slug and slug ft^2 make a stage ~500 times denser, numbers
in slug read as kg ~500 times lighter.  The bulk density is estimated from the
mass and the radii of gyration of a uniform cylinder (``I_xx = m R^2 / 2``,
``I_yy ~ m L^2 / 12``): ``rho ~ m / (pi R^2 L)``.  A density far outside what a
rocket stage has (an empty case of ~10 kg/m^3 to solid metal) is warned about,
never refused: the numbers are in range, only unlikely.
"""

from __future__ import annotations

import math
import warnings

from .parameters import FT_M, SLUG_KG

__all__ = ["PlausibilityWarning", "DENSITY_RANGE_KG_M3", "stage_density_kg_m3",
           "plausibility_problems", "warn_implausible"]

#: Bulk densities, kg/m^3, outside which a stage is implausible (a burned-out case
#: with its nozzle is ~100; solid tungsten 19,300).
DENSITY_RANGE_KG_M3 = (10.0, 25_000.0)
_SLUG_FT3_KG_M3 = SLUG_KG / FT_M ** 3


class PlausibilityWarning(UserWarning):
    """A vehicle's numbers are in range but look like the other unit system."""


def stage_density_kg_m3(stage) -> float:
    """Bulk density of a stage taken as a uniform cylinder, kg/m^3 (core units in)."""
    radius = math.sqrt(2.0 * stage.ixx / stage.mass)               # I_xx = m R^2 / 2
    length = math.sqrt(12.0 * min(stage.iyy, stage.yaw_inertia) / stage.mass)  # I_yy ~ m L^2/12
    return stage.mass / (math.pi * radius ** 2 * length) * _SLUG_FT3_KG_M3


def plausibility_problems(vehicle, units: str = "US") -> list:
    """One line per implausible number of ``vehicle`` (empty: nothing unlikely).

    ``units`` is the system the file declared, to say which way the mistake goes.
    """
    out = []
    lo, hi = DENSITY_RANGE_KG_M3
    other = "SI (kg, kg m^2, m)" if units == "US" else "US (slug, slug ft^2, ft)"
    for stage in (vehicle.upper, vehicle.lower):
        rho = stage_density_kg_m3(stage)
        if not lo <= rho <= hi:
            out.append(f"{stage.name}.mass = {stage.mass * (SLUG_KG if units == 'SI' else 1):g}: "
                       f"with ixx and iyy the stage's bulk density is about {rho:.3g} kg/m^3, "
                       f"outside {lo:g}-{hi:g} kg/m^3 of a rocket stage; are the numbers in "
                       f"{other} but the file says units = \"{units}\"?")
    return out


def warn_implausible(vehicle, units: str = "US") -> None:
    """Issue a :class:`PlausibilityWarning` per line of :func:`plausibility_problems`."""
    for line in plausibility_problems(vehicle, units):
        warnings.warn(line, PlausibilityWarning, stacklevel=3)
