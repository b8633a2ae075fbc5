"""Running blocks of rows: validity, packing and the model run, in one place.

:func:`run_rows` is the one definition of "rows of inputs -> results": the rows the
:class:`Vehicle` rules reject get status 90 and their reason, the others are packed
(:func:`~.packing.kernel_params` for a batch model, :func:`~.packing.sample_vehicle` for a
model run case by case) and run.  :func:`run_block` is the Monte Carlo's worker (the rows
of samples k0..k1-1); :func:`run_design` runs given rows (a Sobol design, one-at-a-time
cases) in chunks on an executor.
"""

from __future__ import annotations

import numpy as np

from ...inputs.outputs import EXACT_ONLY_KEYS, HEADLINE_KEYS
from ...models.table import BATCH_MODELS
from ...runs.runner import (batch_chunk, chunk_slices, check_chunk_size, default_chunk,
                            integrator_options, run_chunks, simulate_chunk, sweep_cases)
from ...models.params import params_batch
from .packing import kernel_params, sample_vehicle
from .rows import sample_inputs
from .validity import validity

__all__ = ["run_rows", "run_block", "run_design", "run_vehicles", "BASIC_COLUMNS"]

#: Headline columns every model gives (a row without a finite value of one of them has no
#: result): those that need no attitudes.
BASIC_COLUMNS = [j for j, k in enumerate(HEADLINE_KEYS) if k not in EXACT_ONLY_KEYS]


def run_rows(X: np.ndarray, vehicle, model: str, options: dict) -> tuple:
    """Headline numbers of rows of inputs ``X`` -> (data, status, reasons).

    Rejected rows (:func:`~.validity.validity`) keep NaN numbers, status 90 and their
    reason; the others run on the batch engine or, for a model without one, case by case.
    """
    status, reasons = validity(X, vehicle)
    data = np.full((X.shape[0], len(HEADLINE_KEYS)), np.nan)
    good = np.flatnonzero(status == 0)
    if good.size:
        if model in BATCH_MODELS:
            d, s, why = batch_chunk(np.ascontiguousarray(kernel_params(X[good], vehicle, model)),
                                    model, options)
        else:
            d, s, why = simulate_chunk([sample_vehicle(X[i], vehicle, model) for i in good],
                                       model, options)
        data[good] = d
        status[good] = s
        reasons.update({int(good[j]): text for j, text in why.items()})
    return data, status, reasons


def run_block(seed, k0, k1, dispersions, vehicle, model, options) -> tuple:
    """Worker: the Monte Carlo's samples k0..k1-1 -> (inputs, data, status, reasons)."""
    X = sample_inputs(seed, k0, k1, dispersions, vehicle)
    return (X,) + run_rows(X, vehicle, model, options)


def run_design(X: np.ndarray, vehicle, model: str, *, executor=None, progress=None,
               chunk_size=None, options=None) -> tuple:
    """:func:`run_rows` of given rows ``X`` in chunks on ``executor`` -> (data, ok):
    ``data`` NaN where a row has no result, ``ok`` the rows with every basic output finite."""
    options = integrator_options(**(options or {}))
    n = X.shape[0]
    size = check_chunk_size(chunk_size) or default_chunk(n, executor, model not in BATCH_MODELS)
    slices = chunk_slices(n, size)
    data = np.full((n, len(HEADLINE_KEYS)), np.nan)
    status = np.zeros(n, np.int64)

    def store(i, result):
        a, b = slices[i]
        data[a:b], status[a:b] = result[0], result[1]

    run_chunks(run_rows, lambda i: (X[slices[i][0]:slices[i][1]], vehicle, model, options),
               [b - a for a, b in slices], executor=executor, progress=progress,
               on_result=store)
    data[status != 0] = np.nan
    return data, np.all(np.isfinite(data[:, BASIC_COLUMNS]), axis=1)


def run_vehicles(vehicles, model: str, *, executor=None, progress=False) -> tuple:
    """Headline numbers of given vehicles (a design chart's cases) -> (data, status), as
    the engine gives them (a case whose status is not 0 may keep numbers, e.g. the time
    of a recontact)."""
    data, status, _ = sweep_cases(params_batch(vehicles), list(vehicles), model,
                                  executor=executor, progress=progress)
    return data, status
