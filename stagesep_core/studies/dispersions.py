"""Dispersions of the Monte Carlo: the slots, their distributions, the defaults.

Every sample draws one uniform variate per *slot* of :data:`SLOTS` (always all of
them, in this fixed order) and a dispersion turns its slot's variate into a value
by its inverse CDF (:meth:`Dispersion.draw`).  A dispersion TOML file has one
table per group (``upper``, ``lower``, ``guide``, ``conditions``, ``rates``,
``separation``) and one inline table per parameter::

    [conditions]
    spin = { dist = "normal", sigma_pct = 7.0 }          # mean = nominal
    mu   = { dist = "uniform", low = 0.05, high = 0.15 }
    dx0  = { dist = "normal", mean = 20.0, sigma = 1.0, low = 15.0 }   # truncated
    u1   = { dist = "fixed", value = 7433.0 }

``dist`` is ``normal`` (``mean`` default nominal; ``sigma`` or ``sigma_pct``
of the mean; optional truncation ``low``/``high``), ``uniform`` (``low``,
``high``) or ``fixed`` (``value``, default nominal).  Parameters not in the
file are not dispersed.  :data:`DEFAULT_DISPERSIONS_TOML` is the default set
with each choice's rationale (also in ``docs/sweeps.md``); a vehicle file may
carry its own set as a ``[dispersions]`` table or have one beside it
(:func:`vehicle_dispersions`, :func:`dispersions_beside`).  A dispersion file is in
its ``units = "US"`` or ``"SI"`` (default US; an SI study refuses a file without it that
has numbers with units); a vehicle file's table is in that file's ``units``.

Every Monte Carlo input column is one row of :data:`SLOT_TABLE` (slot, column,
kernel parameter, registry check, label): ``SLOTS``, ``VECTOR_SLOTS``,
``EXACT_ONLY_SLOTS`` here and the Monte Carlo's columns, packing and rejection
derive from it.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs import parameters as _reg
from ..inputs.vehicle import InputError, Vehicle, scanner

__all__ = [
    "SLOT_TABLE", "SlotRow", "slot_row", "SLOTS", "VECTOR_SLOTS", "EXACT_ONLY_SLOTS",
    "SEPARATION_SLOTS", "SEPARATION_SIGMAS", "separation_dispersions", "separation_check",
    "DEFAULT_DISPERSIONS_TOML", "Dispersion",
    "load_dispersions", "default_dispersions", "dispersions_beside", "vehicle_dispersions",
    "check_representable",
    "as_dispersion", "PRODUCT_TILT_SIGMA_RAD",
]

@dataclass(frozen=True)
class SlotRow:
    """One row of :data:`SLOT_TABLE`: a Monte Carlo input column and what it does.

    Parameters
    ----------
    column : str
        Column of the sample table and CSV, its unit as suffix (``spin_rad_s``).
    label : str
        Chart label (``plots_margins``, contributions).
    slot : str or None
        Dispersion slot (``group.field`` of a dispersions file), None for a column
        computed from others.
    variate : int or None
        Index of the sample's uniform variate that slot draws (append-only, so
        existing draws never change).
    kernel : str or None
        Kernel parameter (:data:`stagesep_core.models.params.PARAM_NAMES`) the
        column sets; the vehicle attribute follows from ``PARAM_SOURCES``.
    models : {"all", "exact", "reduced"}
        Models whose kernel reads the column.
    check : str or None
        Registry parameter (:mod:`stagesep_core.inputs.parameters`) the column's values
        must satisfy (else the sample is rejected, status 90).
    nominal : bool
        The slot's nominal is the vehicle attribute ``slot`` (else computed).
    exact_only, vector : bool
        Only the exact model represents the slot; the slot is a component of the
        lower stage's product as a body-axis vector.
    regressor : bool
        A regressor of the contributions (False: it acts through other columns).
    """

    column: str
    label: str
    slot: str | None = None
    variate: int | None = None
    kernel: str | None = None
    models: str = "all"
    check: str | None = None
    nominal: bool = True
    exact_only: bool = False
    vector: bool = False
    regressor: bool = True


_R = SlotRow
#: THE table of Monte Carlo inputs, in column order.  Adding a dispersed parameter
#: = one row here with the next ``variate`` (after its registry entry and its
#: ``PARAM_SOURCES`` row); everything else derives from it.
SLOT_TABLE = (
    _R("upper_mass_slug", "upper-stage mass $m_1$", "upper.mass", 0, "m1", check="upper.mass"),
    _R("upper_ixx_slug_ft2", "upper roll inertia $I_{xx1}$", "upper.ixx", 1, "ixx1",
       check="upper.ixx"),
    _R("upper_iyy_slug_ft2", "upper pitch inertia $I_{yy1}$", "upper.iyy", 2, "iyy1",
       check="upper.iyy"),
    _R("lower_mass_slug", "lower-stage mass $m_2$", "lower.mass", 3, "m2", check="lower.mass"),
    _R("lower_ixx_slug_ft2", "lower roll inertia $I_{xx2}$", "lower.ixx", 4, "ixx2",
       check="lower.ixx"),
    _R("lower_iyy_slug_ft2", "lower pitch inertia $I_{yy2}$", "lower.iyy", 5, "iyy2",
       check="lower.iyy"),
    # |I_xz2| in the pitch plane (the reduced models'); checked so at any azimuth psi
    _R("lower_ixz_slug_ft2", "lower product of inertia $|I_{xz2}|$", "lower.ixz", 6, "ixz2",
       "reduced", check="lower.ixz", nominal=False),
    _R("lower_ixz_direction_deg", "direction of $I_{xz2}$", "lower.ixz_direction_deg", 7,
       nominal=False, regressor=False),
    _R("l1_ft", "rear-shoe arm $l_1$", "guide.l1", 8, "l1", check="guide.l1"),
    _R("shoe_spacing_ft", "shoe spacing", "guide.shoe_spacing", 9, "spacing",
       check="guide.shoe_spacing"),
    _R("l30_ft", "rail station $l_{30}$", "guide.l30", 10, "l30", check="guide.l30"),
    _R("phase1_travel_ft", "rail travel", "guide.phase1_travel", 11, "travel",
       check="guide.phase1_travel"),
    _R("spin_rad_s", "spin $p_0$", "conditions.spin", 12, "p0", check="conditions.spin"),
    _R("dx0_ft_s", r"separation velocity $\Delta\dot x_0$", "conditions.dx0", 13, "dx0",
       check="conditions.dx0"),
    _R("mu", r"friction $\mu$", "conditions.mu", 14, "mu", check="conditions.mu"),
    _R("u1_ft_s", "forward speed $u_1$", "conditions.u1", 15, "u1", check="conditions.u1"),
    _R("rate_phase_deg", "phase of the initial rates", "rates.phase_deg", 16, nominal=False,
       regressor=False),
    _R("rate_radius_rad_s", "size of the initial rates", "rates.radius", 17, nominal=False,
       regressor=False),
    _R("q0_rad_s", "initial rate $q_0$", kernel="q0", models="exact", regressor=False),
    _R("r0_rad_s", "initial rate $r_0$", kernel="r0", models="exact", regressor=False),
    # rotated by -psi: what the reduced models integrate
    _R("q0_model_rad_s", "initial rate $q_0$ (product-of-inertia axes)", kernel="q0",
       models="reduced", check="conditions.q0"),
    _R("r0_model_rad_s", "initial rate $r_0$ (product-of-inertia axes)", kernel="r0",
       models="reduced", check="conditions.r0"),
    # exact-model mass properties
    _R("upper_cg_offset_y_ft", "upper c.g. offset $y$", "upper.cg_offset_y", 20, "ey1",
       check="upper.cg_offset_y", exact_only=True),
    _R("upper_cg_offset_z_ft", "upper c.g. offset $z$", "upper.cg_offset_z", 21, "ez1",
       check="upper.cg_offset_z", exact_only=True),
    _R("lower_cg_offset_y_ft", "lower c.g. offset $y$", "lower.cg_offset_y", 22, "ey2",
       check="lower.cg_offset_y", exact_only=True),
    _R("lower_cg_offset_z_ft", "lower c.g. offset $z$", "lower.cg_offset_z", 23, "ez2",
       check="lower.cg_offset_z", exact_only=True),
    _R("upper_ixy_slug_ft2", "upper product $I_{xy1}$", "upper.ixy", 24, "ixy1",
       check="upper.ixy", exact_only=True),
    _R("upper_ixz_slug_ft2", "upper product $I_{xz1}$", "upper.ixz", 25, "ixz1",
       check="upper.ixz", exact_only=True),
    _R("upper_iyz_slug_ft2", "upper product $I_{yz1}$", "upper.iyz", 26, "iyz1",
       check="upper.iyz", exact_only=True),
    # the lower stage's product as a body-axis vector (I_xy2, I_xz2): |I_xz2| at psi
    _R("lower_ixy_body_slug_ft2", "lower product $I_{xy2}$ (body axes)", "lower.ixy_body", 27,
       "ixy2", "exact", nominal=False, vector=True),
    _R("lower_ixz_body_slug_ft2", "lower product $I_{xz2}$ (body axes)", "lower.ixz_body", 28,
       "ixz2", "exact", nominal=False, vector=True),
    # scaled with iyy (one rigid body); checked only when the vehicle gives izz
    _R("upper_izz_slug_ft2", "upper yaw inertia $I_{zz1}$", kernel="izz1", regressor=False),
    _R("lower_izz_slug_ft2", "lower yaw inertia $I_{zz2}$", kernel="izz2", regressor=False),
    # the sample's steady-coning centre (an absolute centre when dispersed)
    _R("rate_center_q_rad_s", "coning centre $q_c$", "rates.center_q", 18, nominal=False,
       regressor=False),
    _R("rate_center_r_rad_s", "coning centre $r_c$", "rates.center_r", 19, nominal=False,
       regressor=False),
)
#: The separation system's dispersed fields (issue 16 item 4) and their columns' unit suffixes:
#: per spring (k < 8) and per thrust table (lower, upper).
SPRING_DISPERSED = (("force", "_lb", "force"), ("radius", "_ft", "radius"),
                    ("azimuth", "_rad", "azimuth"))
THRUST_DISPERSED = (("level", "", "level"), ("time_shift", "_s", "time shift"),
                    ("offset_y", "_ft", "offset $y$"), ("offset_z", "_ft", "offset $z$"),
                    ("misalignment_y", "_rad", "misalignment $y$"),
                    ("misalignment_z", "_rad", "misalignment $z$"))
# labels count springs from 1, in the vehicle file's order (slots and columns from 0)
_SEP_ROWS = [(f"spring{k}_{f}", f"spring {k + 1} {what}", u)
             for k in range(_reg.MAX_SPRINGS) for f, u, what in SPRING_DISPERSED]
_SEP_ROWS += [(f"{g}_thrust_{f}", f"{g}-stage thrust {what}", u)
              for g in ("lower", "upper") for f, u, what in THRUST_DISPERSED]
# appended (existing draws unchanged): the kernel parameter is the slot's own name; the
# nominal is the vehicle's parameter vector (0 where the vehicle has no such spring/table)
SLOT_TABLE += tuple(_R(name + unit, label, f"separation.{name}", 29 + i, name, "exact",
                       nominal=False) for i, (name, label, unit) in enumerate(_SEP_ROWS))
del _R, _SEP_ROWS
#: Dispersable parameters, in slot (variate) order.
SLOTS = tuple(r.slot for r in sorted((r for r in SLOT_TABLE if r.slot), key=lambda r: r.variate))
#: The vector form of the lower stage's product of inertia (else magnitude + azimuth).
VECTOR_SLOTS = tuple(r.slot for r in SLOT_TABLE if r.vector)
#: Slots only the exact model represents (c.g. offsets, upper products; the vector form
#: is :data:`VECTOR_SLOTS`).
EXACT_ONLY_SLOTS = tuple(s for s in SLOTS if any(r.exact_only for r in SLOT_TABLE if r.slot == s))
#: The separation system's slots (issue 16; exact model only, like the system itself).
SEPARATION_SLOTS = tuple(s for s in SLOTS if s.startswith("separation."))


def slot_row(slot: str) -> SlotRow:
    """The :data:`SLOT_TABLE` row of dispersion ``slot``."""
    return next(r for r in SLOT_TABLE if r.slot == slot)


#: The default dispersions; numbers shown for Scanner case 1 (vehicle-sized entries say so).
DEFAULT_DISPERSIONS_TOML = """\
# stagesep Monte Carlo dispersions (the defaults, valid TOML: copy and edit).  Nominal
# values come from the vehicle.  dist = "normal" (mean = nominal unless given; sigma or
# sigma_pct; optional truncation low/high), "uniform" (low, high) or "fixed" (value).
# Entries marked (sized by the vehicle) show Scanner's numbers; for another vehicle the
# default computes them from that vehicle as stated.  Illustrative engineering choices:
# the paper gives no tolerances.  Numbers are in US units (slug, ft, lb) as here; a file
# may say units = "SI" (kg, m, N) at its top, and a study in SI refuses a file with numbers
# in units that does not say which.

[upper]                   # upper stage, slug, slug ft^2
mass = { dist = "normal", sigma_pct = 1.0 }    # weighed stage: 1 %
ixx  = { dist = "normal", sigma_pct = 3.0 }    # computed/measured inertia: 3 %
iyy  = { dist = "normal", sigma_pct = 3.0 }    # izz (if written) scales with iyy: one rigid body
# exact model only: c.g. offsets from the geometric axis, ft: 0.001 ft (0.3 mm), a tight
# balance tolerance
cg_offset_y = { dist = "normal", sigma = 0.001 }
cg_offset_z = { dist = "normal", sigma = 0.001 }
# exact model only: products of inertia, normal about the vehicle's, sigma = 5e-4 x
# (iyy - ixx) of the upper stage: a 5e-4 rad (0.03 deg) principal-axis tilt (sized by the
# vehicle; Scanner 0.09229 slug ft^2)
ixy = { dist = "normal", sigma = 0.09229 }
ixz = { dist = "normal", sigma = 0.09229 }
iyz = { dist = "normal", sigma = 0.09229 }

[lower]                   # lower stage (the spent booster)
mass = { dist = "normal", sigma_pct = 1.0 }
ixx  = { dist = "normal", sigma_pct = 3.0 }
iyy  = { dist = "normal", sigma_pct = 3.0 }
cg_offset_y = { dist = "normal", sigma = 0.001 }   # exact model only
cg_offset_z = { dist = "normal", sigma = 0.001 }
# The imbalance, the product of inertia (I_xy2, I_xz2) in body axes, as an unknown vector:
# two normal components about 0 with sigma = |I_xz2| sqrt(2/pi), so that its magnitude is
# Rayleigh with mean |I_xz2| (Table 1: 3.4) and its direction uniform (sized by the vehicle;
# Scanner 2.7128).  Exact model only.  The old form, a magnitude and an azimuth (also the
# default of the reduced models, whose azimuth stays at the nominal):
#   ixz = { dist = "normal", sigma_pct = 30.0, low = 0.0 }
#   ixz_direction_deg = { dist = "uniform", low = 0.0, high = 360.0 }
ixy_body = { dist = "normal", mean = 0.0, sigma = 2.7128 }
ixz_body = { dist = "normal", mean = 0.0, sigma = 2.7128 }

[conditions]
# spin 7 %: a fin-spun stage's spin varies widely (the paper stresses it; notebook 3 scans
# +-33 %); 7 % puts +-21 % at 3 sigma
spin = { dist = "normal", sigma_pct = 7.0 }                 # p0, rad/s
dx0  = { dist = "normal", sigma_pct = 5.0, low = 1.0 }      # separation velocity, ft/s
mu   = { dist = "uniform", low = 0.05, high = 0.15 }        # shoe/rail friction (unknown)

[rates]
# Initial rates = the sample's own steady-coning centre (from its sampled mass properties,
# spin and imbalance direction; Scanner: the Eq. (63) centre (0, 0.0285) at the nominal)
# + a nutation vector of amplitude `radius` and phase `phase_deg` measured from the
# imbalance's direction.  radius: mean = the vehicle's own nominal amplitude (its (q0, r0)
# about its own centre; Scanner 0.0495 rad/s, the Eq. (63) radius), 10 % scatter.
phase_deg = { dist = "uniform", low = 0.0, high = 360.0 }
radius    = { dist = "normal", sigma_pct = 10.0, low = 0.0 }

# [separation]: a vehicle with springs or thrust tables (exact model only; Scanner has none)
# gets, for each spring k it has and each table it has (SEPARATION_SIGMAS):
#   spring{k}_force = { dist = "normal", sigma_pct = 3.0, low = 0.0 }   # lb, independent
#   spring{k}_radius = { dist = "normal", sigma = 0.003, low = 0.0 }    # ft
#   spring{k}_azimuth = { dist = "normal", sigma = 0.0087 }              # rad (0.5 deg)
#   lower_thrust_level = { dist = "normal", sigma_pct = 10.0, low = 0.0 }  # also upper_
#   lower_thrust_time_shift = { dist = "normal", sigma = 0.01 }          # s
#   lower_thrust_offset_y = { dist = "normal", sigma = 0.003 }           # ft (and _z)
#   lower_thrust_misalignment_y = { dist = "normal", sigma = 0.0017 }    # rad (0.1 deg; and _z)
"""

#: Scatter of the upper stage's principal-axis tilt behind the default product dispersions, rad.
PRODUCT_TILT_SIGMA_RAD = 5e-4


#: Least probability a truncated normal must keep between ``low`` and ``high`` (a
#: truncation ~6 sigma beyond the mean keeps 1e-9: its draws are no longer normal).
_MIN_TRUNCATED_MASS = 1e-9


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
        if not b - a > _MIN_TRUNCATED_MASS:      # else every draw is +-inf (ndtri(1))
            side = "low" if self.low is not None and a > 0.5 else "high"
            raise InputError(f"{self.name}.{side}", getattr(self, side),
                             f"keeps {max(b - a, 0.0):.2g} of the normal's probability (mean "
                             f"{mean:g}, sigma {sigma:g}, truncated to [{self.low}, {self.high}]); "
                             f"the truncation must keep more than {_MIN_TRUNCATED_MASS:g} of it")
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
    parameter's range (:mod:`stagesep_core.inputs.parameters`); a normal's truncation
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


def as_dispersion(name, d) -> Dispersion:
    """Check one entry of a dispersions dict given to the API (same rules as a file)."""
    if name not in SLOTS:
        raise InputError("dispersions", name, f"unknown slot; allowed: {', '.join(SLOTS)}")
    if not isinstance(d, Dispersion):
        raise InputError(f"dispersions[{name!r}]", d, "must be a Dispersion")
    if d.name != name:
        raise InputError(f"dispersions[{name!r}]", d.name, "is the Dispersion of another slot")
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


def default_dispersions(model: str = "exact", vehicle: Vehicle | None = None) -> dict:
    """The default dispersions, ``{slot: Dispersion}``, of :data:`DEFAULT_DISPERSIONS_TOML`
    sized by ``vehicle`` (default Scanner case 1).

    For ``exact``: the imbalance as a vector (sigma = |I_xz2| sqrt(2/pi) per component)
    and the upper stage's products (sigma = 5e-4 (iyy - ixx)).  For the reduced models
    (which carry the product in the pitch plane) the exact-only slots are dropped and the
    imbalance is the old magnitude form, its azimuth at the nominal (see
    :func:`check_representable`).
    """
    out = _parse_dispersions(tomllib.loads(DEFAULT_DISPERSIONS_TOML), "defaults")
    v = vehicle or scanner(1)
    if model == "exact":
        sigma = PRODUCT_TILT_SIGMA_RAD * abs(v.upper.iyy - v.upper.ixx)   # tilt ~ I_xz/(I_yy-I_xx)
        for f in ("ixy", "ixz", "iyz"):
            out[f"upper.{f}"] = Dispersion(f"upper.{f}", "normal", sigma=sigma)
        s = math.hypot(v.lower.ixy, v.lower.ixz) * math.sqrt(2.0 / math.pi)  # Rayleigh mean = |I|
        for slot in VECTOR_SLOTS:
            out[slot] = Dispersion(slot, "normal", mean=0.0, sigma=s)
        out.update(separation_dispersions(v))
        return out
    for slot in EXACT_ONLY_SLOTS + VECTOR_SLOTS:
        out.pop(slot, None)
    out["lower.ixz"] = Dispersion("lower.ixz", "normal", sigma_pct=30.0, low=0.0)
    return out


#: Default scatter of a separation system's fields (issue 16 item 4): (kind, sigma) in core
#: units.  Illustrative engineering choices (the paper has no separation system): spring
#: forces 3 % (a matched set), spring position 0.003 ft (1 mm) and 0.5 deg, thrust level
#: 10 % and timing 0.01 s (a tail-off), line of action 0.1 deg and 0.003 ft.
SEPARATION_SIGMAS = {"force": ("sigma_pct", 3.0), "radius": ("sigma", 0.003),
                     "azimuth": ("sigma", math.radians(0.5)), "level": ("sigma_pct", 10.0),
                     "time_shift": ("sigma", 0.01), "offset_y": ("sigma", 0.003),
                     "offset_z": ("sigma", 0.003), "misalignment_y": ("sigma", math.radians(0.1)),
                     "misalignment_z": ("sigma", math.radians(0.1))}


def separation_check(slot: str) -> str:
    """Separation-registry entry (:func:`stagesep_core.inputs.parameters.separation_parameter`) the
    values of a :data:`SEPARATION_SLOTS` slot must satisfy (``springs.force``)."""
    name = slot.split(".", 1)[1]
    if name.startswith("spring"):
        return "springs." + name.split("_", 1)[1]
    return "thrust." + name.split("_thrust_", 1)[1]


def _present(slot: str, vehicle: Vehicle) -> bool:
    """The vehicle has the spring or thrust table of separation ``slot``."""
    sep, name = vehicle.separation, slot.split(".", 1)[1]
    if sep is None:
        return False
    if name.startswith("spring"):
        return int(name[6:].split("_", 1)[0]) < len(sep.springs)
    return getattr(sep, name.split("_thrust_", 1)[0] + "_thrust") is not None


def separation_dispersions(vehicle: Vehicle | None) -> dict:
    """Default dispersions of ``vehicle``'s separation system, ``{slot: Dispersion}`` (empty
    without one): :data:`SEPARATION_SIGMAS` for each of its springs (each force independent)
    and thrust tables; forces, radii and levels truncated at 0 (never negative)."""
    if vehicle is None or not vehicle.has_separation_system:
        return {}
    out = {}
    for slot in SEPARATION_SLOTS:
        if not _present(slot, vehicle):
            continue
        field_ = separation_check(slot).split(".", 1)[1]
        kind, sigma = SEPARATION_SIGMAS[field_]
        low = 0.0 if field_ in ("force", "radius", "level") else None
        out[slot] = Dispersion(slot, "normal", low=low, **{kind: sigma})
    return out


def dispersions_beside(vehicle_path) -> Path | None:
    """A vehicle's own dispersions: ``<stem>-dispersions.toml`` beside its file, if any."""
    if vehicle_path is None:
        return None
    p = Path(vehicle_path)
    own = p.with_name(f"{p.stem}-dispersions.toml")
    return own if own.is_file() else None


def _si_factor(slot: str) -> float:
    """SI value = core value x this, for the numbers of ``slot``'s dispersion (1: none)."""
    from ..inputs.units import column

    rows = [r for r in SLOT_TABLE if r.slot == slot]
    return column(rows[0].column, "SI")[1] if rows else 1.0


def _first_dimensional(doc: dict) -> str | None:
    """``"upper.cg_offset_y.sigma"``: the first number of ``doc`` that has a unit."""
    for group, table in doc.items():
        for key, spec in (table.items() if isinstance(table, dict) else ()):
            if isinstance(spec, dict) and _si_factor(f"{group}.{key}") != 1.0:
                for k, v in spec.items():
                    if k not in ("dist", "sigma_pct") and isinstance(v, (int, float)) \
                            and not isinstance(v, bool):
                        return f"{group}.{key}.{k}"
    return None


def _to_core(doc: dict, units: str) -> dict:
    """A dispersions table written in ``units`` ("US" or "SI") in the core's units: each
    slot's numbers (not ``sigma_pct``) divided by the SI factor of its column's unit."""
    if units != "SI":
        return doc
    out = {}
    for group, table in doc.items():
        if not isinstance(table, dict):
            out[group] = table
            continue
        out[group] = {}
        for key, spec in table.items():
            f = _si_factor(f"{group}.{key}")
            if isinstance(spec, dict) and f != 1.0:
                spec = {k: (v / f if k not in ("dist", "sigma_pct") and not isinstance(v, bool)
                            and isinstance(v, (int, float)) else v) for k, v in spec.items()}
            out[group][key] = spec
    return out


def vehicle_dispersions(given=None, vehicle_path=None, units: str | None = None) -> dict | None:
    """The dispersions a run uses, ``{slot: Dispersion}`` or None for the defaults.

    Precedence: ``given`` (a file, ``--dispersions``) > the vehicle file's own
    ``[dispersions]`` table (the format of a dispersions file, one sub-table per group,
    in the vehicle file's ``units``) > ``<stem>-dispersions.toml`` beside the vehicle
    file (:func:`dispersions_beside`) > None (:func:`default_dispersions`).  ``units``:
    the study's ("US"/"SI"; default the vehicle file's), for :func:`load_dispersions`.
    """
    if units is None:
        from ..inputs.units import file_system

        units = file_system(vehicle_path) if vehicle_path is not None else "US"
    if given is not None:
        return load_dispersions(given, units)
    if vehicle_path is not None and Path(vehicle_path).is_file():
        from ..inputs.vehicle_io import read_toml

        data = read_toml(vehicle_path, "--vehicle")
        if "dispersions" in data:
            table = data["dispersions"]
            source = f"{vehicle_path}: [dispersions]"
            if not isinstance(table, dict):
                raise InputError(source, table, "must be a table of groups, e.g. "
                                 "[dispersions.conditions]")
            return _parse_dispersions(_to_core(table, data.get("units")), source)
    beside = dispersions_beside(vehicle_path)
    return None if beside is None else load_dispersions(beside, units)


def check_representable(dispersions: dict, model: str, vehicle: Vehicle) -> None:
    """Refuse dispersions a reduced model cannot represent.

    The reduced models carry the lower stage's product in the pitch plane and integrate a
    sample at azimuth psi in axes rotated by psi.  Friction, Eq. (26) mu (|f| + |g|), is
    not invariant under that rotation (its rails are at 0/90 deg): at a psi that is not a
    multiple of 90 deg its friction is wrong (Scanner: a phase-1 friction peak of 84 lb
    against the exact model's 116 lb).  So with friction a reduced model refuses a
    dispersed psi (or the vector form); the exact-only slots are refused too.  Any model
    refuses a dispersed spring or thrust table the vehicle does not have.
    """
    for slot in SEPARATION_SLOTS:                  # any model: a spring the vehicle lacks
        if slot in dispersions and not _present(slot, vehicle):
            raise InputError(f"dispersions: {slot}", dispersions[slot].dist,
                             "the vehicle has no such spring or thrust table (its [[springs]], "
                             "[lower.thrust], [upper.thrust]); disperse only those it has")
    if model == "exact":
        return
    for slot in EXACT_ONLY_SLOTS + VECTOR_SLOTS:
        d = dispersions.get(slot)
        if d is not None and slot in EXACT_ONLY_SLOTS and _is_zero_or_nominal(d):
            continue
        if d is not None:
            raise InputError(f"dispersions: {slot}", d.dist,
                             f"model {model!r} cannot represent it (the product of inertia lies "
                             "in its pitch plane, no c.g. offsets); use --model exact")
    mu = dispersions.get("conditions.mu")
    friction = (vehicle.conditions.mu != 0.0) if mu is None else not (
        mu.dist == "fixed" and (mu.value or 0.0) == 0.0)
    psi = dispersions.get("lower.ixz_direction_deg")
    if friction and psi is not None:
        value = psi.value if psi.dist == "fixed" else None
        if value is None or value % 90.0 != 0.0:
            raise InputError("dispersions: lower.ixz_direction_deg", psi.dist,
                             f"model {model!r} rotates the problem by psi, and its friction "
                             "Eq. (26) mu(|f| + |g|) is then wrong at psi not a multiple of "
                             "90 deg (Scanner: friction peak 84 lb against exact's 116 lb); use "
                             "--model exact, a fixed psi at a multiple of 90 deg, or mu fixed 0")


def _is_zero_or_nominal(d: Dispersion) -> bool:
    return d.dist == "fixed" and d.value in (None, 0.0)


def load_dispersions(path, study_units: str = "US") -> dict:
    """Dispersions of a TOML file, ``{slot: Dispersion}`` (see module docs).

    Its numbers are in its own ``units = "US"`` or ``"SI"``; a file without it is in US
    units, and for a study in SI (``study_units``) it is refused when it has a number
    with a unit: read as US it would silently mean other values than an SI user wrote.
    """
    from ..inputs.vehicle_io import read_toml

    doc = dict(read_toml(path, "--dispersions"))
    own = doc.pop("units", None)
    if own is not None and own not in ("US", "SI"):
        raise InputError(f"{path}: units", own, 'must be "US" (slug, ft, lb) or "SI" (kg, m, N)')
    if own is None and study_units == "SI":
        number = _first_dimensional(doc)
        if number is not None:
            raise InputError("--dispersions", str(path), f"gives {number} with a unit but no "
                             'units = "US" or "SI"; the study is in SI: write units = "SI" '
                             '(or "US") at the top of the file')
    return _parse_dispersions(_to_core(doc, own or "US"), str(path))


