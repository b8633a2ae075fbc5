"""Monte Carlo dispersion analysis of the separation.

Every sample k draws its random numbers from its own generator,
``numpy.random.default_rng([seed, k])``: sample k is the same whatever the
number of samples, the chunking or the executor.  Each generator yields one
uniform variate per slot of :data:`~stagesep_core.studies.dispersions.SLOTS` (always all
of them, in this fixed order): switching one dispersion on or off does not
change the draws of the others.  The dispersions and their defaults live in
:mod:`stagesep_core.studies.dispersions`.

Product of inertia direction
----------------------------
The lower stage's product of inertia has an azimuth ψ about the roll axis:
in body axes ``(I_xy2, I_xz2) = |I_xz2| (−sin ψ, cos ψ)``.  It is drawn either
as a magnitude and ψ, or as the vector itself (two normal components: a
Rayleigh magnitude, a uniform ψ).  The ``exact`` model integrates the
body-axis products and rates, so ψ moves the product relative to the rails as
on a real vehicle.  The reduced models carry the product in the pitch plane and
integrate each sample in axes rotated by ψ, ``(q', r') = R(−ψ) (q, r)``; every
part of them is symmetric about the roll axis except friction, Eq. (26),
``μ(|f| + |g|)``, so with friction they refuse a dispersed ψ
(:func:`~stagesep_core.studies.dispersions.check_representable`).

Initial rates
-------------
Each sample starts at its own steady-coning centre plus a nutation vector.
The centre is where a spinning combined vehicle with a product of inertia has
its angular velocity on a principal axis: Eq. (2) with Eqs. (5), (7) and
q̇ = ṙ = 0 (no İ term) gives ``r_c = p0 |I_xz2| / (I_T − I_xxT)`` in the
product's plane, I_T the combined transverse inertia at t = 0, so in body
axes ``R(ψ) (0, r_c)``.  For Scanner's cases the paper's Langley simulation
gives the centre, Eq. (63): (0, 0.0285); the formula gives 0.0276 for the
nominal, so for a vehicle whose rates lie on that circle the formula is scaled
by 0.0285/0.0276 and Scanner's nominal cases sit exactly on Eq. (63).  The
nutation vector is ``a R(ψ) (sin φ, cos φ)``, φ measured from the product's
direction, the amplitude a about the vehicle's own nominal amplitude.  So a
sample at ψ is the sample at ψ = 0 turned about the roll axis (tested: with
no friction, offsets or upper products every scalar output is the same at any
ψ).
"""

from __future__ import annotations

import dataclasses
import math
import operator
import os
from dataclasses import dataclass, field

import numpy as np

from . import dispersions as _disp
from ..inputs import parameters as _reg
from ..models.table import BATCH_MODELS, DEFAULT_MODEL
from ..runs.runner import (Table, as_executor as _as_executor, batch_chunk as _batch_chunk,
                   check_chunk_size as _check_chunk_size, check_model as _check_model,
                   chunk_slices as _chunk_slices, default_chunk as _default_chunk,
                   integrator_options, plan_work, run_chunks, simulate_chunk as _simulate_chunk)
from .dispersions import (DEFAULT_DISPERSIONS_TOML, SEPARATION_SLOTS, SLOT_TABLE, SLOTS,
                          VECTOR_SLOTS, Dispersion, default_dispersions, load_dispersions,
                          separation_dispersions)
from ..runs.result import HEADLINE_KEYS
from ..inputs.vehicle import EQ63_CENTER_R, EQ63_RADIUS, InputError, Vehicle, scanner

__all__ = [
    "SLOTS",
    "DEFAULT_DISPERSIONS_TOML",
    "DEFAULT_CONING_LIMIT_DEG",
    "Dispersion",
    "load_dispersions",
    "default_dispersions",
    "separation_dispersions",
    "sample_inputs",
    "monte_carlo",
    "MonteCarloResult",
    "binomial_interval",
    "INPUT_COLUMNS",
    "coning_centre",
    "inputs_from_uniforms",
]

#: Columns of the sample inputs in a Monte Carlo table (before the headline keys).
INPUT_COLUMNS = ("sample",) + tuple(r.column for r in SLOT_TABLE)

#: Default limit of the coning angle at rear release (Eq. 60) for the
#: exceedance probability, deg.  The paper gives none; 10 deg is a round
#: number above the nominal Scanner cases.
DEFAULT_CONING_LIMIT_DEG = 10.0


# ==========================================================================
# Sampling
# ==========================================================================
def _on_eq63(vehicle: Vehicle) -> bool:
    """The vehicle's rates lie on the Eq. (63) circle (Scanner's cases, to the 0.1 % of
    the radius their printed values hold)."""
    c = vehicle.conditions
    return abs(math.hypot(c.q0, c.r0 - EQ63_CENTER_R) - EQ63_RADIUS) <= 1e-3 * EQ63_RADIUS


def _coning_r(mass1, mass2, ixx1, ixx2, it1, it2, l1, l30, spin, product):
    """Steady-coning rate r_c = p0 |I_xz2| / (I_T - I_xxT) (Eq. 2 with Eqs. 5, 7 and
    q' = r' = 0), I_T the combined transverse inertia at t = 0 (it = (iyy + izz)/2)."""
    m12 = mass1 * mass2 / (mass1 + mass2)
    lever = l1 + l30                                        # Eq. (8) at s = 0
    den = it1 + it2 + m12 * lever * lever - (ixx1 + ixx2)   # Eqs. (5), (7)
    return spin * product / den


def _vehicle_coning_r(vehicle: Vehicle) -> float:
    up, lo, g, c = vehicle.upper, vehicle.lower, vehicle.guide, vehicle.conditions
    it = [(s.iyy + (s.iyy if s.izz is None else s.izz)) / 2.0 for s in (up, lo)]
    return float(_coning_r(up.mass, lo.mass, up.ixx, lo.ixx, it[0], it[1], g.l1, g.l30,
                           c.spin, math.hypot(lo.ixy, lo.ixz)))


def coning_centre(vehicle: Vehicle) -> tuple:
    """Nominal steady-coning centre (q, r) of the initial rates in body axes, rad/s:
    Eq. (63)'s (0, 0.0285) for Scanner's cases, else ``R(psi) (0, r_c)`` from the
    vehicle's own mass properties, spin and imbalance (module docs)."""
    lo = vehicle.lower
    psi = math.atan2(-lo.ixy, lo.ixz)
    rc = EQ63_CENTER_R if _on_eq63(vehicle) else _vehicle_coning_r(vehicle)
    return -rc * math.sin(psi), rc * math.cos(psi)


def _centre_scale(vehicle: Vehicle) -> float:
    """Factor on the formula's r_c: Eq. (63)'s centre over the formula's for Scanner."""
    if not _on_eq63(vehicle):
        return 1.0
    rc = _vehicle_coning_r(vehicle)
    return EQ63_CENTER_R / rc if rc else 1.0


def _nominals(vehicle: Vehicle) -> dict:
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


#: The separation slots' rows (issue 16): kernel parameter = slot name, exact model only.
_SEP_ROWS = tuple(r for r in SLOT_TABLE if r.slot in SEPARATION_SLOTS)


def _separation_nominals(vehicle: Vehicle) -> dict:
    """Nominals of the separation slots: the vehicle's parameter vector (0 where it has no
    such spring or thrust table, as the kernel reads it)."""
    from ..models.params import index, params_from_vehicle

    P = params_from_vehicle(vehicle)
    return {r.slot: float(P[index(r.kernel)]) for r in _SEP_ROWS}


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
    nom = _nominals(vehicle)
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
        rc = _centre_scale(vehicle) * _coning_r(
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


#: Sample columns checked by the registry, as its dotted names (q0/r0: the
#: rates the model integrates).
_COLUMN_PARAM = {r.column: r.check for r in SLOT_TABLE if r.check}


def _validity(X: np.ndarray, vehicle: Vehicle) -> tuple:
    """(status 0 or 90, {row: reason}) per sample row of :func:`sample_inputs`:
    a sample is rejected exactly when :class:`Vehicle` would reject it (the
    registry's ranges and cross rules, :func:`stagesep_core.inputs.parameters.check_arrays`)."""
    # (the lower stage's product is checked as |I_xz2| in the pitch plane: the same
    # principal moments as its body-axis products at any direction psi)
    cols = {name: X[:, INPUT_COLUMNS.index(col)] for col, name in _COLUMN_PARAM.items()}
    for g, stage in (("upper", vehicle.upper), ("lower", vehicle.lower)):
        cols[f"{g}.izz"] = (np.full(X.shape[0], np.nan) if stage.izz is None
                            else X[:, INPUT_COLUMNS.index(f"{g}_izz_slug_ft2")])
        if f"{g}.ixy" not in cols:
            cols[f"{g}.ixy"] = np.full(X.shape[0], stage.ixy)
        if f"{g}.iyz" not in cols:
            cols[f"{g}.iyz"] = np.full(X.shape[0], stage.iyz)
    if vehicle.has_separation_system:     # issue 16: release from rest (dx0 = 0) allowed
        dx0 = cols["conditions.dx0"]
        cols["conditions.dx0"] = np.where(dx0 == 0.0, 1.0, dx0)
    ok, why = _reg.check_arrays(cols)
    why_si = {}
    for r in _SEP_ROWS if vehicle.has_separation_system else ():    # its springs' ranges
        p = _reg.separation_parameter(_disp.separation_check(r.slot))
        x = X[:, INPUT_COLUMNS.index(r.column)]
        for i in np.flatnonzero(ok & ~p.contains(x)):
            ok[i], why[i] = False, f"{r.slot} = {x[i]:.6g}: {p.violation(x[i])}"
            si = x[i] * p.si_factor
            why_si[i] = f"{r.slot} = {si:.6g}: {p.violation(si, si=True)}"
    reasons = {int(i): Reason(f"invalid input: {why[i]}",
                              f"invalid input: {why_si.get(i) or _text_in_si(why[i], cols, i)}")
               for i in np.flatnonzero(~ok)}
    return np.where(ok, 0, 90).astype(np.int64), reasons


class Reason(str):
    """Why a sample was rejected, in core (US) units as :class:`InputError` words it;
    :attr:`si`: the same in SI (an SI study's CSV, :meth:`MonteCarloResult.to_csv`)."""

    def __new__(cls, text: str, si: str):
        self = super().__new__(cls, text)
        self.si = si
        return self

    def __reduce__(self):              # through process and dask executors
        return Reason, (str(self), self.si)


def _text_in_si(text: str, cols: dict, i: int) -> str:
    """Reason ``text`` of sample ``i`` (``check_arrays``: ``"upper.ixx = 9.22: ..."``) in SI,
    as a vehicle file in SI is answered: a range from the registry in SI, a rule between
    values (triangle, definiteness) converted by ``vehicle_io.in_si``."""
    from ..inputs.vehicle_io import in_si

    name, rest = text.split(" = ", 1)
    p, x = _reg.get(name), cols[name][i]
    if not (p.contains(x) or (p.nullable and np.isnan(x))):     # ranges are checked first
        si = x * p.si_factor
        return f"{name} = {si:.6g}: {p.violation(si, si=True)}"
    value, allowed = rest.split(": ", 1)
    exc = in_si(InputError(name, float(value), allowed))
    return f"{exc.parameter} = {float(exc.value):.6g}: {exc.allowed}"


def _params(X: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> np.ndarray:
    """Kernel parameter array (n_params, n) of sample rows (slots the dispersions do not
    reach keep the template's values; I_zz is the sample's: I_yy, or the template's
    I_zz scaled with I_yy)."""
    from ..models.params import PARAM_NAMES, params_from_vehicle

    c = {k: X[:, i] for i, k in enumerate(INPUT_COLUMNS)}
    exact = model == "exact"
    rows = _kernel_columns(model)
    nominal = params_from_vehicle(template)
    P = np.empty((len(PARAM_NAMES), X.shape[0]))
    for i, name in enumerate(PARAM_NAMES):
        P[i] = c[rows[name]] if name in rows else nominal[i]
    if not exact:
        P[PARAM_NAMES.index("ixy2")] = 0.0          # the product lies in the pitch plane
    return P


def _kernel_columns(model: str) -> dict:
    """``{kernel parameter: column}`` that ``model`` reads from a sample row."""
    which = "exact" if model == "exact" else "reduced"
    return {r.kernel: r.column for r in SLOT_TABLE if r.kernel and r.models in ("all", which)}


def sample_vehicle(row: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> Vehicle:
    """The vehicle that sample ``row`` integrates: for ``exact`` the body-axis products
    and rates, for the reduced models the pitch-plane I_xz2 and the rotated rates (the
    columns :func:`_params` reads, set on the vehicle attributes of ``PARAM_SOURCES``)."""
    from ..models.params import PARAM_SOURCES

    c = dict(zip(INPUT_COLUMNS, row.tolist()))
    attrs = dict(PARAM_SOURCES)
    changes = {}
    for name, column in _kernel_columns(model).items():
        group, fname = attrs[name].split(".")
        if group == "separation":           # set below, on the vehicle's separation system
            continue
        if fname == "yaw_inertia":          # I_zz: the sample's only if the vehicle gives one
            if getattr(template, group).izz is None:
                continue
            fname = "izz"
        changes[_reg.get(f"{group}.{fname}").flat] = c[column]
    if model != "exact":
        changes["lower_ixy"] = 0.0          # the product lies in the pitch plane
    elif template.has_separation_system:
        changes["separation"] = _sample_separation(template.separation, c)
    return template.replace(**changes, name=f"Monte Carlo sample {int(c['sample'])}")


def _sample_separation(sep, c: dict):
    """The separation system of sample columns ``c``: its springs and thrust tables with the
    sampled values of the :data:`SEPARATION_SLOTS` columns (issue 16)."""
    vals = {r.kernel: c[r.column] for r in _SEP_ROWS}
    springs = tuple(dataclasses.replace(sp, **{f: vals[f"spring{k}_{f}"] for f, _, _ in
                                               _disp.SPRING_DISPERSED})
                    for k, sp in enumerate(sep.springs))
    tables = {}
    for g in ("lower", "upper"):
        t = getattr(sep, f"{g}_thrust")
        tables[f"{g}_thrust"] = None if t is None else dataclasses.replace(
            t, **{f: vals[f"{g}_thrust_{f}"] for f, _, _ in _disp.THRUST_DISPERSED})
    return dataclasses.replace(sep, springs=springs, **tables)


def _mc_chunk(seed, k0, k1, dispersions, vehicle, model, options):
    """Worker: samples k0..k1-1 -> (inputs, data, status)."""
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
    k, n = _whole("k", k, 0), _whole("n", n, 0)
    if k > n:
        raise InputError("k", k, f"must be <= n = {n} (successes out of n trials)")
    if n == 0:
        return (float("nan"), float("nan"))          # no trials: no interval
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

    def to_csv(self, path_or_file, units: str = "US") -> None:
        """:meth:`Table.to_csv`; with ``units="SI"`` a rejected sample's reason is in SI too
        (``upper.ixx = 0.02: ... kg m^2``), as the columns."""
        shown = self if units != "SI" else dataclasses.replace(
            self, reasons={k: getattr(v, "si", v) for k, v in self.reasons.items()})
        Table.to_csv(shown, path_or_file, units)

    def percentiles(self, q=(1, 5, 50, 95, 99), keys=HEADLINE_KEYS) -> dict:
        """``{key: {q: value}}`` over the completed samples (NaN if none)."""
        for p in q:
            if not 0.0 <= _reg.as_number("q", p) <= 100.0:      # NaN too
                raise InputError("q", p, "each percentile must be in [0, 100]")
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

        Over all samples: a sample that failed or gave no finite value counts as an
        exceedance (the verdict's rule, :data:`stagesep_core.studies.verdict.FAILED_SAMPLE_RULE`);
        ``n_failed`` says how many.
        """
        limit_deg = check_limit(limit_deg, key, label="limit_deg")
        x = self.column(key)
        failed = ~self.ok | ~np.isfinite(x)
        n = int(x.size)
        k = int(np.sum(failed | (np.where(failed, 0.0, x) > limit_deg)))
        lo, hi = binomial_interval(k, n, confidence, method)
        return {"key": key, "limit": float(limit_deg), "exceed": k, "n": n,
                "p": (k / n if n else float("nan")), "ci_low": lo, "ci_high": hi,
                "confidence": confidence, "method": method,
                "n_failed": int(failed.sum()), "failed_count_as_exceedances": True}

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
        As in :func:`stagesep_core.studies.sweeps.sweep`.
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
        dispersions = {k: _disp.as_dispersion(k, d) for k, d in dispersions.items()}
    elif isinstance(dispersions, (str, os.PathLike)):
        dispersions = load_dispersions(dispersions)
    else:
        raise InputError("dispersions", type(dispersions).__name__,
                         "must be a dict {slot: Dispersion}, a TOML file name or None")
    vehicle = scanner(1) if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", type(vehicle).__name__, "must be a Vehicle")
    _disp.check_representable(dispersions, model, vehicle)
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
