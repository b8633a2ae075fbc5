"""Monte Carlo dispersion analysis of the separation.

Every sample k draws its random numbers from its own generator,
``numpy.random.default_rng([seed, k])``: sample k is the same whatever the
number of samples, the chunking or the executor.  Each generator yields one
uniform variate per *slot* of :data:`SLOTS` (always all of them, in this fixed
order), and a dispersion turns its slot's variate into a value by its inverse
CDF: switching one dispersion on or off does not change the draws of the others.

Dispersions
-----------
A dispersion TOML file has one table per group (``upper``, ``lower``,
``guide``, ``conditions``, ``rates``) and one inline table per parameter::

    [conditions]
    spin = { dist = "normal", sigma_pct = 2.0 }          # mean = nominal
    mu   = { dist = "uniform", low = 0.05, high = 0.15 }
    dx0  = { dist = "normal", mean = 20.0, sigma = 1.0, low = 15.0 }   # truncated
    u1   = { dist = "fixed", value = 7433.0 }

``dist`` is ``normal`` (``mean`` default nominal; ``sigma`` or ``sigma_pct``
of the mean; optional truncation ``low``/``high``), ``uniform`` (``low``,
``high``) or ``fixed`` (``value``, default nominal).  Parameters not in the
file are not dispersed (they keep the nominal vehicle's value).
:data:`DEFAULT_DISPERSIONS_TOML` is the default set (``docs/sweeps.md``
explains the choices).

Product of inertia direction
----------------------------
The models carry the lower stage's product of inertia in the pitch plane
(``I_xz2``).  A real stage has it at some azimuth ψ: in body axes its
products are ``(I_xy, I_xz) = |I_xz2| (−sin ψ, cos ψ)``, i.e. ψ is the
right-handed rotation about the roll axis from +z to the product's
direction.  In axes rotated by ψ about x the product lies in the x-z plane
and the body rates read ``(q', r') = R(−ψ) (q, r)``:
``q' = q cos ψ + r sin ψ``, ``r' = −q sin ψ + r cos ψ``.  Every other part of
the models is symmetric about the roll axis except friction, Eq. (26)
``μ(|f| + |g|)``, whose rails are at 0°/90°: the equivalence is exact for
ψ a multiple of 90° or μ = 0, and for other ψ it moves the rails by −ψ
relative to the product of inertia (checked in ``tests/test_montecarlo.py``:
ψ = 180° against the one-case path, any ψ on the torque-free lower stage).
So each sample of a reduced model integrates the pitch-plane model with
``|I_xz2|`` and the rates rotated by −ψ.  The ``exact`` model has the full
tensor: its samples integrate the body-axis products themselves,
``(I_xy2, I_xz2) = |I_xz2| (−sin ψ, cos ψ)``, and the body-axis rates, so ψ
moves the product relative to the rails as it does on a real vehicle.

Mass-property slots appended for the exact model (issue 10): the c.g. offsets
of both stages (``[upper]``/``[lower]`` ``cg_offset_y``, ``cg_offset_z``, ft)
and the upper stage's products of inertia (``[upper]`` ``ixy``, ``ixz``,
``iyz``, slug ft²).  The reduced models refuse samples that use them.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field

import numpy as np

from .result import HEADLINE_KEYS
from . import parameters as _reg
from .sweeps import (BATCH_MODELS, DEFAULT_MODEL, Table, _as_executor, _check_chunk_size,
                     _check_model, _chunk_slices, _default_chunk, integrator_options, plan_work,
                     run_chunks)
from .vehicle import EQ63_CENTER_R, EQ63_RADIUS, InputError, Vehicle, scanner

__all__ = [
    "SLOTS",
    "DEFAULT_DISPERSIONS_TOML",
    "DEFAULT_EXACT_DISPERSIONS_TOML",
    "DEFAULT_CONING_LIMIT_DEG",
    "Dispersion",
    "load_dispersions",
    "default_dispersions",
    "sample_inputs",
    "monte_carlo",
    "MonteCarloResult",
    "binomial_interval",
    "INPUT_COLUMNS",
]

#: Dispersable parameters, in slot order (slot = index of the sample's variate).
SLOTS = (
    "upper.mass", "upper.ixx", "upper.iyy",
    "lower.mass", "lower.ixx", "lower.iyy", "lower.ixz", "lower.ixz_direction_deg",
    "guide.l1", "guide.shoe_spacing", "guide.l30", "guide.phase1_travel",
    "conditions.spin", "conditions.dx0", "conditions.mu", "conditions.u1",
    "rates.phase_deg", "rates.radius", "rates.center_q", "rates.center_r",
    # appended (existing draws unchanged): exact-model mass properties
    "upper.cg_offset_y", "upper.cg_offset_z", "lower.cg_offset_y", "lower.cg_offset_z",
    "upper.ixy", "upper.ixz", "upper.iyz",
) + (
    # appended (issue 16): the separation system, slots named as models.params' (P rows)
    tuple(f"separation.spring{k}_{f}" for k in range(8) for f in ("force", "radius", "azimuth"))
    + tuple(f"separation.{g}_thrust_{f}" for g in ("lower", "upper")
            for f in ("level", "time_shift", "offset_y", "offset_z", "misalignment_y",
                      "misalignment_z"))
)

#: Columns of the sample inputs in a Monte Carlo table (before the headline keys).
INPUT_COLUMNS = (
    "sample",
    "upper_mass_slug", "upper_ixx_slug_ft2", "upper_iyy_slug_ft2",
    "lower_mass_slug", "lower_ixx_slug_ft2", "lower_iyy_slug_ft2",
    "lower_ixz_slug_ft2", "lower_ixz_direction_deg",
    "l1_ft", "shoe_spacing_ft", "l30_ft", "phase1_travel_ft",
    "spin_rad_s", "dx0_ft_s", "mu", "u1_ft_s",
    "rate_phase_deg", "rate_radius_rad_s",
    "q0_rad_s", "r0_rad_s",                  # body axes
    "q0_model_rad_s", "r0_model_rad_s",      # rotated by -psi: what the reduced models integrate
    "upper_cg_offset_y_ft", "upper_cg_offset_z_ft", "lower_cg_offset_y_ft", "lower_cg_offset_z_ft",
    "upper_ixy_slug_ft2", "upper_ixz_slug_ft2", "upper_iyz_slug_ft2",
    "lower_ixy_body_slug_ft2", "lower_ixz_body_slug_ft2",   # |I_xz2| at psi: what exact integrates
)
#: The appended mass-property slots and their input columns.
_MASS_SLOTS = SLOTS[20:27]
#: The separation system's slots (issue 16) and their input columns (unit suffixes).
_SEP_SLOTS = SLOTS[27:]
_SEP_UNIT = {"force": "_lb", "radius": "_ft", "azimuth": "_rad", "level": "", "time_shift": "_s",
             "offset_y": "_ft", "offset_z": "_ft", "misalignment_y": "_rad", "misalignment_z": "_rad"}
_SEP_COLUMNS = tuple(s.split(".")[1] + next(u for f, u in _SEP_UNIT.items() if s.endswith(f))
                     for s in _SEP_SLOTS)
INPUT_COLUMNS = INPUT_COLUMNS + _SEP_COLUMNS

#: Default limit of the coning angle at rear release (Eq. 60) for the
#: exceedance probability, deg.  The paper gives none; 10 deg is a round
#: number above the nominal Scanner cases.
DEFAULT_CONING_LIMIT_DEG = 10.0

#: The default dispersions (see docs/sweeps.md for the reasoning).
DEFAULT_DISPERSIONS_TOML = """\
# stagesep Monte Carlo dispersions (defaults).  Nominal values come from the
# vehicle (Scanner, Table 1, unless --vehicle/--case/... say otherwise).
# dist = "normal" (mean = nominal unless given; sigma or sigma_pct; optional
# truncation low/high), "uniform" (low, high) or "fixed" (value).

[upper]                                   # upper stage, slug and slug ft^2
mass = { dist = "normal", sigma_pct = 1.0 }
ixx  = { dist = "normal", sigma_pct = 3.0 }
iyy  = { dist = "normal", sigma_pct = 3.0 }

[lower]                                   # lower stage
mass = { dist = "normal", sigma_pct = 1.0 }
ixx  = { dist = "normal", sigma_pct = 3.0 }
iyy  = { dist = "normal", sigma_pct = 3.0 }
# |I_xz2|, slug ft^2: nominal 3.4 (Table 1), 30 % scatter, never negative
ixz  = { dist = "normal", sigma_pct = 30.0, low = 0.0 }
# azimuth psi of the product of inertia about the roll axis, deg (unknown: any)
ixz_direction_deg = { dist = "uniform", low = 0.0, high = 360.0 }

[conditions]
spin = { dist = "normal", sigma_pct = 3.0 }                 # p0, rad/s
dx0  = { dist = "normal", sigma_pct = 5.0, low = 1.0 }      # separation velocity, ft/s
mu   = { dist = "uniform", low = 0.05, high = 0.15 }        # friction coefficient

[rates]
# initial rates q0 = center_q + radius sin(phase), r0 = center_r + radius cos(phase).
# Centre: for Scanner's cases (rates on the Eq. (63) circle) the circle's centre (0, 0.0285),
# so samples lie on and around q0^2 + (r0 - 0.0285)^2 = 24.5e-4; for any other vehicle its
# own nominal (q0, r0): an initial-rate error of about 0.0495 rad/s in any direction.
phase_deg = { dist = "uniform", low = 0.0, high = 360.0 }
radius    = { dist = "normal", mean = 0.04949747468305833, sigma_pct = 10.0, low = 0.0 }
"""


# ==========================================================================
# Dispersions
# ==========================================================================
@dataclass(frozen=True)
class Dispersion:
    """One dispersed parameter.

    Parameters
    ----------
    name : str
        A slot of :data:`SLOTS` (``"conditions.spin"``).
    dist : {"normal", "uniform", "fixed"}
    mean, sigma, sigma_pct, low, high, value : float or None
        Distribution parameters (None = not given / nominal).
    """

    name: str
    dist: str
    mean: float | None = None
    sigma: float | None = None
    sigma_pct: float | None = None
    low: float | None = None
    high: float | None = None
    value: float | None = None

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        """Values for uniform variates ``u`` in (0, 1) (inverse CDF)."""
        if self.dist == "fixed":
            v = nominal if self.value is None else self.value
            return np.full(u.shape, float(v))
        if self.dist == "uniform":
            return self.low + (self.high - self.low) * u
        from scipy.special import ndtr, ndtri

        mean = nominal if self.mean is None else self.mean
        sigma = self.sigma if self.sigma is not None else abs(mean) * self.sigma_pct / 100.0
        if sigma == 0.0:
            return np.full(u.shape, float(mean))
        a = 0.0 if self.low is None else float(ndtr((self.low - mean) / sigma))
        b = 1.0 if self.high is None else float(ndtr((self.high - mean) / sigma))
        x = mean + sigma * ndtri(a + (b - a) * u)
        if self.low is not None:
            x = np.maximum(x, self.low)
        if self.high is not None:
            x = np.minimum(x, self.high)
        return x


_DIST_KEYS = {"normal": {"mean", "sigma", "sigma_pct", "low", "high"},
              "uniform": {"low", "high"}, "fixed": {"value"}}


def _parse_one(name, spec) -> Dispersion:
    if not isinstance(spec, dict):
        raise InputError(name, spec, 'must be an inline table, e.g. { dist = "normal", sigma_pct = 2.0 }')
    spec = dict(spec)
    dist = spec.pop("dist", None)
    if dist not in _DIST_KEYS:
        raise InputError(f"{name}.dist", dist, "must be normal, uniform or fixed")
    unknown = set(spec) - _DIST_KEYS[dist]
    if unknown:
        raise InputError(f"{name}.{sorted(unknown)[0]}", spec[sorted(unknown)[0]],
                         f"not a parameter of dist = {dist!r}; allowed: "
                         f"{', '.join(sorted(_DIST_KEYS[dist]))}")
    vals = {}
    for k, v in spec.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{name}.{k}", v, "must be a finite number")
        vals[k] = float(v)
    if dist == "uniform":
        if "low" not in vals or "high" not in vals:
            raise InputError(name, spec, "uniform needs low and high")
        if not vals["low"] <= vals["high"]:
            raise InputError(f"{name}.high", vals["high"], f"must be >= low = {vals['low']:g}")
    if dist == "normal":
        if ("sigma" in vals) == ("sigma_pct" in vals):
            raise InputError(name, spec, "normal needs exactly one of sigma, sigma_pct")
        s = vals.get("sigma", vals.get("sigma_pct"))
        if s < 0:
            raise InputError(f"{name}.{'sigma' if 'sigma' in vals else 'sigma_pct'}", s,
                             "must be >= 0")
        if "low" in vals and "high" in vals and not vals["low"] < vals["high"]:
            raise InputError(f"{name}.high", vals["high"], f"must be > low = {vals['low']:g}")
    _check_support(name, dist, vals)
    return Dispersion(name=name, dist=dist, **vals)


def _check_support(name, dist, vals):
    """A dispersion of a registry parameter must be able to give values it allows.

    ``mean``, ``value`` and a uniform's ``low``/``high`` must lie in the
    parameter's range (:mod:`stagesep_core.parameters`); a normal's truncation
    interval must overlap it.  Samples that still fall outside are rejected
    one by one (status 90, with the reason).
    """
    if name not in _reg.names():
        return
    p = _reg.get(name)
    inside = ("mean", "value") + (("low", "high") if dist == "uniform" else ())
    for k in inside:
        if k in vals and not bool(p.contains(vals[k])):
            raise InputError(f"{name}.{k}", vals[k], p.violation(vals[k]))
    lo, hi = vals.get("low", -math.inf), vals.get("high", math.inf)
    if dist == "normal" and (lo > p.high or hi < p.low):
        raise InputError(f"{name}.{'low' if lo > p.high else 'high'}", lo if lo > p.high else hi,
                         f"truncates every value out of the allowed range {p.range_text()}")


def _as_dispersion(name, d) -> Dispersion:
    """Check one entry of a dispersions dict given to the API (same rules as a file)."""
    if name not in SLOTS:
        raise InputError("dispersions", name, f"unknown slot; allowed: {', '.join(SLOTS)}")
    if not isinstance(d, Dispersion):
        raise InputError(f"dispersions[{name!r}]", d, "must be a Dispersion")
    if d.name != name:
        raise InputError(f"dispersions[{name!r}]", d.name, f"is the Dispersion of another slot")
    spec = {k: v for k, v in vars(d).items() if v is not None and k not in ("name",)}
    return _parse_one(name, spec)


def _parse_dispersions(doc: dict, source: str) -> dict:
    out = {}
    groups = sorted({s.split(".")[0] for s in SLOTS})
    for group, table in doc.items():
        if group not in groups:
            raise InputError(f"{source}: [{group}]", group, f"unknown group; allowed: {', '.join(groups)}")
        if not isinstance(table, dict):
            raise InputError(f"{source}: {group}", table, "must be a table")
        for key, spec in table.items():
            name = f"{group}.{key}"
            if name not in SLOTS:
                allowed = ", ".join(s.split(".")[1] for s in SLOTS if s.startswith(group + "."))
                raise InputError(f"{source}: {name}", key, f"unknown parameter; [{group}] has {allowed}")
            out[name] = _parse_one(name, spec)
    return out


#: Default dispersions the exact model adds (the reduced models cannot represent them:
#: c.g. offsets and the upper stage's products of inertia; issue "design").
DEFAULT_EXACT_DISPERSIONS_TOML = """\
# exact model only: lateral c.g. offsets from the geometric axis (ft, body axes): 0.001 ft
# (0.3 mm) is a tight balance tolerance; per 0.001 ft the imbalance m12 e p^2 is about
# 12 lb on Scanner's rails.
[upper]
cg_offset_y = { dist = "normal", sigma = 0.001 }
cg_offset_z = { dist = "normal", sigma = 0.001 }
# and the upper stage's products of inertia ixy, ixz, iyz: normal about the vehicle's with
# sigma = 5e-4 x (iyy - ixx) of the upper stage, a 5e-4 rad (0.03 deg) scatter of the
# principal axis's tilt, whatever the stage's size (Scanner: 0.092 slug ft^2)

[lower]
cg_offset_y = { dist = "normal", sigma = 0.001 }
cg_offset_z = { dist = "normal", sigma = 0.001 }
"""
#: Scatter of the upper stage's principal-axis tilt behind the default product dispersions, rad.
PRODUCT_TILT_SIGMA_RAD = 5e-4


def default_dispersions(model: str = DEFAULT_MODEL, vehicle: Vehicle | None = None) -> dict:
    """The default dispersions, ``{slot: Dispersion}``: :data:`DEFAULT_DISPERSIONS_TOML`,
    plus for the exact model :data:`DEFAULT_EXACT_DISPERSIONS_TOML` and the upper stage's
    products of inertia, sized by ``vehicle`` (default Scanner case 1)."""
    out = _parse_dispersions(tomllib.loads(DEFAULT_DISPERSIONS_TOML), "defaults")
    if model == "exact":
        out.update(_parse_dispersions(tomllib.loads(DEFAULT_EXACT_DISPERSIONS_TOML),
                                      "defaults (exact)"))
        up = (vehicle or scanner(1)).upper
        sigma = PRODUCT_TILT_SIGMA_RAD * abs(up.iyy - up.ixx)       # tilt ~ I_xz / (I_yy - I_xx)
        for f in ("ixy", "ixz", "iyz"):
            out[f"upper.{f}"] = Dispersion(f"upper.{f}", "normal", sigma=sigma)
        out.update(separation_dispersions(vehicle))
    return out


#: Default dispersions of a separation system (issue 16): each spring's force (independent),
#: its radius and azimuth; each thrust table's level, timing, misalignment and offset.
SEPARATION_SIGMAS = {"force": ("sigma_pct", 3.0), "radius": ("sigma", 0.003),
                     "azimuth": ("sigma", math.radians(0.5)), "level": ("sigma_pct", 10.0),
                     "time_shift": ("sigma", 0.01), "misalignment_y": ("sigma", math.radians(0.1)),
                     "misalignment_z": ("sigma", math.radians(0.1)), "offset_y": ("sigma", 0.003),
                     "offset_z": ("sigma", 0.003)}


def separation_dispersions(vehicle: Vehicle | None) -> dict:
    """Default dispersions of ``vehicle``'s separation system (none without one): forces
    3 % (never negative), radius 0.003 ft, azimuth 0.5 deg per spring; thrust level 10 %
    (never negative), time shift 0.01 s, misalignment 0.1 deg, offset 0.003 ft per table."""
    if vehicle is None or not vehicle.has_separation_system:
        return {}
    sep, out = vehicle.separation, {}
    names = [f"separation.spring{k}_{f}" for k in range(len(sep.springs))
             for f in ("force", "radius", "azimuth")]
    names += [s for g in ("lower", "upper") if getattr(sep, f"{g}_thrust") is not None
              for s in _SEP_SLOTS if s.startswith(f"separation.{g}_thrust_")]
    for name in names:
        field_ = next(f for f in SEPARATION_SIGMAS if name.endswith(f))
        kind, sig = SEPARATION_SIGMAS[field_]
        low = 0.0 if field_ in ("force", "level", "radius") else None
        out[name] = Dispersion(name, "normal", low=low, **{kind: sig})
    return out


def load_dispersions(path) -> dict:
    """Dispersions of a TOML file, ``{slot: Dispersion}`` (see module docs)."""
    from .vehicle_io import read_toml

    return _parse_dispersions(read_toml(path, "--dispersions"), str(path))


# ==========================================================================
# Sampling
# ==========================================================================
def rate_centre(vehicle: Vehicle) -> tuple:
    """Centre (q, r) of the initial-rate dispersion, rad/s: the paper's Eq. (63) centre
    (0, 0.0285) when the vehicle's initial rates lie on that circle (Scanner's cases, to
    the 0.1 % of the radius their printed values hold), else the vehicle's own nominal
    (q0, r0), so that samples scatter about it."""
    c = vehicle.conditions
    if abs(math.hypot(c.q0, c.r0 - EQ63_CENTER_R) - EQ63_RADIUS) <= 1e-3 * EQ63_RADIUS:
        return 0.0, EQ63_CENTER_R
    return c.q0, c.r0


def _nominals(vehicle: Vehicle) -> dict:
    up, lo, g, c = vehicle.upper, vehicle.lower, vehicle.guide, vehicle.conditions
    cq, cr = rate_centre(vehicle)
    dq, dr = c.q0 - cq, c.r0 - cr
    return {
        "upper.mass": up.mass, "upper.ixx": up.ixx, "upper.iyy": up.iyy,
        "lower.mass": lo.mass, "lower.ixx": lo.ixx, "lower.iyy": lo.iyy,
        # (I_xy2, I_xz2) = |I| (−sin ψ, cos ψ)
        "lower.ixz": math.hypot(lo.ixy, lo.ixz),
        "lower.ixz_direction_deg": math.degrees(math.atan2(-lo.ixy, lo.ixz)) % 360.0,
        "guide.l1": g.l1, "guide.shoe_spacing": g.shoe_spacing, "guide.l30": g.l30,
        "guide.phase1_travel": g.phase1_travel,
        "conditions.spin": c.spin, "conditions.dx0": c.dx0, "conditions.mu": c.mu,
        "conditions.u1": c.u1,
        "rates.phase_deg": math.degrees(math.atan2(dq, dr)) % 360.0,
        "rates.radius": math.hypot(dq, dr),
        "rates.center_q": cq, "rates.center_r": cr,
        "upper.cg_offset_y": up.cg_offset_y, "upper.cg_offset_z": up.cg_offset_z,
        "lower.cg_offset_y": lo.cg_offset_y, "lower.cg_offset_z": lo.cg_offset_z,
        "upper.ixy": up.ixy, "upper.ixz": up.ixz, "upper.iyz": up.iyz,
        **_separation_nominals(vehicle),
    }


def _separation_nominals(vehicle: Vehicle) -> dict:
    """Nominals of the separation slots: the vehicle's parameter vector (0: not given)."""
    from .models.params import index, params_from_vehicle

    P = params_from_vehicle(vehicle)
    return {s: float(P[index(s.split(".")[1])]) for s in _SEP_SLOTS}


def uniforms(seed: int, k0: int, k1: int) -> np.ndarray:
    """Variates of samples k0..k1-1, shape (k1 - k0, len(SLOTS)); row k depends
    only on (seed, k): ``numpy.random.default_rng([seed, k]).random(len(SLOTS))``."""
    n_slots = len(SLOTS)
    out = np.empty((k1 - k0, n_slots))
    for i, k in enumerate(range(k0, k1)):
        out[i] = np.random.default_rng([seed, k]).random(n_slots)
    return out


def sample_inputs(seed: int, k0: int, k1: int, dispersions: dict, vehicle: Vehicle) -> np.ndarray:
    """Input table of samples k0..k1-1, columns :data:`INPUT_COLUMNS`."""
    u = uniforms(seed, k0, k1)
    nom = _nominals(vehicle)
    vals = {}
    for j, slot in enumerate(SLOTS):
        d = dispersions.get(slot)
        vals[slot] = d.draw(u[:, j], nom[slot]) if d is not None else np.full(k1 - k0, nom[slot])
    phi = np.radians(vals["rates.phase_deg"])
    q0 = vals["rates.center_q"] + vals["rates.radius"] * np.sin(phi)   # eq63_rates convention
    r0 = vals["rates.center_r"] + vals["rates.radius"] * np.cos(phi)
    psi = np.radians(vals["lower.ixz_direction_deg"])
    qm = q0 * np.cos(psi) + r0 * np.sin(psi)        # R(-psi) (q0, r0)
    rm = -q0 * np.sin(psi) + r0 * np.cos(psi)
    cols = [np.arange(k0, k1, dtype=float)]
    cols += [vals[s] for s in SLOTS[:16]]
    cols += [vals["rates.phase_deg"], vals["rates.radius"], q0, r0, qm, rm]
    cols += [vals[s] for s in _MASS_SLOTS]
    cols += [-vals["lower.ixz"] * np.sin(psi), vals["lower.ixz"] * np.cos(psi)]
    cols += [vals[s] for s in _SEP_SLOTS]
    return np.stack(cols, axis=1)


#: Sample columns checked by the registry, as its dotted names (q0/r0: the
#: rates the model integrates).
_COLUMN_PARAM = {
    "upper_mass_slug": "upper.mass", "upper_ixx_slug_ft2": "upper.ixx",
    "upper_iyy_slug_ft2": "upper.iyy", "lower_mass_slug": "lower.mass",
    "lower_ixx_slug_ft2": "lower.ixx", "lower_iyy_slug_ft2": "lower.iyy",
    "lower_ixz_slug_ft2": "lower.ixz", "l1_ft": "guide.l1", "shoe_spacing_ft": "guide.shoe_spacing",
    "l30_ft": "guide.l30", "phase1_travel_ft": "guide.phase1_travel", "spin_rad_s": "conditions.spin",
    "dx0_ft_s": "conditions.dx0", "mu": "conditions.mu", "u1_ft_s": "conditions.u1",
    "q0_model_rad_s": "conditions.q0", "r0_model_rad_s": "conditions.r0",
    "upper_cg_offset_y_ft": "upper.cg_offset_y", "upper_cg_offset_z_ft": "upper.cg_offset_z",
    "lower_cg_offset_y_ft": "lower.cg_offset_y", "lower_cg_offset_z_ft": "lower.cg_offset_z",
    "upper_ixy_slug_ft2": "upper.ixy", "upper_ixz_slug_ft2": "upper.ixz",
    "upper_iyz_slug_ft2": "upper.iyz",
}


def _validity(X: np.ndarray, vehicle: Vehicle) -> tuple:
    """(status 0 or 90, {row: reason}) per sample row of :func:`sample_inputs`:
    a sample is rejected exactly when :class:`Vehicle` would reject it (the
    registry's ranges and cross rules, :func:`stagesep_core.parameters.check_arrays`)."""
    # (the lower stage's product is checked as |I_xz2| in the pitch plane: the same
    # principal moments as its body-axis products at any direction psi)
    cols = {name: X[:, INPUT_COLUMNS.index(col)] for col, name in _COLUMN_PARAM.items()}
    for g, stage in (("upper", vehicle.upper), ("lower", vehicle.lower)):
        cols[f"{g}.izz"] = np.full(X.shape[0], np.nan if stage.izz is None else stage.izz)
        if f"{g}.ixy" not in cols:
            cols[f"{g}.ixy"] = np.full(X.shape[0], stage.ixy)
        if f"{g}.iyz" not in cols:
            cols[f"{g}.iyz"] = np.full(X.shape[0], stage.iyz)
    if vehicle.has_separation_system:     # issue 16: release from rest (dx0 = 0) allowed
        dx0 = cols["conditions.dx0"]
        cols["conditions.dx0"] = np.where(dx0 == 0.0, 1.0, dx0)
    ok, why = _reg.check_arrays(cols)
    reasons = {int(i): f"invalid input: {why[i]}" for i in np.flatnonzero(~ok)}
    return np.where(ok, 0, 90).astype(np.int64), reasons


def _params(X: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> np.ndarray:
    """Kernel parameter array (n_params, n) of sample rows (slots the dispersions do not
    reach keep the template's values; I_zz = I_yy of the sample unless the template
    gives I_zz)."""
    from .models.params import PARAM_NAMES, params_from_vehicle

    c = {k: X[:, i] for i, k in enumerate(INPUT_COLUMNS)}
    exact = model == "exact"
    rows = {
        "m1": "upper_mass_slug", "m2": "lower_mass_slug", "ixx1": "upper_ixx_slug_ft2",
        "iyy1": "upper_iyy_slug_ft2", "ixx2": "lower_ixx_slug_ft2", "iyy2": "lower_iyy_slug_ft2",
        "ixz2": "lower_ixz_body_slug_ft2" if exact else "lower_ixz_slug_ft2",
        "l1": "l1_ft", "spacing": "shoe_spacing_ft", "l30": "l30_ft",
        "travel": "phase1_travel_ft", "mu": "mu", "u1": "u1_ft_s", "dx0": "dx0_ft_s",
        "p0": "spin_rad_s", "q0": "q0_rad_s" if exact else "q0_model_rad_s",
        "r0": "r0_rad_s" if exact else "r0_model_rad_s",
        "ey1": "upper_cg_offset_y_ft", "ez1": "upper_cg_offset_z_ft",
        "ey2": "lower_cg_offset_y_ft", "ez2": "lower_cg_offset_z_ft",
        "ixy1": "upper_ixy_slug_ft2", "ixz1": "upper_ixz_slug_ft2", "iyz1": "upper_iyz_slug_ft2",
    }
    if exact:
        rows["ixy2"] = "lower_ixy_body_slug_ft2"
        rows.update({s.split(".")[1]: col for s, col in zip(_SEP_SLOTS, _SEP_COLUMNS)})
    if template.upper.izz is None:
        rows["izz1"] = "upper_iyy_slug_ft2"
    if template.lower.izz is None:
        rows["izz2"] = "lower_iyy_slug_ft2"
    nominal = params_from_vehicle(template)
    P = np.empty((len(PARAM_NAMES), X.shape[0]))
    for i, name in enumerate(PARAM_NAMES):
        P[i] = c[rows[name]] if name in rows else nominal[i]
    if not exact:
        P[PARAM_NAMES.index("ixy2")] = 0.0          # the product lies in the pitch plane
    return P


def sample_vehicle(row: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> Vehicle:
    """The vehicle that sample ``row`` integrates: for ``exact`` the body-axis products
    and rates, for the reduced models the pitch-plane I_xz2 and the rotated rates."""
    import dataclasses

    c = dict(zip(INPUT_COLUMNS, row.tolist()))
    exact = model == "exact"
    up = dataclasses.replace(template.upper, mass=c["upper_mass_slug"], ixx=c["upper_ixx_slug_ft2"],
                             iyy=c["upper_iyy_slug_ft2"], ixy=c["upper_ixy_slug_ft2"],
                             ixz=c["upper_ixz_slug_ft2"], iyz=c["upper_iyz_slug_ft2"],
                             cg_offset_y=c["upper_cg_offset_y_ft"],
                             cg_offset_z=c["upper_cg_offset_z_ft"])
    lo = dataclasses.replace(
        template.lower, mass=c["lower_mass_slug"], ixx=c["lower_ixx_slug_ft2"],
        iyy=c["lower_iyy_slug_ft2"],
        ixz=c["lower_ixz_body_slug_ft2"] if exact else c["lower_ixz_slug_ft2"],
        ixy=c["lower_ixy_body_slug_ft2"] if exact else 0.0,
        cg_offset_y=c["lower_cg_offset_y_ft"], cg_offset_z=c["lower_cg_offset_z_ft"])
    rates = ("q0_rad_s", "r0_rad_s") if exact else ("q0_model_rad_s", "r0_model_rad_s")
    return template.replace(
        upper=up, lower=lo, l1=c["l1_ft"], shoe_spacing=c["shoe_spacing_ft"], l30=c["l30_ft"],
        phase1_travel=c["phase1_travel_ft"], spin=c["spin_rad_s"], dx0=c["dx0_ft_s"],
        mu=c["mu"], u1=c["u1_ft_s"], q0=c[rates[0]], r0=c[rates[1]],
        name=f"Monte Carlo sample {int(c['sample'])}",
        separation=_sample_separation(template.separation, c))


def _sample_separation(sep, c: dict):
    """The separation system of a sample (its dispersed values; issue 16)."""
    import dataclasses

    if sep is None:
        return None
    springs = tuple(dataclasses.replace(
        sp, force=c[f"spring{k}_force_lb"], radius=c[f"spring{k}_radius_ft"],
        azimuth=c[f"spring{k}_azimuth_rad"]) for k, sp in enumerate(sep.springs))
    tables = {}
    for g in ("lower", "upper"):
        t = getattr(sep, f"{g}_thrust")
        tables[g] = None if t is None else dataclasses.replace(
            t, **{f: c[f"{g}_thrust_{f}" + next(u for k, u in _SEP_UNIT.items() if f.endswith(k))]
                  for f in ("level", "time_shift", "offset_y", "offset_z", "misalignment_y",
                            "misalignment_z")})
    return dataclasses.replace(sep, springs=springs, lower_thrust=tables["lower"],
                               upper_thrust=tables["upper"])


def _mc_chunk(seed, k0, k1, dispersions, vehicle, model, options):
    """Worker: samples k0..k1-1 -> (inputs, data, status)."""
    from .sweeps import _batch_chunk, _simulate_chunk

    X = sample_inputs(seed, k0, k1, dispersions, vehicle)
    status, reasons = _validity(X, vehicle)
    data = np.full((k1 - k0, len(HEADLINE_KEYS)), np.nan)
    good = np.flatnonzero(status == 0)
    if good.size:
        if model in BATCH_MODELS:
            d, s, why = _batch_chunk(np.ascontiguousarray(_params(X[good], vehicle, model)),
                                     model, options)
        else:
            d, s, why = _simulate_chunk([sample_vehicle(X[i], vehicle, model) for i in good],
                                        model, options)
        data[good] = d
        status[good] = s
        reasons.update({int(good[j]): text for j, text in why.items()})
    return X, data, status, reasons


# ==========================================================================
# Statistics
# ==========================================================================
def _check_confidence(confidence) -> float:
    x = _reg.as_number("confidence", confidence)
    if not 0.0 < x < 1.0:
        raise InputError("confidence", confidence, "must be in (0, 1), e.g. 0.95")
    return x


def check_limit(limit_deg, key: str = "coning_angle_at_rear_release_deg",
                label: str = "--coning-limit") -> float:
    """A limit for :meth:`MonteCarloResult.exceedance`: finite; a coning angle
    (Eq. 60, an arctangent) only in (0, 90) deg, where "above it" can happen and fail."""
    x = _reg.as_number(label, limit_deg)
    if not math.isfinite(x):
        raise InputError(label, limit_deg, "must be a finite number")
    if key == "coning_angle_at_rear_release_deg" and not 0.0 < x < 90.0:
        raise InputError(label, limit_deg, "must be in (0, 90) deg (a coning angle of Eq. (60))")
    return x


def binomial_interval(k: int, n: int, confidence: float = 0.95, method: str = "clopper-pearson"):
    """Confidence interval of a binomial proportion k/n.

    Parameters
    ----------
    k, n : int
        Successes and trials (n >= 1).
    confidence : float
        Two-sided confidence level.
    method : {"clopper-pearson", "wilson"}
        Exact (conservative) Clopper-Pearson, or Wilson's score interval.

    Returns
    -------
    (low, high) : tuple of float
    """
    confidence = _check_confidence(confidence)
    if method not in ("clopper-pearson", "wilson"):
        raise InputError("method", method, "must be clopper-pearson or wilson")
    if n <= 0:
        return (float("nan"), float("nan"))
    alpha = 1.0 - confidence
    if method == "wilson":
        from scipy.special import ndtri

        z = float(ndtri(1 - alpha / 2))
        p = k / n
        den = 1 + z * z / n
        mid = (p + z * z / (2 * n)) / den
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
        return (max(0.0, mid - half), min(1.0, mid + half))
    from scipy.special import betaincinv

    lo = 0.0 if k == 0 else float(betaincinv(k, n - k + 1, alpha / 2))
    hi = 1.0 if k == n else float(betaincinv(k + 1, n - k, 1 - alpha / 2))
    return (lo, hi)


@dataclass
class MonteCarloResult(Table):
    """Monte Carlo samples (inputs + headline numbers) and their statistics.

    Attributes
    ----------
    seed : int
    dispersions : dict
        ``{slot: Dispersion}`` used.
    """

    seed: int = 0
    dispersions: dict = field(default_factory=dict)

    def percentiles(self, q=(1, 5, 50, 95, 99), keys=HEADLINE_KEYS) -> dict:
        """``{key: {q: value}}`` over the completed samples (NaN if none)."""
        ok = self.ok
        out = {}
        for key in keys:
            x = self.column(key)[ok]
            x = x[np.isfinite(x)]
            out[key] = {float(p): (float(np.percentile(x, p)) if x.size else float("nan"))
                        for p in q}
        return out

    def exceedance(self, limit_deg: float, key: str = "coning_angle_at_rear_release_deg",
                   confidence: float = 0.95, method: str = "clopper-pearson") -> dict:
        """Probability that ``key`` exceeds ``limit_deg``, with a confidence interval.

        Over the completed samples; stalled or invalid samples are counted
        separately (``n_failed``).
        """
        limit_deg = check_limit(limit_deg, key, label="limit_deg")
        x = self.column(key)[self.ok]
        n = int(x.size)
        k = int(np.sum(x > limit_deg))
        lo, hi = binomial_interval(k, n, confidence, method)
        return {"key": key, "limit": float(limit_deg), "exceed": k, "n": n,
                "p": (k / n if n else float("nan")), "ci_low": lo, "ci_high": hi,
                "confidence": confidence, "method": method,
                "n_failed": int(len(self) - n)}

    def summary(self, coning_limit_deg: float = DEFAULT_CONING_LIMIT_DEG,
                q=(1, 5, 50, 95, 99)) -> dict:
        """Percentiles and the coning-angle exceedance, as one JSON-able dict."""
        return {"samples": len(self), "seed": self.seed, "model": self.model,
                "completed": int(self.ok.sum()),
                "status_counts": {str(k): int(v) for k, v in
                                  zip(*np.unique(self.status, return_counts=True))},
                "percentiles": self.percentiles(q),
                "coning_exceedance": self.exceedance(coning_limit_deg)}


def monte_carlo(samples: int, seed: int, *, dispersions=None, vehicle: Vehicle | None = None,
                model: str = DEFAULT_MODEL, executor=None, chunk_size=None, progress=None,
                rtol=None, atol=None, first_sample: int = 0) -> MonteCarloResult:
    """Run a Monte Carlo dispersion analysis.

    Parameters
    ----------
    samples : int
        Number of samples (>= 1).
    seed : int
        Seed (>= 0); sample k uses ``default_rng([seed, k])``.
    dispersions : dict, path or None
        ``{slot: Dispersion}``, a TOML file, or None for :data:`DEFAULT_DISPERSIONS_TOML`.
    vehicle : Vehicle, optional
        Nominal vehicle (default Scanner case 1).
    model : {"exact", "corrected", "longren"}
        ``exact`` (default) and ``corrected`` on the batch engine, ``longren`` case by case.
    executor, chunk_size, progress
        As in :func:`stagesep_core.sweeps.sweep`.
    rtol, atol : float, optional
        Integrator tolerances.
    first_sample : int
        Index of the first sample (a run of samples k0..k0+N-1 gives the same
        rows as the matching slice of a longer run).

    Returns
    -------
    MonteCarloResult
    """
    _check_model(model)
    samples, seed, first_sample = (_whole(name, val, lo) for name, val, lo in (
        ("--samples", samples, 1), ("--seed", seed, 0), ("first_sample", first_sample, 0)))
    if dispersions is None:
        dispersions = default_dispersions(model, vehicle if isinstance(vehicle, Vehicle) else None)
    elif isinstance(dispersions, dict):
        dispersions = {k: _as_dispersion(k, d) for k, d in dispersions.items()}
    else:
        dispersions = load_dispersions(dispersions)
    vehicle = scanner(1) if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", type(vehicle).__name__, "must be a Vehicle")
    executor = _as_executor(executor)
    options = integrator_options(rtol, atol)
    chunk_size = _check_chunk_size(chunk_size)
    n_cols = len(INPUT_COLUMNS) + len(HEADLINE_KEYS)
    plan_work(samples, n_cols, model, executor, what="stagesep montecarlo", label="--samples",
              progress=progress, unit="sample")
    if chunk_size is None:
        chunk_size = _default_chunk(samples, executor, model not in BATCH_MODELS)
    slices = _chunk_slices(samples, chunk_size)
    table = np.empty((samples, n_cols))
    status = np.zeros(samples, np.int64)
    reasons = {}

    def chunk(i):
        a, b = slices[i]
        return seed, first_sample + a, first_sample + b, dispersions, vehicle, model, options

    def store(i, result):
        a, b = slices[i]
        table[a:b, :len(INPUT_COLUMNS)], table[a:b, len(INPUT_COLUMNS):] = result[0], result[1]
        status[a:b] = result[2]
        reasons.update({a + k: v for k, v in result[3].items()})

    run_chunks(_mc_chunk, chunk, [b - a for a, b in slices], executor=executor,
               progress=progress, unit="sample", on_result=store)
    return MonteCarloResult(columns=INPUT_COLUMNS + tuple(HEADLINE_KEYS), data=table,
                            status=status, model=model, int_columns=("sample",),
                            n_inputs=len(INPUT_COLUMNS), reasons=reasons, seed=seed,
                            dispersions=dispersions)


def _whole(name, value, lo) -> int:
    """A whole number >= lo (booleans and strings refused)."""
    x = _reg.as_number(name, value)
    if not (math.isfinite(x) and x == int(x) and x >= lo):
        raise InputError(name, value, f"must be a whole number >= {lo}")
    return int(value) if isinstance(value, (int, np.integer)) else int(x)
