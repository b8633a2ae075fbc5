"""Running many cases: executors, chunks, progress, work planning, workers, the result table.

Used by the sweeps (:mod:`stagesep_core.studies.sweeps`, the grid), the Monte Carlo,
``check``, contributions and design, through the public names below:

* :class:`Table` -- a labelled result table (one row per case) and its CSV;
* :func:`sweep_cases` -- headline numbers of a list of cases, in chunks, on an executor;
* :func:`run_chunks` -- any picklable worker over chunks, with a progress bar;
* :func:`plan_work` -- a run's memory and time estimated (and refused) before it starts;
* :func:`batch_chunk`, :func:`simulate_chunk`, :func:`one_case` -- the workers;
* :func:`as_executor`, :func:`default_chunk`, :func:`chunk_slices`, :func:`check_chunk_size`,
  :func:`check_model`, :func:`integrator_options` -- the rules they share.

Statuses and the trust rule come from :mod:`stagesep_core.inputs.statuses` (the batch
engine and ``summary()`` apply it at the source).
"""

from __future__ import annotations

import csv
import math
import os
import sys
import threading
from concurrent import futures as _cf
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..inputs import statuses
from ..atomicio import atomic_open, check_output_path
from ..engine import simulate_batch
from ..models.table import BATCH_MODELS, DEFAULT_MODEL
from ..models.table import check_model as table_check_model
from ..inputs.outputs import HEADLINE_KEYS
from ..inputs.parameters import InputError, as_number, check_tolerances
from .simulate import SeparationStalled, simulate
from ..inputs.units import column
from ..inputs.vehicle import Vehicle

__all__ = ["Table", "MAX_CHUNK", "as_executor", "run_chunks", "plan_work", "sweep_cases",
           "batch_chunk", "simulate_chunk", "one_case", "default_chunk", "chunk_slices",
           "check_chunk_size", "check_model", "integrator_options", "available_memory",
           "PROGRESS_DELAY_S", "PROGRESS_TICK_S", "COST_PER_CASE_S", "MEMORY_FRACTION",
           "ANNOUNCE_S"]

#: Most cases per chunk (a chunk is the unit of progress and of lost work on Ctrl-C).
MAX_CHUNK = 1_000_000


# ==========================================================================
# Labelled table
# ==========================================================================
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
        0 = ok; else a code of :data:`stagesep_core.inputs.statuses.TEXT`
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
        if st == statuses.OK:
            return "ok"
        return self.reasons.get(row) or statuses.text(st)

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
        return self.status == statuses.OK

    def as_dict(self) -> dict:
        """``{column: 1-D array}`` (e.g. for ``pandas.DataFrame(table.as_dict())``)."""
        out = {k: self.data[:, i] for i, k in enumerate(self.columns)}
        out["model"] = np.full(len(self), self.model, dtype=object)
        out["status"] = self.status
        out["status_text"] = np.array([self.status_text(i) for i in range(len(self))], dtype=object)
        return out

    def csv_header(self, units: str = "US") -> list:
        """CSV header: inputs, ``model``, outputs, ``status`` (unit suffixes of ``units``)."""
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
            path = check_output_path(path_or_file, "path")
            with atomic_open(path, "w", newline="") as fh:
                self._write_csv(fh, units)
        else:
            self._write_csv(path_or_file, units)

    def _write_csv(self, fh, units: str = "US", block: int = 65536) -> None:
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


# ==========================================================================
# Executors and chunks
# ==========================================================================
def as_executor(executor):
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
    executor = as_executor(executor)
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


def default_chunk(n, executor, per_case_slow):
    """The chunking rule (sweeps and Monte Carlo): cases per chunk for n cases."""
    if per_case_slow:
        return 4
    if executor is None:
        return 2048
    workers = getattr(executor, "_max_workers", None) or 2
    return int(min(8192, max(16, math.ceil(n / (4 * workers)))))


def chunk_slices(n, size):
    """``[(start, stop), ...]`` of chunks of ``size`` cases over ``n``."""
    size = max(1, int(size))
    return [(i, min(n, i + size)) for i in range(0, n, size)]


def batch_chunk(P, model, options):
    """Worker: the batch engine on a parameter chunk -> (data, status, reasons); the
    engine applies the trust rule."""
    out = simulate_batch(P, model, **options)
    return out.data, out.status.astype(np.int64), {}


def one_case(v, model, options):
    """Headline row of one vehicle on the one-case path -> (row, status, reason)."""
    try:
        r = simulate(v, model=model, free_flight_time=0.0, **options)
    except SeparationStalled as exc:
        return None, 3 if exc.phase == 1 else 13, ""
    except InputError as exc:
        return None, statuses.INVALID, f"invalid input: {exc}"
    except RuntimeError as exc:        # solve_ivp failed, or no release by t_max
        return None, statuses.INTEGRATION, f"no result: {exc}"
    except Exception as exc:  # noqa: BLE001 - one bad case must not sink a sweep
        return None, statuses.FAILED, f"failed: {type(exc).__name__}: {exc}"
    s = r.summary()
    code, why = r.trust()            # the trust rule, as summary() applied it
    if code:
        return None, code, why
    return [s[k] for k in HEADLINE_KEYS], statuses.OK, ""


def simulate_chunk(vehicles, model, options):
    """Worker: the one-case path, case by case -> (data, status, reasons)."""
    data = np.full((len(vehicles), len(HEADLINE_KEYS)), np.nan)
    status = np.zeros(len(vehicles), np.int64)
    reasons = {}
    for i, v in enumerate(vehicles):
        row, status[i], why = one_case(v, model, options)
        if row is not None:
            data[i] = row
        if why:
            reasons[i] = why
    return data, status, reasons


def check_model(model) -> str:
    """``model`` if it names a model (the model table), else ``InputError`` naming ``--model``."""
    return table_check_model(model, "--model")


def check_chunk_size(chunk_size):
    """``chunk_size`` as an int in [1, MAX_CHUNK], or None; ``InputError`` otherwise."""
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
    check_model(model)
    options = dict(options or {})
    options.update(integrator_options(options.pop("rtol", None), options.pop("atol", None)))
    executor = as_executor(executor)
    batch = model in BATCH_MODELS
    n = params.shape[1] if batch else len(vehicles)
    size = check_chunk_size(chunk_size) or default_chunk(n, executor, not batch)
    slices = chunk_slices(n, size)
    if batch:
        def chunk(i):
            a, b = slices[i]
            return np.ascontiguousarray(params[:, a:b]), model, options
        fn = batch_chunk
    else:
        def chunk(i):
            a, b = slices[i]
            return list(vehicles[a:b]), model, options
        fn = simulate_chunk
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
