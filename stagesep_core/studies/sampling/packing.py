"""Rows of inputs -> what a model integrates: the kernel parameters, the vehicle of a row."""

from __future__ import annotations

import dataclasses

import numpy as np

from ...inputs import parameters as _reg
from ...inputs.vehicle import Vehicle
from ...models.params import PARAM_NAMES, PARAM_SOURCES, params_from_vehicle
from ...models.table import DEFAULT_MODEL
from .rows import SEPARATION_ROWS
from .slots import INPUT_COLUMNS, SLOT_TABLE, SPRING_DISPERSED, THRUST_DISPERSED

__all__ = ["kernel_columns", "kernel_params", "sample_vehicle"]


def kernel_columns(model: str) -> dict:
    """``{kernel parameter: column}`` that ``model`` reads from a sample row."""
    which = "exact" if model == "exact" else "reduced"
    return {r.kernel: r.column for r in SLOT_TABLE if r.kernel and r.models in ("all", which)}


def kernel_params(X: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> np.ndarray:
    """Kernel parameter array (n_params, n) of sample rows (slots the dispersions do not
    reach keep the template's values; I_zz is the sample's: I_yy, or the template's
    I_zz scaled with I_yy)."""
    c = {k: X[:, i] for i, k in enumerate(INPUT_COLUMNS)}
    exact = model == "exact"
    rows = kernel_columns(model)
    nominal = params_from_vehicle(template)
    P = np.empty((len(PARAM_NAMES), X.shape[0]))
    for i, name in enumerate(PARAM_NAMES):
        P[i] = c[rows[name]] if name in rows else nominal[i]
    if not exact:
        P[PARAM_NAMES.index("ixy2")] = 0.0          # the product lies in the pitch plane
    return P


def sample_vehicle(row: np.ndarray, template: Vehicle, model: str = DEFAULT_MODEL) -> Vehicle:
    """The vehicle that sample ``row`` integrates: for ``exact`` the body-axis products
    and rates, for the reduced models the pitch-plane I_xz2 and the rotated rates (the
    columns :func:`kernel_params` reads, set on the vehicle attributes of ``PARAM_SOURCES``)."""
    c = dict(zip(INPUT_COLUMNS, row.tolist()))
    attrs = dict(PARAM_SOURCES)
    changes = {}
    for name, column in kernel_columns(model).items():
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
    sampled values of the separation slots' columns (issue 16)."""
    vals = {r.kernel: c[r.column] for r in SEPARATION_ROWS}
    springs = tuple(dataclasses.replace(sp, **{f: vals[f"spring{k}_{f}"] for f, _, _ in
                                               SPRING_DISPERSED})
                    for k, sp in enumerate(sep.springs))
    tables = {}
    for g in ("lower", "upper"):
        t = getattr(sep, f"{g}_thrust")
        tables[f"{g}_thrust"] = None if t is None else dataclasses.replace(
            t, **{f: vals[f"{g}_thrust_{f}"] for f, _, _ in THRUST_DISPERSED})
    return dataclasses.replace(sep, springs=springs, **tables)
