"""Monte Carlo dispersion analysis of the separation: the study and its result table.

The rows of inputs, their validity, packing and runs are :mod:`.sampling`'s (the sample k
is the same whatever the number of samples, the chunking or the executor); the dispersions
and their defaults are :mod:`.sampling.dispersions` and :mod:`.sampling.defaults`'; the
binomial intervals :mod:`.statistics.binomial`'s.  The names below that come from there are
re-exported for the notebooks and the CLI (``from stagesep_core import montecarlo``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..inputs.parameters import InputError, as_number
from ..inputs.vehicle import Vehicle, scanner
from ..models.coning import coning_centre
from ..models.table import BATCH_MODELS, DEFAULT_MODEL
from ..runs.result import HEADLINE_KEYS
from ..runs.runner import (Table, as_executor, check_chunk_size, check_model, chunk_slices,
                           default_chunk, integrator_options, plan_work, run_chunks)
from .sampling import (DEFAULT_DISPERSIONS_TOML, INPUT_COLUMNS, SLOTS, Dispersion,
                       check_representable, default_dispersions, inputs_from_uniforms,
                       kernel_columns, kernel_params, load_dispersions, resolve_dispersions,
                       run_block, sample_inputs, sample_vehicle, separation_dispersions,
                       uniforms, validity)
from .statistics.binomial import binomial_interval, whole_number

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
    "uniforms",
    "sample_vehicle",
    "kernel_params",
    "kernel_columns",
    "validity",
    "check_limit",
]

#: Default limit of the coning angle at rear release (Eq. 60) for the
#: exceedance probability, deg.  The paper gives none; 10 deg is a round
#: number above the nominal Scanner cases.
DEFAULT_CONING_LIMIT_DEG = 10.0


def check_limit(limit_deg, key: str = "coning_angle_at_rear_release_deg",
                label: str = "--coning-limit") -> float:
    """A limit for :meth:`MonteCarloResult.exceedance`: finite; a coning angle
    (Eq. 60, an arctangent) only in (0, 90) deg, where "above it" can happen and fail."""
    x = as_number(label, limit_deg)
    if not math.isfinite(x):
        raise InputError(label, limit_deg, "must be a finite number")
    if key == "coning_angle_at_rear_release_deg" and not 0.0 < x < 90.0:
        raise InputError(label, limit_deg, "must be in (0, 90) deg (a coning angle of Eq. (60))")
    return x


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
            if not 0.0 <= as_number("q", p) <= 100.0:      # NaN too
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
    check_model(model)
    samples, seed, first_sample = (whole_number(name, val, lo) for name, val, lo in (
        ("--samples", samples, 1), ("--seed", seed, 0), ("first_sample", first_sample, 0)))
    dispersions = resolve_dispersions(dispersions, model,
                                      vehicle if isinstance(vehicle, Vehicle) else None)
    vehicle = scanner(1) if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", type(vehicle).__name__, "must be a Vehicle")
    check_representable(dispersions, model, vehicle)
    executor = as_executor(executor)
    options = integrator_options(rtol, atol)
    chunk_size = check_chunk_size(chunk_size)
    n_cols = len(INPUT_COLUMNS) + len(HEADLINE_KEYS)
    plan_work(samples, n_cols, model, executor, what="stagesep montecarlo", label="--samples",
              progress=progress, unit="sample")
    if chunk_size is None:
        chunk_size = default_chunk(samples, executor, model not in BATCH_MODELS)
    slices = chunk_slices(samples, chunk_size)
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

    run_chunks(run_block, chunk, [b - a for a, b in slices], executor=executor,
               progress=progress, unit="sample", on_result=store)
    return MonteCarloResult(columns=INPUT_COLUMNS + tuple(HEADLINE_KEYS), data=table,
                            status=status, model=model, int_columns=("sample",),
                            n_inputs=len(INPUT_COLUMNS), reasons=reasons, seed=seed,
                            dispersions=dispersions)
