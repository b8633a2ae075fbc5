"""Parameter sweeps: full grids of separations, run in chunks on any executor.

>>> from stagesep_core.sweeps import sweep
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
:func:`stagesep_core.simulate`, case by case (slow, but the same API).

Parallelism: pass any :class:`concurrent.futures.Executor` (``ThreadPoolExecutor``
-- the compiled engine releases the GIL --, ``ProcessPoolExecutor``, or a
dask ``distributed.Client(...).get_executor()``); the grid is cut into chunks
that are submitted to it.  Results do not depend on the executor or on the
chunk size.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from concurrent import futures as _cf
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .engine.registry import BATCH_MODELS, DEFAULT_MODEL  # longren goes case by case
from .models import reduced as _kn
from .result import HEADLINE_KEYS
from .vehicle import SCANNER_CASES, InputError, Vehicle, scanner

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
# Labelled table
# ==========================================================================
STATUS_OK = 0


def _status_text(code: int) -> str:
    from .engine import STATUS_TEXT

    if code in STATUS_TEXT:
        return STATUS_TEXT[code]
    if code == 90:
        return "invalid input"
    if code == 99:
        return "failed"
    return f"status {code}"


@dataclass
class Table:
    """A labelled 2-D float array, one row per case (no pandas needed).

    Attributes
    ----------
    columns : tuple of str
        Column names of ``data``.
    data : ndarray, shape (n_rows, n_columns)
        Values (NaN where a case failed or an input is not defined).
    status : ndarray of int, shape (n_rows,)
        0 = ok; else see :data:`stagesep_core.batch.STATUS_TEXT`
        (3/13 = stalled, binding).
    model : str
        Model of the separations.
    """

    columns: tuple
    data: np.ndarray
    status: np.ndarray
    model: str = DEFAULT_MODEL
    #: columns written as whole numbers in CSV
    int_columns: tuple = field(default=("case",), repr=False)
    #: number of leading input columns (``model`` is written after them)
    n_inputs: int = field(default=0, repr=False)

    def __len__(self) -> int:
        return self.data.shape[0]

    def column(self, key: str) -> np.ndarray:
        """One column (a view of ``data``)."""
        try:
            return self.data[:, self.columns.index(key)]
        except ValueError:
            raise KeyError(f"{key!r}: columns are {', '.join(self.columns)}") from None

    __getitem__ = column

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the rows that completed."""
        return self.status == STATUS_OK

    def as_dict(self) -> dict:
        """``{column: 1-D array}`` (e.g. for ``pandas.DataFrame(table.as_dict())``)."""
        out = {k: self.data[:, i] for i, k in enumerate(self.columns)}
        out["model"] = np.full(len(self), self.model, dtype=object)
        out["status"] = self.status
        return out

    def csv_header(self) -> list:
        """CSV header: inputs, ``model``, outputs, ``status``."""
        cols = list(self.columns)
        return cols[: self.n_inputs] + ["model"] + cols[self.n_inputs:] + ["status"]

    def to_csv(self, path_or_file) -> None:
        """Write one row per case.

        Columns: the input columns, ``model``, the output columns, then
        ``status`` (``ok`` or why the case has no numbers).  Floats are
        written with 12 significant digits; missing values are empty.
        """
        own = isinstance(path_or_file, (str, bytes)) or hasattr(path_or_file, "__fspath__")
        fh = open(path_or_file, "w", newline="") if own else path_or_file
        try:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(self.csv_header())
            int_idx = {self.columns.index(c) for c in self.int_columns if c in self.columns}
            texts = {}
            n_in = self.n_inputs
            for row, st in zip(self.data.tolist(), self.status.tolist()):
                cells = []
                for j, x in enumerate(row):
                    if x != x:  # NaN
                        cells.append("")
                    elif j in int_idx:
                        cells.append(str(int(x)))
                    else:
                        cells.append(format(x, ".12g"))
                if st not in texts:
                    texts[st] = "ok" if st == STATUS_OK else _status_text(st)
                w.writerow(cells[:n_in] + [self.model] + cells[n_in:] + [texts[st]])
        finally:
            if own:
                fh.close()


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
# Executors and chunks
# ==========================================================================
def _as_executor(executor):
    """Accept an Executor, or a dask ``distributed.Client`` (wrapped)."""
    if executor is None or isinstance(executor, _cf.Executor):
        return executor
    if hasattr(executor, "get_executor"):       # distributed.Client
        return executor.get_executor()
    if hasattr(executor, "submit"):
        return executor
    raise InputError("executor", type(executor).__name__,
                     "must be a concurrent.futures.Executor (or a dask distributed.Client)")


#: A progress bar appears only once a run has lasted this long, s.
PROGRESS_DELAY_S = 1.5


def _progress_bar(total, progress, unit):
    if progress is False or total <= 0:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is pinned
        return None
    # `delay`: nothing is drawn unless the run lasts more than 1.5 s.
    return tqdm(total=total, unit=unit, file=sys.stderr, delay=PROGRESS_DELAY_S, leave=False,
                dynamic_ncols=True, mininterval=0.25)


def run_chunks(fn: Callable, chunks: Sequence[tuple], sizes: Sequence[int], *,
               executor=None, progress=None, unit="case") -> list:
    """Run ``fn(*args)`` for each chunk, in order, serially or on an executor.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function.
    chunks : sequence of tuple
        Arguments of each call.
    sizes : sequence of int
        Cases in each chunk (for the progress bar).
    executor : concurrent.futures.Executor, optional
        Where to run the chunks (None: here, one after another).
    progress : bool or None
        False: no bar; None/True: a tqdm bar on stderr if the run lasts > 1.5 s.

    Returns
    -------
    list
        Results in chunk order.
    """
    executor = _as_executor(executor)
    bar = _progress_bar(int(sum(sizes)), progress, unit)
    results = [None] * len(chunks)
    try:
        if executor is None:
            for i, args in enumerate(chunks):
                results[i] = fn(*args)
                if bar is not None:
                    bar.update(sizes[i])
        else:
            futs = {executor.submit(fn, *args): i for i, args in enumerate(chunks)}
            if all(isinstance(f, _cf.Future) for f in futs):
                for fut in _cf.as_completed(futs):
                    i = futs[fut]
                    results[i] = fut.result()
                    if bar is not None:
                        bar.update(sizes[i])
            else:  # pragma: no cover - executors with foreign futures
                for fut, i in futs.items():
                    results[i] = fut.result()
                    if bar is not None:
                        bar.update(sizes[i])
    finally:
        if bar is not None:
            bar.close()
    return results


def _default_chunk(n, executor, per_case_slow):
    if per_case_slow:
        return 4
    if executor is None:
        return 2048
    workers = getattr(executor, "_max_workers", None) or 2
    return int(min(8192, max(16, math.ceil(n / (4 * workers)))))


def _chunk_slices(n, size):
    size = max(1, int(size))
    return [(i, min(n, i + size)) for i in range(0, n, size)]


def _batch_chunk(P, model, options):
    """Worker: the batch engine on a parameter chunk -> (data, status)."""
    from .engine import simulate_batch

    out = simulate_batch(P, model, **options)
    return out.data, out.status


def _simulate_chunk(vehicles, model, options):
    """Worker: the one-case path, case by case -> (data, status)."""
    from .simulate import SeparationStalled, simulate

    data = np.full((len(vehicles), len(HEADLINE_KEYS)), np.nan)
    status = np.zeros(len(vehicles), np.int64)
    for i, v in enumerate(vehicles):
        try:
            s = simulate(v, model=model, free_flight_time=0.0, **options).summary()
        except SeparationStalled as exc:
            status[i] = 3 if "phase 1" in str(exc) else 13
            continue
        except InputError:
            status[i] = 90
            continue
        except Exception:  # noqa: BLE001 - one bad case must not sink a sweep
            status[i] = 99
            continue
        data[i] = [s[k] for k in HEADLINE_KEYS]
    return data, status


def _check_model(model):
    from .simulate import MODELS

    if model not in MODELS:
        raise InputError("--model", model, f"must be one of {', '.join(MODELS)}")


def sweep_cases(params: np.ndarray | None, vehicles: Sequence[Vehicle] | None, model: str, *,
                executor=None, chunk_size=None, progress=None, options=None):
    """Headline numbers of a list of cases, in chunks, on an executor.

    Parameters
    ----------
    params : ndarray (n_params, n_cases) or None
        Kernel parameter vectors (batch models).
    vehicles : sequence of Vehicle or None
        The same cases as vehicles (needed by models without a batch engine).
    model : str
        Model name.
    executor, chunk_size, progress
        See :func:`sweep`.
    options : dict, optional
        Integrator options (``rtol``, ``atol``; batch: ``refine_peaks``, ``t_max``).

    Returns
    -------
    (data, status) : (ndarray (n_cases, len(HEADLINE_KEYS)), ndarray of int)
    """
    _check_model(model)
    options = dict(options or {})
    executor = _as_executor(executor)
    batch = model in BATCH_MODELS
    n = params.shape[1] if batch else len(vehicles)
    if chunk_size is not None and (int(chunk_size) != chunk_size or chunk_size < 1):
        raise InputError("chunk_size", chunk_size, "must be a whole number >= 1")
    size = chunk_size or _default_chunk(n, executor, not batch)
    slices = _chunk_slices(n, size)
    if batch:
        chunks = [(np.ascontiguousarray(params[:, a:b]), model, options) for a, b in slices]
        fn = _batch_chunk
    else:
        chunks = [(list(vehicles[a:b]), model, options) for a, b in slices]
        fn = _simulate_chunk
    results = run_chunks(fn, chunks, [b - a for a, b in slices], executor=executor,
                         progress=progress)
    if not results:
        return np.zeros((0, len(HEADLINE_KEYS))), np.zeros(0, np.int64)
    data = np.concatenate([r[0] for r in results], axis=0)
    status = np.concatenate([r[1] for r in results]).astype(np.int64)
    return data, status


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
            raise InputError("--case", case_values if case_values is not None else phase_deg,
                             "cannot be combined with --vehicle (set --q0/--r0 instead)")
        if isinstance(vehicle, (str, bytes)) or hasattr(vehicle, "__fspath__"):
            from .vehicle_io import load_vehicle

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
        ``phase1_travel`` ft; ``mu`` friction coefficient.
    model : {"exact", "corrected", "longren"}
        ``exact`` (default) and ``corrected`` run on the compiled batch engine;
        ``longren`` through :func:`stagesep_core.simulate`, case by case.
    phase_deg : float, optional
        Initial rates on the Eq. (63) circle at this phase angle (instead of a case).
    q0, r0, dx0, u1 : float, optional
        Fixed overrides of the base vehicle (rad/s, rad/s, ft/s, ft/s).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Run the chunks there (default: in this thread).
    chunk_size : int, optional
        Cases per chunk (default: 2048 serial, about n / (4 workers) on an executor).
    progress : bool or None
        Progress bar on stderr when the run lasts > 1.5 s (default); False: none.
    rtol, atol : float, optional
        Integrator tolerances (defaults: the batch engine's, or simulate's).
    refine_peaks : bool
        Batch engine: refine phase maxima between steps (default True).

    Returns
    -------
    SweepResult
        Columns :data:`INPUT_COLUMNS` + :data:`~stagesep_core.result.HEADLINE_KEYS`,
        rows in grid order (C order over the axes of :data:`SWEEP_AXES`).

    Raises
    ------
    InputError
        Naming the flag/parameter, the value and what is allowed.
    """
    _check_model(model)
    given = {"case": case, "spin": spin, "shoe_spacing": shoe_spacing,
             "phase1_travel": phase1_travel, "mu": mu}
    values = {}
    for name, spec in given.items():
        if spec is not None:
            values[name] = parse_values(_AXIS_FLAG[name], spec, whole=(name == "case"))
    case_vals, bases = _base_vehicles(vehicle, values.get("case"), phase_deg,
                                      dict(q0=q0, r0=r0, dx0=dx0, u1=u1))
    b0 = bases[0]
    nominal = {"spin": b0.conditions.spin, "shoe_spacing": b0.guide.shoe_spacing,
               "phase1_travel": b0.guide.phase1_travel, "mu": b0.conditions.mu}
    axes = {"case": np.asarray(case_vals, dtype=float)}
    for name in _AXIS_NAMES[1:]:
        if name in values:
            vals = values[name]
            for x in vals:  # validate each value once, naming the flag
                try:
                    b0.replace(**{name: float(x)})
                except InputError as exc:
                    raise InputError(_AXIS_FLAG[name], float(x), exc.allowed) from None
            axes[name] = vals.astype(float)
        else:
            axes[name] = np.array([nominal[name]], dtype=float)
    shape = tuple(len(v) for v in axes.values())
    n = int(np.prod(shape))
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    inputs = np.stack([m.ravel() for m in mesh], axis=1)           # (n, 5), C order
    case_index = np.meshgrid(np.arange(len(bases)), *[np.arange(k) for k in shape[1:]],
                             indexing="ij")[0].ravel()
    options = {}
    if rtol is not None:
        options["rtol"] = rtol
    if atol is not None:
        options["atol"] = atol
    if model in BATCH_MODELS:
        options["refine_peaks"] = bool(refine_peaks)
        base_P = np.stack([_kn.params_from_vehicle(b) for b in bases], axis=1)
        P = base_P[:, case_index].copy()
        for j, name in enumerate(_AXIS_NAMES[1:], start=1):
            P[_P_ROW[name]] = inputs[:, j]
        data, status = sweep_cases(P, None, model, executor=executor, chunk_size=chunk_size,
                                   progress=progress, options=options)
    else:
        vehicles = [bases[case_index[i]].replace(
            spin=inputs[i, 1], shoe_spacing=inputs[i, 2], phase1_travel=inputs[i, 3],
            mu=inputs[i, 4]) for i in range(n)]
        data, status = sweep_cases(None, vehicles, model, executor=executor,
                                   chunk_size=chunk_size, progress=progress, options=options)
    table = np.concatenate([inputs, data], axis=1)
    return SweepResult(columns=INPUT_COLUMNS + tuple(HEADLINE_KEYS), data=table, status=status,
                       model=model, int_columns=("case",), n_inputs=len(INPUT_COLUMNS),
                       axes=dict(axes))
