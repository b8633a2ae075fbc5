"""Which dispersion drives each output: regression on samples, ±1σ sensitivities.

Two complementary answers (definitions and limits in ``docs/verdicts.md``):

* :func:`regression_contributions` -- from Monte Carlo samples, an ordinary
  least-squares fit of each output on the dispersed inputs, standardised:
  ``(y - ȳ)/s_y = Σ_j SRC_j (x_j - x̄_j)/s_xj + ε``.  ``SRC_j`` (the standardised
  regression coefficient) is the change of y, in standard deviations of y,
  per standard deviation of x_j; for independent inputs ``Σ SRC_j² = R²``, and
  ``share_j = SRC_j² / Σ_k SRC_k²`` is input j's share of the variance the
  linear fit explains.  R² says how much of the scatter a linear model
  explains at all: a small R² means the ranking describes a minor part of it.
* :func:`one_at_a_time` -- around the nominal vehicle, each dispersion moved
  by -1σ and +1σ (σ of its definition in :mod:`stagesep_core.studies.montecarlo`) with
  all others nominal, run through :func:`stagesep_core.studies.sweeps.sweep_cases`.
  Local and free of sampling noise, but blind to interactions.

* :func:`sobol_indices` -- variance-based first-order and total Sobol indices
  of each output over the dispersed inputs (SALib's Saltelli/Sobol' design and
  estimators, the batch engine as the model): global, interactions included
  (total - first order), no linearity assumed.
* :func:`tail_drivers` -- what the worst 1 - p of the samples have in common:
  each input's mean in that tail minus its mean over all, in standard
  deviations.  Variance shares rank the spread; this ranks the tail the
  verdict is about.  Azimuths enter as their Cartesian components (cos, sin).

All return data only (plotting is elsewhere), ranked by size of effect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import montecarlo as _mc
from .dispersions import SLOT_TABLE, check_representable
from ..models.headline import EXACT_ONLY_KEYS
from ..models.params import params_batch
from ..runs.result import HEADLINE_KEYS
from ..runs.runner import sweep_cases
from ..inputs import parameters as _reg
from ..inputs.vehicle import InputError, Vehicle, scanner

__all__ = [
    "DERIVED_INPUT_COLUMNS",
    "InputContribution",
    "RegressionContributions",
    "regression_contributions",
    "one_sigma_values",
    "Sensitivity",
    "OneAtATime",
    "one_at_a_time",
    "SobolIndices",
    "sobol_indices",
    "TailDriver",
    "tail_drivers",
]

#: Monte Carlo input columns left out of the default regression: the sample
#: index, and columns that enter the model only through others (the rates'
#: phase and radius and the product of inertia's azimuth ψ act through the
#: integrated rates ``q0_model_rad_s, r0_model_rad_s``; the body-axis rates
#: are those rotated back).  Regressing on what the model integrates keeps the
#: regressors functionally distinct.
DERIVED_INPUT_COLUMNS = ("sample",) + tuple(r.column for r in SLOT_TABLE if not r.regressor)


# ==========================================================================
# (a) Standardised regression on Monte Carlo samples
# ==========================================================================
@dataclass
class InputContribution:
    """One input's part in one output (a row of :class:`RegressionContributions`).

    Attributes
    ----------
    input : str
        Input column.
    coefficient : float
        Regression coefficient dy/dx, output units per input unit.
    src : float
        Standardised regression coefficient β s_x / s_y.
    share : float
        SRC² / Σ SRC²: share of the explained variance (sums to 1 over inputs).
    """

    input: str
    coefficient: float
    src: float
    share: float


@dataclass
class RegressionContributions:
    """Ranked contributions of the inputs to one output.

    Attributes
    ----------
    output : str
    n : int
        Samples used.
    n_excluded : int
        Samples left out (did not complete, or non-finite output) -- reported,
        since a fit cannot use them.
    r2 : float
        Coefficient of determination of the linear fit.
    rows : list of InputContribution
        Ranked by |SRC|, largest first.
    """

    output: str
    n: int
    n_excluded: int
    r2: float
    rows: list

    def to_json(self) -> dict:
        """Plain dict."""
        return {"output": self.output, "n": self.n, "n_excluded": self.n_excluded,
                "r2": self.r2, "rows": [vars(r).copy() for r in self.rows]}

    def format_table(self) -> str:
        """Aligned text, one line per input."""
        head = f"{self.output}: R^2 = {self.r2:.3f}, {self.n} samples ({self.n_excluded} excluded)"
        body = [(r.input, f"{r.src:+.3f}", f"{100 * r.share:.1f} %", f"{r.coefficient:.4g}")
                for r in self.rows]
        return _text_table(head, ("input", "SRC", "share", "dy/dx"), body)


def _text_table(title: str, head: tuple, body: list) -> str:
    rows = [head] + body
    w = [max(len(r[j]) for r in rows) for j in range(len(head))]
    lines = [title] + ["  ".join(c.ljust(w[0]) if j == 0 else c.rjust(w[j])
                                 for j, c in enumerate(r)) for r in rows]
    return "\n".join(lines)


def _default_inputs(samples) -> list:
    n_in = getattr(samples, "n_inputs", 0) or len(_mc.INPUT_COLUMNS)
    return [c for c in samples.columns[:n_in] if c not in DERIVED_INPUT_COLUMNS]


def _fit(X: np.ndarray, y: np.ndarray):
    """Standardised least squares -> (src, coefficient, r2)."""
    sx, sy = X.std(axis=0, ddof=1), y.std(ddof=1)
    Z = (X - X.mean(axis=0)) / sx
    if sy == 0.0:
        zeros = np.zeros(X.shape[1])
        return zeros, zeros, float("nan")
    zy = (y - y.mean()) / sy
    src, *_ = np.linalg.lstsq(Z, zy, rcond=None)
    resid = zy - Z @ src
    r2 = 1.0 - float(resid @ resid) / float(zy @ zy)
    return src, src * sy / sx, r2


def regression_contributions(samples, outputs=None, inputs=None) -> dict:
    """Standardised regression of each output on the dispersed inputs.

    Parameters
    ----------
    samples : Table
        A :class:`~stagesep_core.studies.montecarlo.MonteCarloResult` (or any table
        with ``columns``, ``column(key)`` and ``status``).
    outputs : sequence of str, optional
        Output columns (default: the headline keys present).
    inputs : sequence of str, optional
        Input columns (default: the Monte Carlo inputs except
        :data:`DERIVED_INPUT_COLUMNS`); only those that vary over the samples
        used are kept.

    Returns
    -------
    dict
        ``{output: RegressionContributions}``.

    Raises
    ------
    InputError
        Unknown columns, or fewer usable samples than inputs + 2.
    """
    if outputs is None:       # every headline output the samples hold numbers for
        ok = np.asarray(samples.status) == 0
        outputs = [k for k in HEADLINE_KEYS if k in samples.columns
                   and np.isfinite(samples.column(k)[ok]).any()]
    outputs = list(outputs)
    inputs = _default_inputs(samples) if inputs is None else list(inputs)
    for name in list(outputs) + list(inputs):
        if name not in samples.columns:
            raise InputError("column", name, "not in the table; columns: " + ", ".join(samples.columns))
    ok = np.asarray(samples.status) == 0
    X_all = np.stack([np.asarray(samples.column(c), dtype=float) for c in inputs], axis=1)
    ok &= np.all(np.isfinite(X_all), axis=1)
    out = {}
    for key in outputs:
        y_all = np.asarray(samples.column(key), dtype=float)
        use = ok & np.isfinite(y_all)
        X, y = X_all[use], y_all[use]
        vary = [j for j in range(X.shape[1]) if X.shape[0] > 1 and np.ptp(X[:, j]) > 0]
        if X.shape[0] < len(vary) + 2 or not vary:
            raise InputError(f"samples for {key}", int(X.shape[0]),
                             f"need at least {len(vary) + 2} usable samples and one varying input")
        src, coef, r2 = _fit(X[:, vary], y)
        total = float(np.sum(src ** 2))
        rows = [InputContribution(inputs[j], float(coef[i]), float(src[i]),
                                  float(src[i] ** 2 / total) if total > 0 else 0.0)
                for i, j in enumerate(vary)]
        rows.sort(key=lambda r: -abs(r.src))
        out[key] = RegressionContributions(key, int(use.sum()), int(len(y_all) - use.sum()),
                                           float(r2), rows)
    return out


# ==========================================================================
# (b) One-at-a-time ±1σ sensitivities
# ==========================================================================
def one_sigma_values(d, nominal: float):
    """(σ, value at -1σ, value at +1σ) of a dispersion around ``nominal``.

    σ is the dispersion's own: ``sigma`` (or ``sigma_pct`` of the mean) of a
    normal, ``(high - low)/√12`` of a uniform; None for ``fixed``.  Values are
    kept inside a normal's truncation or a uniform's range, except for a
    uniform over a full turn (an azimuth: 360° wide), which wraps.
    """
    if d.dist == "fixed":
        return None
    if d.dist == "uniform":
        sigma, lo, hi = (d.high - d.low) / math.sqrt(12.0), d.low, d.high
    else:
        mean = nominal if d.mean is None else d.mean
        sigma = d.sigma if d.sigma is not None else abs(mean) * d.sigma_pct / 100.0
        lo, hi = d.low, d.high
    if sigma == 0.0:
        return None
    vals = [nominal - sigma, nominal + sigma]
    if d.dist == "uniform" and abs((d.high - d.low) - 360.0) < 1e-9:
        return sigma, vals[0] % 360.0, vals[1] % 360.0
    if lo is not None:
        vals = [max(v, lo) for v in vals]
    if hi is not None:
        vals = [min(v, hi) for v in vals]
    return sigma, vals[0], vals[1]


@dataclass
class Sensitivity:
    """One dispersion's ±1σ effect on one output.

    Attributes
    ----------
    dispersion : str
        Slot (``"conditions.spin"``).
    sigma : float
        1σ of the dispersion, in the slot's units.
    low_value, high_value : float
        The input values run (nominal ∓ σ, clipped; see :func:`one_sigma_values`).
    minus, plus : float
        Output at -1σ and +1σ (NaN if that case failed).
    delta_minus, delta_plus : float
        Change from the nominal output.
    swing : float
        max(|delta_minus|, |delta_plus|); inf when a case failed (ranked first).
    """

    dispersion: str
    sigma: float
    low_value: float
    high_value: float
    minus: float
    plus: float
    delta_minus: float
    delta_plus: float
    swing: float


@dataclass
class OneAtATime:
    """Ranked ±1σ sensitivities of one output.

    Attributes
    ----------
    output : str
    nominal : float
    rows : list of Sensitivity
        Largest swing first.
    skipped : list of str
        Dispersions without spread (``fixed`` or σ = 0).
    """

    output: str
    nominal: float
    rows: list
    skipped: list

    def to_json(self) -> dict:
        """Plain dict (inf/NaN -> None)."""
        def clean(x):
            return x if isinstance(x, str) or math.isfinite(x) else None
        return {"output": self.output, "nominal": clean(self.nominal),
                "rows": [{k: clean(v) for k, v in vars(r).items()} for r in self.rows],
                "skipped": list(self.skipped)}

    def format_table(self) -> str:
        """Aligned text, one line per dispersion."""
        head = f"{self.output}: nominal {self.nominal:.5g}, one at a time ±1σ"
        body = [(r.dispersion, f"{r.sigma:.4g}", f"{r.delta_minus:+.4g}", f"{r.delta_plus:+.4g}")
                for r in self.rows]
        return _text_table(head, ("dispersion", "1 sigma", "at -1 sigma", "at +1 sigma"), body)


def _oat_cases(vehicle: Vehicle, dispersions: dict, model: str = "exact"):
    """Nominal + (-σ, +σ) vehicles per dispersion -> (slots, specs, vehicles, valid)."""
    nominals = _mc._nominals(vehicle)
    slots, specs, skipped = [], [], []
    for slot in _mc.SLOTS:
        d = dispersions.get(slot)
        if d is None:
            continue
        v = one_sigma_values(d, nominals[slot])
        if v is None:
            skipped.append(slot)
            continue
        slots.append(slot)
        specs.append(v)
    cases = [{}] + [{s: _mc.Dispersion(s, "fixed", value=x)} for s, v in zip(slots, specs)
                    for x in v[1:]]
    vehicles, valid = [], []
    for disp in cases:
        row = _mc.sample_inputs(0, 0, 1, disp, vehicle)
        good = int(_mc._validity(row, vehicle)[0][0]) == 0
        valid.append(good)
        if good:
            vehicles.append(_mc.sample_vehicle(row[0], vehicle, model))
    return slots, specs, skipped, vehicles, np.array(valid)


def one_at_a_time(vehicle: Vehicle | None = None, dispersions=None, outputs=None, *,
                  model: str = "exact", executor=None, progress=None) -> dict:
    """±1σ one-at-a-time sensitivities around the nominal vehicle.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Nominal vehicle (default Scanner case 1).
    dispersions : dict, path or None
        As in :func:`stagesep_core.studies.montecarlo.monte_carlo` (None: defaults).
    outputs : sequence of str, optional
        Headline keys (default all).
    model : str
        Model of the runs (the nominal is run the same way).
    executor, progress
        As in :func:`stagesep_core.studies.sweeps.sweep_cases`.

    Returns
    -------
    dict
        ``{output: OneAtATime}``.
    """
    vehicle = scanner(1) if vehicle is None else vehicle
    if dispersions is None:
        dispersions = _mc.default_dispersions(model, vehicle)
    elif not isinstance(dispersions, dict):
        dispersions = _mc.load_dispersions(dispersions)
    default_outputs = outputs is None
    outputs = list(HEADLINE_KEYS) if outputs is None else list(outputs)
    for key in outputs:
        if key not in HEADLINE_KEYS:
            raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS))
    slots, specs, skipped, vehicles, valid = _oat_cases(vehicle, dispersions, model)
    if not valid[0]:
        raise InputError("vehicle", vehicle.name, "nominal vehicle is not a valid case")
    params = params_batch(vehicles)
    data_ok, status, _ = sweep_cases(params, vehicles, model, executor=executor, progress=progress)
    data = np.full((valid.size, len(HEADLINE_KEYS)), np.nan)
    data[valid] = np.where((status == 0)[:, None], data_ok, np.nan)
    required = [j for j, k in enumerate(HEADLINE_KEYS) if k not in EXACT_ONLY_KEYS]
    if not np.all(np.isfinite(data[0, required])):
        raise InputError("vehicle", vehicle.name, f"nominal case did not complete with {model}")
    if default_outputs:      # the outputs this model and vehicle give numbers for
        outputs = [k for k in outputs if np.isfinite(data[0, HEADLINE_KEYS.index(k)])]
    out = {}
    for key in outputs:
        y = data[:, HEADLINE_KEYS.index(key)]
        rows = []
        for i, (slot, (sigma, lo, hi)) in enumerate(zip(slots, specs)):
            dm, dp = y[1 + 2 * i] - y[0], y[2 + 2 * i] - y[0]
            swing = max(abs(dm), abs(dp)) if np.isfinite(dm) and np.isfinite(dp) else math.inf
            rows.append(Sensitivity(slot, float(sigma), float(lo), float(hi), float(y[1 + 2 * i]),
                                    float(y[2 + 2 * i]), float(dm), float(dp), float(swing)))
        rows.sort(key=lambda r: -r.swing)
        out[key] = OneAtATime(key, float(y[0]), rows, list(skipped))
    return out


# ==========================================================================
# (c) Sobol indices (SALib) and (d) tail drivers
# ==========================================================================
@dataclass
class SobolIndices:
    """First-order and total Sobol indices of one output.

    Attributes
    ----------
    output : str
    rows : list of dict
        ``{"input", "first_order", "first_order_conf", "total", "total_conf"}``
        (SALib's 95 % bootstrap half-widths), ranked by total index.
    base_samples, runs, failed : int
        Saltelli base N, model runs N (d + 2), runs that failed (their output
        replaced by the median of the others, stated).
    """

    output: str
    rows: list
    base_samples: int
    runs: int
    failed: int

    def to_json(self) -> dict:
        return {"output": self.output, "base_samples": self.base_samples, "runs": self.runs,
                "failed": self.failed, "rows": [{k: (None if isinstance(v, float) and not
                                                     math.isfinite(v) else v)
                                                 for k, v in r.items()} for r in self.rows]}

    def format_table(self) -> str:
        body = [(r["input"], f"{r['first_order']:.3f} ± {r['first_order_conf']:.3f}",
                 f"{r['total']:.3f} ± {r['total_conf']:.3f}") for r in self.rows]
        return _text_table(f"{self.output}: Sobol indices, N = {self.base_samples} "
                           f"({self.runs} runs, {self.failed} failed)",
                           ("input", "first order", "total"), body)


def _sobol_inputs(dispersions: dict) -> list:
    """Slots that vary (normal with sigma > 0, uniform with high > low)."""
    out = []
    for slot in _mc.SLOTS:
        d = dispersions.get(slot)
        if d is None or d.dist == "fixed":
            continue
        if d.dist == "uniform" and not d.high > d.low:
            continue
        if d.dist == "normal" and (d.sigma == 0.0 or d.sigma_pct == 0.0):
            continue
        out.append(slot)
    return out


def sobol_indices(vehicle: Vehicle | None = None, dispersions=None, outputs=None, *,
                  samples: int = 1024, model: str = "exact", seed: int = 1, executor=None,
                  progress=None) -> dict:
    """First-order and total Sobol indices of each output (SALib).

    Each dispersed slot is one input, uniform on (0, 1) in SALib's design and
    mapped to its value by the dispersion's inverse CDF, as in the Monte Carlo
    (:func:`stagesep_core.studies.montecarlo.inputs_from_uniforms`): the indices are those
    of the Monte Carlo's own input distribution.  The imbalance of the default
    exact dispersions is a vector (two Cartesian components), so no azimuth is
    an input there; the rates' phase is a uniform input (variance-based indices
    need no ±1σ of it).

    Parameters
    ----------
    vehicle, dispersions, model, executor, progress
        As in :func:`one_at_a_time`.
    outputs : sequence of str, optional
        Headline keys (default: those the nominal gives numbers for).
    samples : int
        Saltelli base sample N (a power of 2; runs N (d + 2)).
    seed : int
        Seed of the scrambled Sobol' sequence and of SALib's bootstrap.

    Returns
    -------
    dict
        ``{output: SobolIndices}``.
    """
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    vehicle = scanner(1) if vehicle is None else vehicle
    dispersions = _resolve(dispersions, model, vehicle)
    check_representable(dispersions, model, vehicle)     # reduced models: no psi with friction
    n = int(samples)
    if n < 2 or n & (n - 1):
        raise InputError("--samples", samples, "must be a power of 2 >= 2 (Saltelli base N)")
    names = _sobol_inputs(dispersions)
    if not names:
        raise InputError("dispersions", "none vary", "need at least one dispersed input")
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    design = sobol_sample.sample(problem, n, calc_second_order=False, seed=seed)
    u = np.full((design.shape[0], len(_mc.SLOTS)), 0.5)
    u[:, [_mc.SLOTS.index(x) for x in names]] = np.clip(design, 1e-12, 1.0 - 1e-12)
    data, ok = _run_rows(_mc.inputs_from_uniforms(u, dispersions, vehicle), vehicle, model,
                         executor, progress)
    outputs = _outputs_given(data, ok, outputs)
    out = {}
    for key in outputs:
        y = data[:, HEADLINE_KEYS.index(key)].copy()
        bad = ~ok | ~np.isfinite(y)
        if bad.all():
            continue
        y[bad] = np.median(y[~bad])        # SALib needs every run; stated in `failed`
        si = sobol_analyze.analyze(problem, y, calc_second_order=False, seed=seed,
                                   print_to_console=False)
        rows = [{"input": nm, "first_order": float(si["S1"][j]),
                 "first_order_conf": float(si["S1_conf"][j]), "total": float(si["ST"][j]),
                 "total_conf": float(si["ST_conf"][j])} for j, nm in enumerate(names)]
        rows.sort(key=lambda r: -r["total"])
        out[key] = SobolIndices(key, rows, n, int(y.size), int(bad.sum()))
    return out


def _resolve(dispersions, model, vehicle) -> dict:
    if dispersions is None:
        return _mc.default_dispersions(model, vehicle)
    if not isinstance(dispersions, dict):
        return _mc.load_dispersions(dispersions)
    return dispersions


def _run_rows(X, vehicle, model, executor, progress):
    """Headline numbers of input rows X -> (data, ok)."""
    status, _ = _mc._validity(X, vehicle)
    good = np.flatnonzero(status == 0)
    data = np.full((X.shape[0], len(HEADLINE_KEYS)), np.nan)
    if good.size:
        P = np.ascontiguousarray(_mc._params(X[good], vehicle, model))
        vehicles = None if model in ("exact", "corrected") else [
            _mc.sample_vehicle(X[i], vehicle, model) for i in good]
        d, st, _ = sweep_cases(P, vehicles, model, executor=executor, progress=progress)
        data[good] = np.where((st == 0)[:, None], d, np.nan)
    return data, np.all(np.isfinite(data[:, [HEADLINE_KEYS.index(k) for k in HEADLINE_KEYS
                                             if k not in EXACT_ONLY_KEYS]]), axis=1)


def _outputs_given(data, ok, outputs) -> list:
    if outputs is None:
        return [k for j, k in enumerate(HEADLINE_KEYS) if np.any(np.isfinite(data[ok, j]))]
    for key in outputs:
        if key not in HEADLINE_KEYS:
            raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS))
    return list(outputs)


@dataclass
class TailDriver:
    """One input's conditional shift in the worst tail of one output.

    Attributes
    ----------
    input : str
        Input column (an azimuth as ``<column>:cos`` / ``<column>:sin``).
    shift_sigma : float
        (mean in the tail - mean over all) / standard deviation over all.
    tail_mean, mean, std : float
    """

    input: str
    shift_sigma: float
    tail_mean: float
    mean: float
    std: float


#: Azimuth columns, entered as their Cartesian components.
AZIMUTH_COLUMNS = ("lower_ixz_direction_deg", "rate_phase_deg")


def tail_drivers(samples, key: str, side: str = "max", probability: float = 0.99865,
                 min_tail: int = 20) -> dict:
    """Which inputs the worst samples of ``key`` share.

    The tail is the worst fraction 1 - ``probability`` of the completed samples
    (at least ``min_tail`` of them): the largest values for ``side="max"``,
    the smallest for ``"min"``.  For each varying input (the Monte Carlo inputs
    except the sample index and derived columns; azimuths as cos and sin) the
    shift of its tail mean from its overall mean, in its standard deviations.

    Returns
    -------
    dict
        ``{"key", "side", "tail", "completed", "failed", "drivers": [TailDriver ...]}``,
        drivers ranked by |shift|.
    """
    if side not in ("max", "min"):
        raise InputError("side", side, "must be 'max' or 'min'")
    if not 0.0 < _reg.as_number("probability", probability) < 1.0:   # NaN too
        raise InputError("probability", probability, "must be in (0, 1): the tail is the worst 1 - p")
    if key not in getattr(samples, "columns", ()):
        raise InputError("key", key, "is not an output of the samples; outputs: "
                         + ", ".join(HEADLINE_KEYS))
    y = np.asarray(samples.column(key), dtype=float)
    ok = (np.asarray(samples.status) == 0) & np.isfinite(y)
    n_ok = int(ok.sum())
    m = min(n_ok, max(int(min_tail), int(math.ceil((1.0 - probability) * n_ok - 1e-9))))
    if m < 2:
        raise InputError("samples", n_ok, "too few completed samples for a tail")
    cols = {}
    for c in _default_inputs(samples) + [c for c in AZIMUTH_COLUMNS if c in samples.columns]:
        x = np.asarray(samples.column(c), dtype=float)[ok]
        if c in AZIMUTH_COLUMNS:
            cols[c + ":cos"], cols[c + ":sin"] = np.cos(np.radians(x)), np.sin(np.radians(x))
        else:
            cols[c] = x
    order = np.argsort(y[ok])
    tail = order[-m:] if side == "max" else order[:m]
    drivers = []
    for c, x in cols.items():
        sd = float(np.std(x))
        if sd == 0.0:
            continue
        drivers.append(TailDriver(c, float((x[tail].mean() - x.mean()) / sd),
                                  float(x[tail].mean()), float(x.mean()), sd))
    drivers.sort(key=lambda d: -abs(d.shift_sigma))
    return {"key": key, "side": side, "tail": m, "completed": n_ok,
            "failed": int(y.size - n_ok), "drivers": drivers}
