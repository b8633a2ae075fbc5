"""The steady-coning centre of a spinning vehicle with a product of inertia.

The centre is where a spinning combined vehicle with a product of inertia has its angular
velocity on a principal axis: Eq. (2) with Eqs. (5), (7) and q̇ = ṙ = 0 (no İ term) gives
``r_c = p0 |I_xz2| / (I_T − I_xxT)`` in the product's plane, I_T the combined transverse
inertia at t = 0, so in body axes ``R(ψ) (0, r_c)`` with ``(I_xy2, I_xz2) = |I| (−sin ψ,
cos ψ)``.  For Scanner's cases the paper's Langley simulation gives the centre, Eq. (63):
(0, 0.0285); the formula gives 0.0276 for the nominal, so for a vehicle whose rates lie on
that circle the formula is scaled by 0.0285/0.0276 (:func:`centre_scale`) and Scanner's
nominal cases sit exactly on Eq. (63).  The Monte Carlo starts each sample at its own centre
(:mod:`stagesep_core.studies.sampling.rows`).
"""

from __future__ import annotations

import math

from ..inputs.vehicle import EQ63_CENTER_R, EQ63_RADIUS, Vehicle

__all__ = ["on_eq63", "coning_rate", "vehicle_coning_rate", "coning_centre", "centre_scale"]


def on_eq63(vehicle: Vehicle) -> bool:
    """The vehicle's rates lie on the Eq. (63) circle (Scanner's cases, to the 0.1 % of
    the radius their printed values hold)."""
    c = vehicle.conditions
    return abs(math.hypot(c.q0, c.r0 - EQ63_CENTER_R) - EQ63_RADIUS) <= 1e-3 * EQ63_RADIUS


def coning_rate(mass1, mass2, ixx1, ixx2, it1, it2, l1, l30, spin, product):
    """Steady-coning rate r_c = p0 |I_xz2| / (I_T - I_xxT) (Eq. 2 with Eqs. 5, 7 and
    q' = r' = 0), I_T the combined transverse inertia at t = 0 (it = (iyy + izz)/2).
    Plain numbers or arrays (one per sample)."""
    m12 = mass1 * mass2 / (mass1 + mass2)
    lever = l1 + l30                                        # Eq. (8) at s = 0
    den = it1 + it2 + m12 * lever * lever - (ixx1 + ixx2)   # Eqs. (5), (7)
    return spin * product / den


def vehicle_coning_rate(vehicle: Vehicle) -> float:
    """:func:`coning_rate` of the vehicle's own mass properties, spin and |I_xz2|."""
    up, lo, g, c = vehicle.upper, vehicle.lower, vehicle.guide, vehicle.conditions
    it = [(s.iyy + (s.iyy if s.izz is None else s.izz)) / 2.0 for s in (up, lo)]
    return float(coning_rate(up.mass, lo.mass, up.ixx, lo.ixx, it[0], it[1], g.l1, g.l30,
                             c.spin, math.hypot(lo.ixy, lo.ixz)))


def coning_centre(vehicle: Vehicle) -> tuple:
    """Nominal steady-coning centre (q, r) of the initial rates in body axes, rad/s:
    Eq. (63)'s (0, 0.0285) for Scanner's cases, else ``R(psi) (0, r_c)`` from the
    vehicle's own mass properties, spin and imbalance (module docs)."""
    lo = vehicle.lower
    psi = math.atan2(-lo.ixy, lo.ixz)
    rc = EQ63_CENTER_R if on_eq63(vehicle) else vehicle_coning_rate(vehicle)
    return -rc * math.sin(psi), rc * math.cos(psi)


def centre_scale(vehicle: Vehicle) -> float:
    """Factor on the formula's r_c: Eq. (63)'s centre over the formula's for Scanner."""
    if not on_eq63(vehicle):
        return 1.0
    rc = vehicle_coning_rate(vehicle)
    return EQ63_CENTER_R / rc if rc else 1.0
