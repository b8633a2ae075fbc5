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
import functools
import math
import os
import sys
import threading
import time
from concurrent import futures as _cf
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .engine.registry import BATCH_MODELS, DEFAULT_MODEL  # longren goes case by case
from .models import reduced as _kn
from .models.headline import EXACT_ONLY_KEYS
from .result import HEADLINE_KEYS
from .parameters import as_number, check_tolerances
from .parameters import get as _param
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

#: Most points one range START:STOP:N may have.
MAX_AXIS_POINTS = 10_000_000
#: Most cases per chunk (a chunk is the unit of progress and of lost work on Ctrl-C).
MAX_CHUNK = 1_000_000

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
# Labelled table
# ==========================================================================
STATUS_OK = 0
#: Codes given outside the batch engine (which has :data:`stagesep_core.engine.STATUS_TEXT`).
STATUS_SPIN_REVERSED = 20
STATUS_NONFINITE = 21
STATUS_INVALID = 90
STATUS_INTEGRATION = 98
STATUS_FAILED = 99
_OWN_STATUS_TEXT = {
    STATUS_SPIN_REVERSED: "no result: spin at rear release not positive (the coning angle "
                          "of Eq. (60) is undefined; outside the spin-stabilized models)",
    STATUS_NONFINITE: "no result: an output is not finite",
    STATUS_INVALID: "invalid input",
    STATUS_INTEGRATION: "no result: the integration failed",
    STATUS_FAILED: "failed",
}


@functools.lru_cache(maxsize=None)
def _status_text(code: int) -> str:
    from .engine import STATUS_TEXT

    if code in STATUS_TEXT:
        return STATUS_TEXT[code]
    return _OWN_STATUS_TEXT.get(code, f"status {code}")


_CONING = HEADLINE_KEYS.index("coning_angle_at_rear_release_deg")
#: Columns every completed case must give as finite numbers (the exact-only and
#: clearance keys are NaN by design where a model or a vehicle does not give them).
_REQUIRED = np.array([k not in EXACT_ONLY_KEYS for k in HEADLINE_KEYS])


def distrust(data: np.ndarray, status: np.ndarray) -> None:
    """Flag completed rows whose numbers cannot be trusted; blank their outputs (in place).

    A row of headline numbers (columns :data:`HEADLINE_KEYS`) with status 0
    gets :data:`STATUS_NONFINITE` if any required number is not finite, and
    :data:`STATUS_SPIN_REVERSED` if its coning angle is negative: Eq. (60),
    atan[(I_yy1/I_xx1)(q1^2 + r1^2)^(1/2) / p1], is negative exactly when the
    spin p1 at rear release is.
    """
    done = status == STATUS_OK
    with np.errstate(invalid="ignore"):
        nonfinite = done & ~np.all(np.isfinite(data[:, :len(HEADLINE_KEYS)][:, _REQUIRED]), axis=1)
        reversed_ = done & ~nonfinite & (data[:, _CONING] < 0.0)
    status[nonfinite] = STATUS_NONFINITE
    status[reversed_] = STATUS_SPIN_REVERSED
    data[nonfinite | reversed_] = np.nan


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
        0 = ok; else see :data:`stagesep_core.engine.STATUS_TEXT`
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
    #: ``{row: why it has no numbers}`` where a status code alone does not say it
    reasons: dict = field(default_factory=dict, repr=False)

    def status_text(self, row: int) -> str:
        """``"ok"`` or why row ``row`` has no numbers."""
        st = int(self.status[row])
        if st == STATUS_OK:
            return "ok"
        return self.reasons.get(row) or _status_text(st)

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
        out["status_text"] = np.array([self.status_text(i) for i in range(len(self))], dtype=object)
        return out

    def csv_header(self, units: str = "US") -> list:
        """CSV header: inputs, ``model``, outputs, ``status`` (unit suffixes of ``units``)."""
        from .units import column

        cols = [column(c, units)[0] for c in self.columns]
        return cols[: self.n_inputs] + ["model"] + cols[self.n_inputs:] + ["status"]

    def to_csv(self, path_or_file, units: str = "US") -> None:
        """Write one row per case.

        Columns: the input columns, ``model``, the output columns, then
        ``status`` (``ok`` or why the case has no numbers).  ``units="SI"``
        writes lengths, speeds, masses, inertias, forces and moments in m, m/s,
        kg, kg m², N, N m, the unit in each column name (``tipoff_moment_peak_N_m``).
        Floats are written with 12 significant digits; missing values are empty.
        A path is written atomically (:func:`stagesep_core.atomicio.atomic_open`):
        complete, or not at all, an existing file untouched on failure.
        """
        if isinstance(path_or_file, (str, bytes)) or hasattr(path_or_file, "__fspath__"):
            from .atomicio import atomic_open, check_output_path

            path = check_output_path(path_or_file, "path")
            with atomic_open(path, "w", newline="") as fh:
                self._write_csv(fh, units)
        else:
            self._write_csv(path_or_file, units)

    def _write_csv(self, fh, units: str = "US", block: int = 65536) -> None:
        from .units import column

        w = csv.writer(fh, lineterminator="\n")
        w.writerow(self.csv_header(units))
        int_idx = {self.columns.index(c) for c in self.int_columns if c in self.columns}
        scale = [column(c, units)[1] for c in self.columns]
        n_in = self.n_inputs
        for a in range(0, len(self), block):     # in blocks: memory does not grow with rows
            for i, row in enumerate(self.data[a:a + block].tolist(), start=a):
                cells = []
                for j, x in enumerate(row):
                    if x != x:  # NaN
                        cells.append("")
                    elif j in int_idx:
                        cells.append(str(int(x)))
                    else:
                        cells.append(format(x * scale[j], ".12g"))
                w.writerow(cells[:n_in] + [self.model] + cells[n_in:] + [self.status_text(i)])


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
#: The bar is redrawn at least this often, s, even while no chunk completes.
PROGRESS_TICK_S = 0.5


class _Progress:
    """A tqdm bar on stderr that shows up after :data:`PROGRESS_DELAY_S` even if
    no chunk has finished by then (a ticker thread redraws it: elapsed time)."""

    def __init__(self, total, unit):
        from tqdm import tqdm

        # `delay`: nothing is drawn unless the run lasts more than 1.5 s.
        self.bar = tqdm(total=total, unit=unit, file=sys.stderr, delay=PROGRESS_DELAY_S,
                        leave=False, dynamic_ncols=True, mininterval=0.25)
        self.lock = threading.Lock()
        self.done = threading.Event()
        self.ticker = threading.Thread(target=self._tick, daemon=True)
        self.ticker.start()

    def _tick(self):
        while not self.done.wait(PROGRESS_TICK_S):
            with self.lock:
                self.bar.update(0)

    def update(self, n):
        with self.lock:
            self.bar.update(n)

    def close(self):
        self.done.set()
        self.ticker.join()
        self.bar.close()


def _progress_bar(total, progress, unit):
    if progress is False or total <= 0:
        return None
    return _Progress(total, unit)


def _chunk_getter(chunks):
    """``get(i) -> args`` of a sequence of argument tuples or a callable building them."""
    return chunks if callable(chunks) else chunks.__getitem__


def run_chunks(fn: Callable, chunks, sizes: Sequence[int], *,
               executor=None, progress=None, unit="case", on_result=None) -> list:
    """Run ``fn(*args)`` for each chunk, in order, serially or on an executor.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function.
    chunks : sequence of tuple, or callable
        Arguments of each call, or ``chunks(i) -> args`` building them when
        needed (memory then does not grow with the number of chunks).
    sizes : sequence of int
        Cases in each chunk (for the progress bar).
    executor : concurrent.futures.Executor, optional
        Where to run the chunks (None: here, one after another).  At most a
        few chunks per worker are submitted at a time.
    progress : bool or None
        False: no bar; None/True: a tqdm bar on stderr if the run lasts > 1.5 s.
    on_result : callable, optional
        ``on_result(i, result)`` is handed each result (which is then not kept).

    Returns
    -------
    list
        Results in chunk order (None entries if ``on_result`` is given).
    """
    executor = _as_executor(executor)
    get = _chunk_getter(chunks)
    n_chunks = len(sizes)
    bar = _progress_bar(int(sum(sizes)), progress, unit)
    results = [None] * n_chunks

    def done(i, result):
        if on_result is not None:
            on_result(i, result)
        else:
            results[i] = result
        if bar is not None:
            bar.update(sizes[i])

    try:
        if executor is None:
            for i in range(n_chunks):
                done(i, fn(*get(i)))
        else:
            _run_on(executor, fn, get, n_chunks, done)
    finally:
        if bar is not None:
            bar.close()
    return results


def _run_on(executor, fn, get, n_chunks, done):
    """Submit chunks with a bounded number in flight; hand results to ``done``."""
    workers = getattr(executor, "_max_workers", None) or 2
    limit = 2 * workers + 2
    pending = {}
    nxt = 0
    try:
        while nxt < n_chunks or pending:
            while nxt < n_chunks and len(pending) < limit:
                pending[executor.submit(fn, *get(nxt))] = nxt
                nxt += 1
            if all(isinstance(f, _cf.Future) for f in pending):
                finished, _ = _cf.wait(pending, return_when=_cf.FIRST_COMPLETED)
            else:  # pragma: no cover - executors with foreign futures
                finished = [next(iter(pending))]
            for fut in finished:
                done(pending.pop(fut), fut.result())
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise


def _default_chunk(n, executor, per_case_slow):
    """The chunking rule (sweeps and Monte Carlo): cases per chunk for n cases."""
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
    """Worker: the batch engine on a parameter chunk -> (data, status, reasons)."""
    from .engine import simulate_batch

    out = simulate_batch(P, model, **options)
    data, status = out.data, out.status.astype(np.int64)
    distrust(data, status)
    return data, status, {}


def _one_case(v, model, options):
    """Headline row of one vehicle on the one-case path -> (row, status, reason)."""
    from .simulate import SeparationStalled, simulate

    try:
        r = simulate(v, model=model, free_flight_time=0.0, **options)
        s = r.summary()
    except SeparationStalled as exc:
        return None, 3 if exc.phase == 1 else 13, ""
    except InputError as exc:
        return None, STATUS_INVALID, f"invalid input: {exc}"
    except RuntimeError as exc:        # solve_ivp failed, or no release by t_max
        return None, STATUS_INTEGRATION, f"no result: {exc}"
    except Exception as exc:  # noqa: BLE001 - one bad case must not sink a sweep
        return None, STATUS_FAILED, f"failed: {type(exc).__name__}: {exc}"
    code, why = untrusted(r, s)
    if code:
        return None, code, why
    return [s[k] for k in HEADLINE_KEYS], STATUS_OK, ""


def untrusted(result, summary: dict) -> tuple:
    """``(0, "")``, or (status, reason) if a one-case result's numbers cannot be trusted:
    the spin p1 at rear release is not positive, or a headline number is not finite."""
    p1 = float(result.p1[np.flatnonzero(result.phase == 2)[-1]])
    if not p1 > 0.0:
        return STATUS_SPIN_REVERSED, (f"no result: spin at rear release p1 = {p1:.4g} rad/s is not "
                                      "positive (the coning angle of Eq. (60) is undefined)")
    bad = [k for k in HEADLINE_KEYS if k not in EXACT_ONLY_KEYS and not math.isfinite(summary[k])]
    if bad:
        return STATUS_NONFINITE, f"no result: {', '.join(bad)} not finite"
    return STATUS_OK, ""


def _simulate_chunk(vehicles, model, options):
    """Worker: the one-case path, case by case -> (data, status, reasons)."""
    data = np.full((len(vehicles), len(HEADLINE_KEYS)), np.nan)
    status = np.zeros(len(vehicles), np.int64)
    reasons = {}
    for i, v in enumerate(vehicles):
        row, status[i], why = _one_case(v, model, options)
        if row is not None:
            data[i] = row
        if why:
            reasons[i] = why
    distrust(data, status)
    return data, status, reasons


def _check_model(model):
    from .simulate import MODELS

    if not isinstance(model, str) or model not in MODELS:
        raise InputError("--model", model, f"must be one of {', '.join(MODELS)}")


def _check_chunk_size(chunk_size):
    if chunk_size is None:
        return None
    x = as_number("chunk_size", chunk_size)
    if not (x == int(x) and 1 <= x <= MAX_CHUNK):
        raise InputError("chunk_size", chunk_size, f"must be a whole number in [1, {MAX_CHUNK:,}]")
    return int(x)


def integrator_options(rtol=None, atol=None) -> dict:
    """``{"rtol": .., "atol": ..}`` of the given tolerances, checked by the registry's rule."""
    rtol, atol = check_tolerances(rtol, atol)
    return {k: v for k, v in (("rtol", rtol), ("atol", atol)) if v is not None}


# ==========================================================================
# Bounded work: a size estimate before the run
# ==========================================================================
#: Rough wall time of one case on one core, s (docs/sweeps.md: ~0.5 ms exact and
#: ~0.14 ms corrected on the batch engine; 20-60 ms case by case), with a margin.
COST_PER_CASE_S = {"batch": 7e-4, "one-case": 0.06}
#: A run is refused if its table needs more than this fraction of the free memory.
MEMORY_FRACTION = 0.7
#: Runs expected to last longer than this say so on stderr before they start, s.
ANNOUNCE_S = 10.0


def available_memory() -> int | None:
    """Memory available to this process, bytes (``MemAvailable``), or None if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _human(nbytes: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if nbytes < 1000 or unit == "PB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1000.0


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def plan_work(n: int, n_columns: int, model: str, executor, *, what: str, label: str,
              progress=None, unit: str = "case") -> dict:
    """Estimate a run's memory and time; refuse one whose table cannot fit in memory.

    Parameters
    ----------
    n : int
        Number of cases (a Python int: no overflow).
    n_columns : int
        Float columns of the result table.
    what : str
        The command, for messages (``"stagesep sweep"``).
    label : str
        The parameter named when the run is refused (``"grid"``, ``"--samples"``).
    progress : bool or None
        Unless False, a run expected to last > :data:`ANNOUNCE_S` says so on stderr.

    Returns
    -------
    dict
        ``bytes``, ``seconds``, ``workers``.

    Raises
    ------
    InputError
        If the table would need more than :data:`MEMORY_FRACTION` of the free memory.
    """
    per_row = 8 * (n_columns + 1)             # float table + int status
    need = n * per_row + (n // 100) * 64      # + ~1 % failure reasons
    free = available_memory()
    if free is not None and need > MEMORY_FRACTION * free:
        raise InputError(label, f"{n:,} {unit}s",
                         f"the result table would need about {_human(need)} of memory, "
                         f"{_human(free)} is available; use fewer {unit}s or split the run")
    workers = 1 if executor is None else (getattr(executor, "_max_workers", None) or 1)
    cost = COST_PER_CASE_S["batch" if model in BATCH_MODELS else "one-case"]
    seconds = n * cost / workers
    if progress is not False and seconds > ANNOUNCE_S:
        print(f"{what}: {n:,} {unit}s, model {model}: about {_duration(seconds)} on "
              f"{workers} worker{'s' if workers > 1 else ''}, {_human(need)} of memory",
              file=sys.stderr, flush=True)
    return {"bytes": need, "seconds": seconds, "workers": workers}


def sweep_cases(params: np.ndarray | None, vehicles: Sequence[Vehicle] | None, model: str, *,
                executor=None, chunk_size=None, progress=None, options=None, out=None):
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
    out : ndarray (n_cases, len(HEADLINE_KEYS)), optional
        Fill this array (e.g. a view of the result table) instead of a new one.

    Returns
    -------
    (data, status, reasons) : (ndarray (n_cases, len(HEADLINE_KEYS)), ndarray of int, dict)
        ``reasons``: ``{case: why it has no numbers}`` where the status code alone
        does not say it.
    """
    _check_model(model)
    options = dict(options or {})
    options.update(integrator_options(options.pop("rtol", None), options.pop("atol", None)))
    executor = _as_executor(executor)
    batch = model in BATCH_MODELS
    n = params.shape[1] if batch else len(vehicles)
    size = _check_chunk_size(chunk_size) or _default_chunk(n, executor, not batch)
    slices = _chunk_slices(n, size)
    if batch:
        def chunk(i):
            a, b = slices[i]
            return np.ascontiguousarray(params[:, a:b]), model, options
        fn = _batch_chunk
    else:
        def chunk(i):
            a, b = slices[i]
            return list(vehicles[a:b]), model, options
        fn = _simulate_chunk
    data = np.full((n, len(HEADLINE_KEYS)), np.nan) if out is None else out
    status = np.zeros(n, np.int64)
    reasons = {}

    def store(i, result):
        a, b = slices[i]
        data[a:b], status[a:b] = result[0], result[1]
        reasons.update({a + k: v for k, v in result[2].items()})

    run_chunks(fn, chunk, [b - a for a, b in slices], executor=executor, progress=progress,
               on_result=store)
    return data, status, reasons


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
        the ranges of :mod:`stagesep_core.parameters`.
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
        Progress bar on stderr when the run lasts > 1.5 s, and an estimate of
        the time of a run expected to last > 10 s (default); False: neither.
    rtol, atol : float, optional
        Integrator tolerances (defaults: the batch engine's, or simulate's);
        :func:`stagesep_core.parameters.check_tolerances`.
    refine_peaks : bool
        Batch engine: refine phase maxima between steps (default True).

    Returns
    -------
    SweepResult
        Columns :data:`INPUT_COLUMNS` + :data:`~stagesep_core.result.HEADLINE_KEYS`,
        rows in grid order (C order over the axes of :data:`SWEEP_AXES`).  Rows
        without numbers have a status and, in :attr:`reasons`, why.

    Raises
    ------
    InputError
        Naming the flag/parameter, the value and what is allowed; also for a
        grid whose table would not fit in memory.
    """
    _check_model(model)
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
    executor = _as_executor(executor)
    chunk_size = _check_chunk_size(chunk_size)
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
