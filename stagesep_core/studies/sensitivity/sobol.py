"""Variance-based Sobol indices (SALib) of each output over the dispersed inputs.

SALib's Saltelli/Sobol' design and estimators, the batch engine as the model: global,
interactions included (total - first order), no linearity assumed.  :func:`sample` gives the
design's rows of inputs, :mod:`..sampling` runs them, :func:`analyze` estimates the indices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...inputs.outputs import HEADLINE_KEYS
from ...inputs.vehicle import InputError, Vehicle, scanner
from ..sampling import (SLOTS, check_representable, inputs_from_uniforms, resolve_dispersions,
                        run_design)
from .common import outputs_given, text_table

__all__ = ["SobolIndices", "sobol_inputs", "sample", "analyze", "sobol_indices"]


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
        return text_table(f"{self.output}: Sobol indices, N = {self.base_samples} "
                           f"({self.runs} runs, {self.failed} failed)",
                           ("input", "first order", "total"), body)


def sobol_inputs(dispersions: dict) -> list:
    """Slots that vary (normal with sigma > 0, uniform with high > low)."""
    out = []
    for slot in SLOTS:
        d = dispersions.get(slot)
        if d is None or d.dist == "fixed":
            continue
        if d.dist == "uniform" and not d.high > d.low:
            continue
        if d.dist == "normal" and (d.sigma == 0.0 or d.sigma_pct == 0.0):
            continue
        out.append(slot)
    return out


def sample(vehicle: Vehicle, dispersions: dict, n: int, seed: int) -> tuple:
    """SALib's Saltelli design of base size ``n`` over the dispersed slots -> (problem,
    rows of inputs): each slot uniform on (0, 1) in the design, mapped to its value by the
    dispersion's inverse CDF as in the Monte Carlo (undispersed slots at u = 0.5)."""
    from SALib.sample import sobol as sobol_sample

    names = sobol_inputs(dispersions)
    if not names:
        raise InputError("dispersions", "none vary", "need at least one dispersed input")
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    design = sobol_sample.sample(problem, n, calc_second_order=False, seed=seed)
    u = np.full((design.shape[0], len(SLOTS)), 0.5)
    u[:, [SLOTS.index(x) for x in names]] = np.clip(design, 1e-12, 1.0 - 1e-12)
    return problem, inputs_from_uniforms(u, dispersions, vehicle)


def analyze(problem: dict, data: np.ndarray, ok: np.ndarray, outputs, n: int, seed: int) -> dict:
    """``{output: SobolIndices}`` of the design's headline numbers ``data`` (a run that
    failed takes the median of the others, counted in ``failed``)."""
    from SALib.analyze import sobol as sobol_analyze

    names = problem["names"]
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
    vehicle = scanner(1) if vehicle is None else vehicle
    dispersions = resolve_dispersions(dispersions, model, vehicle)
    check_representable(dispersions, model, vehicle)     # reduced models: no psi with friction
    n = int(samples)
    if n < 2 or n & (n - 1):
        raise InputError("--samples", samples, "must be a power of 2 >= 2 (Saltelli base N)")
    problem, rows = sample(vehicle, dispersions, n, seed)
    data, ok = run_design(rows, vehicle, model, executor=executor, progress=progress)
    return analyze(problem, data, ok, outputs_given(data, ok, outputs), n, seed)
