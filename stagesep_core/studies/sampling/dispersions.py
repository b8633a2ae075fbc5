"""Dispersions of the Monte Carlo: one per slot, its distribution and its checks.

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

The slots are :mod:`.slots`'s, the defaults :mod:`.defaults`', the files :mod:`.files`'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...inputs import parameters as _reg
from ...inputs.vehicle import InputError, Vehicle
from .slots import EXACT_ONLY_SLOTS, SEPARATION_SLOTS, SLOTS, VECTOR_SLOTS, present

__all__ = ["Dispersion", "parse_dispersions", "as_dispersion", "check_representable"]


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


def parse_dispersions(doc: dict, source: str) -> dict:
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
        if slot in dispersions and not present(slot, vehicle):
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
