"""Parameter sweeps: full grids of separations, run in chunks on any executor.

>>> from stagesep_core.studies.sweeps import sweep
>>> res = sweep(spin="20:40:5", shoe_spacing=[2.541, 5.082])          # doctest: +SKIP
>>> res.grid("coning_angle_at_rear_release_deg").shape                # doctest: +SKIP
(5, 2)

The grid axes are, in this order (C order: the last one varies fastest),
``case``, ``spin``, ``shoe_spacing``, ``phase1_travel``, ``mu``.  An axis not
given holds the one value of the base vehicle.  Each axis accepts a number, a
sequence, a comma list ``"2.541,5.082"`` or a range ``"START:STOP:N"`` (N
points, both ends included).

The ``exact`` (default) and ``corrected`` models go through the compiled batch
engine (:mod:`stagesep_core.engine`); ``longren`` through the one-case path
:func:`stagesep_core.runs.simulate`, case by case (slow, but the same API).

Running the cases (executors, chunks, progress, the result table) is
:mod:`stagesep_core.runs.runner`; this module builds the grid.  Parallelism: pass any :class:`concurrent.futures.Executor` (``ThreadPoolExecutor``
-- the compiled engine releases the GIL --, ``ProcessPoolExecutor``, or a
dask ``distributed.Client(...).get_executor()``); the grid is cut into chunks
that are submitted to it.  Results do not depend on the executor or on the
chunk size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..models import params as _kn
from ..models.table import BATCH_MODELS, DEFAULT_MODEL  # longren goes case by case
from ..inputs.outputs import HEADLINE_KEYS
from ..inputs.parameters import InputError, as_number
from ..inputs.parameters import get as _param
from ..runs.runner import (MAX_CHUNK, Table, as_executor, check_chunk_size, check_model,  # noqa: F401
                   integrator_options, plan_work, run_chunks, sweep_cases)
from ..inputs.vehicle import SCANNER_CASES, Vehicle, scanner
from ..inputs.vehicle_io import load_vehicle

__all__ = [
    "SWEEP_AXES",
    "INPUT_COLUMNS",
    "Table",
    "SweepResult",
    "parse_values",
    "sweep",
    "run_chunks",
    "sweep_cases",
]

#: Sweep axes: (name, CLI flag, CSV column), in grid order.
SWEEP_AXES = (
    ("case", "--case", "case"),
    ("spin", "--spin", "spin_rad_s"),
    ("shoe_spacing", "--shoe-spacing", "shoe_spacing_ft"),
    ("phase1_travel", "--phase1-travel", "phase1_travel_ft"),
    ("mu", "--mu", "mu"),
)
_AXIS_NAMES = tuple(a[0] for a in SWEEP_AXES)
_AXIS_FLAG = {a[0]: a[1] for a in SWEEP_AXES}
#: Input columns of a sweep CSV (``model`` is written between these and the
#: headline keys; see :meth:`SweepResult.to_csv`).
INPUT_COLUMNS = tuple(a[2] for a in SWEEP_AXES)

_RANGE_HELP = ("a number, a comma list A,B,... or a range START:STOP:N "
               "(N >= 2 whole points, both ends included)")

#: Most points one range START:STOP:N may have.
MAX_AXIS_POINTS = 10_000_000

# ==========================================================================
# Parsing lists and ranges
# ==========================================================================
def _number(flag, text, whole, spec=None):
    """One number of ``spec`` (errors quote the whole flag value ``spec``)."""
    shown = text if spec is None else spec
    where = "" if spec is None or spec == text else f"item {str(text).strip()!r}: "
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise InputError(flag, shown, f"{where}not a number; must be {_RANGE_HELP}") from None
    if not math.isfinite(x):
        raise InputError(flag, shown, f"{where}must be finite")
    if whole:
        if x != int(x):
            raise InputError(flag, shown, f"{where}must be a whole number")
        return int(x)
    return x


def parse_values(flag: str, spec, *, whole: bool = False) -> np.ndarray:
    """Values of one sweep flag.

    Parameters
    ----------
    flag : str
        The flag or parameter name, for error messages (``"--spin"``).
    spec : str, number or sequence of numbers
        ``"29.8"``, ``"2.541,5.082"``, ``"20:40:5"`` (5 points from 20 to 40,
        both included), a number, or a sequence of numbers.
    whole : bool
        Values must be whole numbers (``--case``).

    Returns
    -------
    ndarray
        1-D, at least one value (int64 if ``whole``, else float64).

    Raises
    ------
    InputError
        Naming the flag, the value and what is allowed.
    """
    dtype = np.int64 if whole else np.float64
    if spec is None:
        raise InputError(flag, spec, f"must be {_RANGE_HELP}")
    if isinstance(spec, (int, float, np.integer, np.floating)) and not isinstance(spec, bool):
        return np.array([_number(flag, spec, whole)], dtype=dtype)
    if not isinstance(spec, str):
        try:
            items = list(spec)
        except TypeError:
            raise InputError(flag, spec, f"must be {_RANGE_HELP}") from None
        if not items:
            raise InputError(flag, spec, "must hold at least one value")
        return np.array([_number(flag, x, whole) for x in items], dtype=dtype)
    text = spec.strip()
    if not text:
        raise InputError(flag, spec, f"must be {_RANGE_HELP}")
    if ":" in text:
        if "," in text:
            raise InputError(flag, spec, f"mixes a list and a range; must be {_RANGE_HELP}")
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(flag, spec, "a range must be START:STOP:N (three fields), "
                             f"e.g. 20:40:5; allowed: {_RANGE_HELP}")
        start = _number(flag, parts[0], False, spec)
        stop = _number(flag, parts[1], False, spec)
        try:
            n_f = float(parts[2])
        except ValueError:
            n_f = float("nan")
        if not (math.isfinite(n_f) and n_f == int(n_f) and n_f >= 2):
            raise InputError(flag, spec, f"N = {parts[2]!r} in START:STOP:N must be a whole "
                             "number >= 2 (points, both ends included)")
        n = int(n_f)
        if n > MAX_AXIS_POINTS:
            raise InputError(flag, spec, f"N = {n} points: at most {MAX_AXIS_POINTS:,} per axis")
        if start == stop:
            raise InputError(flag, spec, "START and STOP of a range must differ "
                             "(give one number for a single value)")
        values = np.linspace(start, stop, n)
        if whole:
            if not np.all(values == np.round(values)):
                raise InputError(flag, spec, "the range must give whole numbers "
                                 "(choose N so that the step is whole)")
            return np.round(values).astype(np.int64)
        return values
    items = [x.strip() for x in text.split(",")]
    if any(not x for x in items):
        raise InputError(flag, spec, f"has an empty item; must be {_RANGE_HELP}")
    return np.array([_number(flag, x, whole, spec) for x in items], dtype=dtype)


# ==========================================================================
# The grid's table
# ==========================================================================
@dataclass
class SweepResult(Table):
    """A sweep's table plus its grid.

    Attributes
    ----------
    axes : dict
        ``{axis name: values}`` for all five axes, in grid order
        (``case`` holds NaN when the base vehicle is not a Scanner case).
    """

    axes: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple:
        """Full grid shape, one entry per axis of :data:`SWEEP_AXES`."""
        return tuple(len(v) for v in self.axes.values())

    @property
    def dims(self) -> tuple:
        """Names of the axes with more than one value (the squeezed grid's axes)."""
        return tuple(k for k, v in self.axes.items() if len(v) > 1)

    def grid(self, key: str, squeeze: bool = True) -> np.ndarray:
        """Column ``key`` reshaped to the grid.

        Parameters
        ----------
        key : str
            A column (headline key or input column).
        squeeze : bool
            Drop axes with one value (default): a spin x spacing sweep gives a
            2-D array indexed ``[i_spin, i_spacing]``; see :attr:`dims`.
        """
        arr = self.column(key).reshape(self.shape)
        if squeeze:
            arr = arr.reshape(tuple(n for n in self.shape if n > 1))
        return arr


# ==========================================================================
# The sweep
# ==========================================================================
_P_ROW = {"spin": _kn.P0, "shoe_spacing": _kn.SPACING, "phase1_travel": _kn.TRAVEL,
          "mu": _kn.MU}


def _base_vehicles(vehicle, case_values, phase_deg, fixed):
    """One base vehicle per case value (fixed overrides applied)."""
    fixed = {k: v for k, v in fixed.items() if v is not None}
    if vehicle is not None:
        if case_values is not None or phase_deg is not None:
            flag, value = (("--case", case_values) if case_values is not None
                           else ("--phase-deg", phase_deg))
            raise InputError(flag, value, "cannot be combined with --vehicle (set --q0/--r0 instead)")
        if isinstance(vehicle, (str, bytes)) or hasattr(vehicle, "__fspath__"):
            vehicle = load_vehicle(vehicle)
        if not isinstance(vehicle, Vehicle):
            raise InputError("vehicle", type(vehicle).__name__,
                             "must be a Vehicle or a vehicle TOML file")
        return [np.nan], [vehicle.replace(**fixed) if fixed else vehicle]
    if phase_deg is not None:
        if case_values is not None:
            raise InputError("--case", case_values, "cannot be combined with --phase-deg")
        return [np.nan], [scanner(None, phase_deg=phase_deg, **fixed)]
    cases = [1] if case_values is None else [int(c) for c in case_values]
    out = []
    for c in cases:
        if c not in SCANNER_CASES:
            raise InputError("--case", c, "must be 1, 2 or 3")
        out.append(scanner(c, **fixed))
    return [float(c) for c in cases], out


def _axis_values(name, spec):
    """Values of grid axis ``name``, each checked by the registry's rule (vectorised)."""
    flag = _AXIS_FLAG[name]
    vals = parse_values(flag, spec, whole=(name == "case"))
    if name == "case":
        return vals
    p = _param(name)
    bad = np.flatnonzero(~p.contains(vals))
    if bad.size:
        x = float(vals[bad[0]])
        raise InputError(flag, x, p.violation(x))
    return vals.astype(float)


def _grid_inputs(axes, a, b):
    """Input rows a..b-1 of the grid (C order over the axes), shape (b - a, 5)."""
    shape = tuple(len(v) for v in axes.values())
    idx = np.unravel_index(np.arange(a, b), shape)
    return np.stack([np.asarray(v)[i] for v, i in zip(axes.values(), idx)], axis=1), idx[0]


def _fill_grid_inputs(table, axes):
    """Write the grid's input columns into ``table`` (C order), by broadcasting."""
    shape = tuple(len(v) for v in axes.values())
    for j, v in enumerate(axes.values()):
        where = [1] * len(shape)
        where[j] = len(v)
        table[:, j].reshape(shape)[...] = np.asarray(v, dtype=float).reshape(where)


def sweep(vehicle=None, *, case=None, spin=None, shoe_spacing=None, phase1_travel=None,
          mu=None, model: str = DEFAULT_MODEL, phase_deg=None, q0=None, r0=None, dx0=None,
          u1=None, executor=None, chunk_size=None, progress=None, rtol=None, atol=None,
          refine_peaks: bool = True) -> SweepResult:
    """Headline numbers over the full grid of the swept parameters.

    Parameters
    ----------
    vehicle : Vehicle or path, optional
        Base vehicle (default: Scanner, ``scanner(case)``).  Cannot be combined
        with ``case`` or ``phase_deg``.
    case, spin, shoe_spacing, phase1_travel, mu : optional
        Grid axes: a number, a sequence, ``"a,b,c"`` or ``"START:STOP:N"``
        (N points, both ends included).  ``case`` (1, 2, 3) sets the initial
        rates of Scanner's case (Eq. 63); ``spin`` rad/s; ``shoe_spacing``,
        ``phase1_travel`` ft; ``mu`` friction coefficient.  Values must lie in
        the ranges of :mod:`stagesep_core.inputs.parameters`.
    model : {"exact", "corrected", "longren"}
        ``exact`` (default) and ``corrected`` run on the compiled batch engine;
        ``longren`` through :func:`stagesep_core.runs.simulate`, case by case.
    phase_deg : float, optional
        Initial rates on the Eq. (63) circle at this phase angle (instead of a case).
    q0, r0, dx0, u1 : float, optional
        Fixed overrides of the base vehicle (rad/s, rad/s, ft/s, ft/s).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Run the chunks there (default: in this thread).
    chunk_size : int, optional
        Cases per chunk (default: 2048 serial, about n / (4 workers) on an executor).
    progress : bool or None
        Progress bar on stderr when the run lasts > 1.5 s, and an estimate of
        the time of a run expected to last > 10 s (default); False: neither.
    rtol, atol : float, optional
        Integrator tolerances (defaults: the batch engine's, or simulate's);
        :func:`stagesep_core.inputs.parameters.check_tolerances`.
    refine_peaks : bool
        Batch engine: refine phase maxima between steps (default True).

    Returns
    -------
    SweepResult
        Columns :data:`INPUT_COLUMNS` + :data:`~stagesep_core.runs.result.HEADLINE_KEYS`,
        rows in grid order (C order over the axes of :data:`SWEEP_AXES`).  Rows
        without numbers have a status and, in :attr:`reasons`, why.

    Raises
    ------
    InputError
        Naming the flag/parameter, the value and what is allowed; also for a
        grid whose table would not fit in memory.
    """
    check_model(model)
    given = {"case": case, "spin": spin, "shoe_spacing": shoe_spacing,
             "phase1_travel": phase1_travel, "mu": mu}
    values = {name: _axis_values(name, spec) for name, spec in given.items() if spec is not None}
    case_vals, bases = _base_vehicles(vehicle, values.get("case"), phase_deg,
                                      dict(q0=q0, r0=r0, dx0=dx0, u1=u1))
    b0 = bases[0]
    nominal = {"spin": b0.conditions.spin, "shoe_spacing": b0.guide.shoe_spacing,
               "phase1_travel": b0.guide.phase1_travel, "mu": b0.conditions.mu}
    axes = {"case": np.asarray(case_vals, dtype=float)}
    for name in _AXIS_NAMES[1:]:
        axes[name] = values[name] if name in values else np.array([nominal[name]], dtype=float)
    shape = tuple(len(v) for v in axes.values())
    n = math.prod(shape)                       # a Python int: no overflow
    options = integrator_options(rtol, atol)
    executor = as_executor(executor)
    chunk_size = check_chunk_size(chunk_size)
    n_cols = len(INPUT_COLUMNS) + len(HEADLINE_KEYS)
    plan_work(n, n_cols, model, executor, what="stagesep sweep", label="grid", progress=progress)
    table = np.empty((n, n_cols))
    _fill_grid_inputs(table, axes)
    if model in BATCH_MODELS:
        options["refine_peaks"] = bool(refine_peaks)
        cases = _GridParams(np.stack([_kn.params_from_vehicle(b) for b in bases], axis=1), axes)
    else:
        cases = _GridVehicles(bases, axes)
    batch = model in BATCH_MODELS
    _, status, reasons = sweep_cases(cases if batch else None, None if batch else cases, model,
                                     executor=executor, chunk_size=chunk_size, progress=progress,
                                     options=options, out=table[:, len(INPUT_COLUMNS):])
    return SweepResult(columns=INPUT_COLUMNS + tuple(HEADLINE_KEYS), data=table, status=status,
                       model=model, int_columns=("case",), n_inputs=len(INPUT_COLUMNS),
                       reasons=reasons, axes=dict(axes))


class _GridParams:
    """Kernel parameters of the grid's cases, built chunk by chunk: ``P[:, a:b]``."""

    def __init__(self, base_P, axes):
        self.base_P, self.axes = base_P, axes
        self.shape = (base_P.shape[0], math.prod(len(v) for v in axes.values()))

    def __getitem__(self, key):
        _, cols = key
        inputs, case_index = _grid_inputs(self.axes, cols.start, cols.stop)
        P = self.base_P[:, case_index].copy()
        for j, name in enumerate(_AXIS_NAMES[1:], start=1):
            P[_P_ROW[name]] = inputs[:, j]
        return P


class _GridVehicles:
    """The grid's cases as vehicles, built chunk by chunk: ``vehicles[a:b]``."""

    def __init__(self, bases, axes):
        self.bases, self.axes = bases, axes

    def __len__(self):
        return math.prod(len(v) for v in self.axes.values())

    def __getitem__(self, sl):
        inputs, case_index = _grid_inputs(self.axes, sl.start, sl.stop)
        return [self.bases[c].replace(spin=x[1], shoe_spacing=x[2], phase1_travel=x[3], mu=x[4])
                for c, x in zip(case_index.tolist(), inputs.tolist())]
