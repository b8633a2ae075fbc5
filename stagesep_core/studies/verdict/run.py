"""Running a verdict: the nominal separation and its Monte Carlo, at a fixed N or in the
planned looks of :mod:`..statistics.sequential`."""

from __future__ import annotations

import numpy as np

from ...inputs.vehicle import InputError, Vehicle
from ...inputs.vehicle_io import load_vehicle
from ...models.table import check_outputs
from ...runs.runner import check_model
from ...runs.simulate import SeparationStalled, simulate
from ..montecarlo import monte_carlo
from ..requirements import Requirements, load_requirements
from ..statistics import sequential
from .evaluate import evaluate
from .types import Verdict, VerdictRow, json_float

__all__ = ["check"]


def check(vehicle, requirements, samples=0, seed: int = 0, dispersions=None,
          model: str = "exact", executor=None, progress=None, rtol=None,
          max_samples: int | None = None, chunk_size=None) -> Verdict:
    """Run the nominal separation (and a Monte Carlo) and check requirements.

    Parameters
    ----------
    vehicle : Vehicle or path
        Nominal vehicle (a TOML path is read with ``load_vehicle``).
    requirements : Requirements or path
        Limits (a TOML path is read with :func:`load_requirements`).
    samples : int or "auto"
        Monte Carlo samples (0: nominal only); ``"auto"``: sequential, in the
        planned looks of :mod:`stagesep_core.studies.statistics.sequential` until every
        requirement is decided or ``max_samples`` is reached.
    seed : int
        Monte Carlo seed.
    dispersions : dict, path or None
        As in :func:`stagesep_core.studies.montecarlo.monte_carlo` (None: defaults).
    model : str
        Model of both the nominal run and the samples.
    executor, progress, chunk_size
        As in :func:`~stagesep_core.studies.montecarlo.monte_carlo`.
    rtol : float, optional
        Integrator relative tolerance of the nominal run and the samples (None: each
        path's default).
    max_samples : int, optional
        Largest N of ``samples="auto"`` (default
        :data:`~stagesep_core.studies.sequential.DEFAULT_MAX_SAMPLES`).

    Returns
    -------
    Verdict

    Raises
    ------
    InputError
        Bad vehicle, requirements, dispersions or options (exit code 2).
    """
    check_model(model)
    if not isinstance(vehicle, Vehicle):
        vehicle = load_vehicle(vehicle)
    if not isinstance(requirements, Requirements):
        requirements = load_requirements(requirements)
    # the availability rule: a limit on an output this model or vehicle cannot give is bad
    # input (naming the key and why), never a FAIL of a number that was never computed
    check_outputs([lim.key for lim in requirements.limits], model, vehicle, what="requirement")
    auto = samples == "auto"
    if not auto and (isinstance(samples, bool) or not isinstance(samples, (int, np.integer))
                     or samples < 0):
        raise InputError("--samples", samples, "must be a whole number >= 0 or 'auto'")
    if max_samples is not None and not auto:
        raise InputError("--max-samples", max_samples, "only goes with --samples auto")
    try:
        nominal, error = simulate(vehicle, model=model, **({} if rtol is None else
                                                           {"rtol": rtol})).summary(), ""
    except SeparationStalled as exc:
        nominal, error = None, str(exc)
    run = dict(dispersions=dispersions, vehicle=vehicle, model=model, executor=executor,
               progress=progress, rtol=rtol, chunk_size=chunk_size)
    if auto:
        return _check_sequential(requirements, nominal, error, seed, run, max_samples)
    mc = None
    if samples:
        mc = monte_carlo(int(samples), seed, **run)
    v = evaluate(requirements, nominal, mc, vehicle=vehicle.name, model=model,
                 seed=seed if samples else None, nominal_error=error)
    v.samples = mc
    return v


def _look_row(r: VerdictRow) -> dict:
    """One row at one look (the sequential history, e.g. for a bound-against-N chart)."""
    st = r.statistics
    return {"key": r.key, "side": r.side, "outcome": r.outcome, "bound": json_float(st.value),
            "exceedances": st.exceed, "p_exceed_lower": json_float(st.p_exceed_lower),
            "p_exceed_upper": json_float(st.p_exceed_upper)}


def _check_sequential(requirements, nominal, error, seed, run, max_samples) -> Verdict:
    """``check(samples="auto")``: the looks of :func:`sequential.look_schedule`."""
    looks, c_look = sequential.look_schedule(
        requirements.probability, requirements.confidence,
        sequential.DEFAULT_MAX_SAMPLES if max_samples is None else max_samples)
    parts, done, v = [], 0, None
    for n in looks:
        parts.append(monte_carlo(n - done, seed, first_sample=done, **run))
        done = n
        mc = sequential.concatenate(parts) if len(parts) > 1 else parts[0]
        info = {"looks": list(looks), "confidence_per_look": c_look, "stopped_at": n,
                "max_samples": looks[-1], "rule": "group-sequential, Bonferroni alpha spending",
                "history": [] if v is None else v.sequential["history"]}
        v = evaluate(requirements, nominal, mc, vehicle=run["vehicle"].name, model=run["model"],
                     seed=seed, nominal_error=error, confidence=c_look, sequential=info)
        v.samples = mc
        info["history"].append({"samples": n, "rows": [_look_row(r) for r in v.rows]})
        if all(r.outcome != "undetermined" for r in v.rows):
            info["reason"] = "every requirement decided"
            return v
    v.sequential["reason"] = "maximum samples reached"
    return v
