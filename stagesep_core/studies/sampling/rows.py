"""Rows of inputs: the variates of each sample and the input table they give.

Every sample k draws its random numbers from its own generator,
``numpy.random.default_rng([seed, k])``: sample k is the same whatever the number of
samples, the chunking or the executor.  Each generator yields one uniform variate per slot
of :data:`~.slots.SLOTS` (always all of them, in this fixed order): switching one dispersion
on or off does not change the draws of the others.

Product of inertia direction
----------------------------
The lower stage's product of inertia has an azimuth ψ about the roll axis: in body axes
``(I_xy2, I_xz2) = |I_xz2| (−sin ψ, cos ψ)``.  It is drawn either as a magnitude and ψ, or
as the vector itself (two normal components: a Rayleigh magnitude, a uniform ψ).  The
``exact`` model integrates the body-axis products and rates, so ψ moves the product
relative to the rails as on a real vehicle.  The reduced models carry the product in the
pitch plane and integrate each sample in axes rotated by ψ, ``(q', r') = R(−ψ) (q, r)``;
every part of them is symmetric about the roll axis except friction, Eq. (26),
``μ(|f| + |g|)``, so with friction they refuse a dispersed ψ
(:func:`~.dispersions.check_representable`).

Initial rates
-------------
Each sample starts at its own steady-coning centre (:mod:`stagesep_core.models.coning`)
plus a nutation vector ``a R(ψ) (sin φ, cos φ)``, φ measured from the product's direction,
the amplitude a about the vehicle's own nominal amplitude.  So a sample at ψ is the sample
at ψ = 0 turned about the roll axis (tested: with no friction, offsets or upper products
every scalar output is the same at any ψ).
"""

from __future__ import annotations

import math
import operator

import numpy as np

from ...inputs.vehicle import Vehicle
from ...models.coning import centre_scale, coning_centre, coning_rate
from ...models.params import index, params_from_vehicle
from .slots import INPUT_COLUMNS, SEPARATION_SLOTS, SLOT_TABLE, SLOTS, VECTOR_SLOTS

__all__ = ["uniforms", "nominals", "sample_inputs", "inputs_from_uniforms", "SEPARATION_ROWS",
           "INPUT_COLUMNS"]

#: The separation slots' rows (issue 16): kernel parameter = slot name, exact model only.
SEPARATION_ROWS = tuple(r for r in SLOT_TABLE if r.slot in SEPARATION_SLOTS)


def nominals(vehicle: Vehicle) -> dict:
    """``{slot: nominal value}`` of every slot for ``vehicle`` (the value an undispersed
    slot keeps, and the mean of a dispersion that gives none)."""
    lo, c = vehicle.lower, vehicle.conditions
    cq, cr = coning_centre(vehicle)
    psi = math.atan2(-lo.ixy, lo.ixz)
    dq, dr = c.q0 - cq, c.r0 - cr
    # the nutation phase is measured from the product's direction: rotate by -psi
    dq, dr = dq * math.cos(psi) + dr * math.sin(psi), -dq * math.sin(psi) + dr * math.cos(psi)
    nom = {r.slot: operator.attrgetter(r.slot)(vehicle) for r in SLOT_TABLE
           if r.slot and r.nominal}
    nom.update({
        # (I_xy2, I_xz2) = |I| (−sin ψ, cos ψ)
        "lower.ixz": math.hypot(lo.ixy, lo.ixz),
        "lower.ixz_direction_deg": math.degrees(psi) % 360.0,
        "rates.phase_deg": math.degrees(math.atan2(dq, dr)) % 360.0,
        "rates.radius": math.hypot(dq, dr),
        "rates.center_q": cq, "rates.center_r": cr,
        "lower.ixy_body": lo.ixy, "lower.ixz_body": lo.ixz,
    })
    nom.update(_separation_nominals(vehicle))
    return nom


def _separation_nominals(vehicle: Vehicle) -> dict:
    """Nominals of the separation slots: the vehicle's parameter vector (0 where it has no
    such spring or thrust table, as the kernel reads it)."""
    P = params_from_vehicle(vehicle)
    return {r.slot: float(P[index(r.kernel)]) for r in SEPARATION_ROWS}


def uniforms(seed: int, k0: int, k1: int) -> np.ndarray:
    """Variates of samples k0..k1-1, shape (k1 - k0, len(SLOTS)); row k depends
    only on (seed, k): ``numpy.random.default_rng([seed, k]).random(len(SLOTS))``."""
    n_slots = len(SLOTS)
    out = np.empty((k1 - k0, n_slots))
    for i, k in enumerate(range(k0, k1)):
        out[i] = np.random.default_rng([seed, k]).random(n_slots)
    return out


def _draw(u, dispersions, nom) -> dict:
    """``{slot: values}`` of the variates ``u`` (n, len(SLOTS)) (undispersed slots at
    the nominal)."""
    vals = {}
    for j, slot in enumerate(SLOTS):
        d = dispersions.get(slot)
        vals[slot] = d.draw(u[:, j], nom[slot]) if d is not None else np.full(len(u), nom[slot])
    if any(s in dispersions for s in VECTOR_SLOTS):      # the vector form of the imbalance
        py, pz = vals["lower.ixy_body"], vals["lower.ixz_body"]
        vals["lower.ixz"] = np.hypot(py, pz)
        vals["lower.ixz_direction_deg"] = np.degrees(np.arctan2(-py, pz)) % 360.0
    return vals


def _transverse(vals, vehicle, stage) -> tuple:
    """(iyy, izz) of a stage: izz, when the vehicle gives it, scales with the sampled iyy
    (one rigid body's tensor: the triangle inequality of the nominal is kept)."""
    iyy = vals[f"{stage}.iyy"]
    izz0 = getattr(vehicle, stage).izz
    nominal_iyy = getattr(vehicle, stage).iyy
    return iyy, (iyy if izz0 is None else iyy * (izz0 / nominal_iyy))


def sample_inputs(seed: int, k0: int, k1: int, dispersions: dict, vehicle: Vehicle) -> np.ndarray:
    """Input table of samples k0..k1-1, columns :data:`INPUT_COLUMNS`."""
    return inputs_from_uniforms(uniforms(seed, k0, k1), dispersions, vehicle, k0)


def inputs_from_uniforms(u: np.ndarray, dispersions: dict, vehicle: Vehicle,
                         k0: int = 0) -> np.ndarray:
    """Input table (columns :data:`INPUT_COLUMNS`) of given variates ``u`` in (0, 1),
    shape (n, len(SLOTS)), numbered from ``k0`` (e.g. a Sobol design's points)."""
    nom = nominals(vehicle)
    vals = _draw(np.asarray(u, dtype=float), dispersions, nom)
    k1 = k0 + len(u)
    psi = np.radians(vals["lower.ixz_direction_deg"])
    (iyy1, izz1), (iyy2, izz2) = _transverse(vals, vehicle, "upper"), _transverse(vals, vehicle,
                                                                                  "lower")
    phi = np.radians(vals["rates.phase_deg"])
    a = vals["rates.radius"]
    if "rates.center_q" in dispersions or "rates.center_r" in dispersions:
        cq, cr = vals["rates.center_q"], vals["rates.center_r"]      # an absolute centre
        q0, r0 = cq + a * np.sin(phi), cr + a * np.cos(phi)
    else:                                                            # the sample's own centre
        rc = centre_scale(vehicle) * coning_rate(
            vals["upper.mass"], vals["lower.mass"], vals["upper.ixx"], vals["lower.ixx"],
            (iyy1 + izz1) / 2.0, (iyy2 + izz2) / 2.0, vals["guide.l1"], vals["guide.l30"],
            vals["conditions.spin"], vals["lower.ixz"])
        dq, dr = a * np.sin(phi), rc + a * np.cos(phi)               # in the product's axes
        cq, cr = -rc * np.sin(psi), rc * np.cos(psi)                 # R(psi) (0, r_c)
        q0, r0 = dq * np.cos(psi) - dr * np.sin(psi), dq * np.sin(psi) + dr * np.cos(psi)
    qm = q0 * np.cos(psi) + r0 * np.sin(psi)        # R(-psi) (q0, r0)
    rm = -q0 * np.sin(psi) + r0 * np.cos(psi)
    computed = {  # columns that are not their slot's value as drawn
        "q0_rad_s": q0, "r0_rad_s": r0, "q0_model_rad_s": qm, "r0_model_rad_s": rm,
        "lower_ixy_body_slug_ft2": -vals["lower.ixz"] * np.sin(psi),
        "lower_ixz_body_slug_ft2": vals["lower.ixz"] * np.cos(psi),
        "upper_izz_slug_ft2": izz1, "lower_izz_slug_ft2": izz2,
        "rate_center_q_rad_s": np.broadcast_to(cq, psi.shape),
        "rate_center_r_rad_s": np.broadcast_to(cr, psi.shape),
    }
    cols = [np.arange(k0, k1, dtype=float)]
    cols += [computed[r.column] if r.column in computed else vals[r.slot] for r in SLOT_TABLE]
    return np.stack(cols, axis=1)
