"""Which rows of inputs are valid cases: exactly those :class:`Vehicle` would accept."""

from __future__ import annotations

import numpy as np

from ...inputs import parameters as _reg
from ...inputs.vehicle import InputError, Vehicle
from ...inputs.vehicle_io import in_si
from .rows import SEPARATION_ROWS
from .slots import INPUT_COLUMNS, SLOT_TABLE, separation_check

__all__ = ["validity", "Reason"]

#: Sample columns checked by the registry, as its dotted names (q0/r0: the
#: rates the model integrates).
COLUMN_PARAM = {r.column: r.check for r in SLOT_TABLE if r.check}


def validity(X: np.ndarray, vehicle: Vehicle) -> tuple:
    """(status 0 or 90, {row: reason}) per row of inputs (:func:`~.rows.sample_inputs`):
    a row is rejected exactly when :class:`Vehicle` would reject it (the registry's
    ranges and cross rules, :func:`stagesep_core.inputs.parameters.check_arrays`)."""
    # (the lower stage's product is checked as |I_xz2| in the pitch plane: the same
    # principal moments as its body-axis products at any direction psi)
    cols = {name: X[:, INPUT_COLUMNS.index(col)] for col, name in COLUMN_PARAM.items()}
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
    for r in SEPARATION_ROWS if vehicle.has_separation_system else ():    # its springs' ranges
        p = _reg.separation_parameter(separation_check(r.slot))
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
    name, rest = text.split(" = ", 1)
    p, x = _reg.get(name), cols[name][i]
    if not (p.contains(x) or (p.nullable and np.isnan(x))):     # ranges are checked first
        si = x * p.si_factor
        return f"{name} = {si:.6g}: {p.violation(si, si=True)}"
    value, allowed = rest.split(": ", 1)
    exc = in_si(InputError(name, float(value), allowed))
    return f"{exc.parameter} = {float(exc.value):.6g}: {exc.allowed}"
