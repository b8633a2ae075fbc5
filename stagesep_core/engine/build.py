"""Building an engine for one model: bind, compile, cache.

The engine functions (:mod:`.step`, :mod:`.dense`, :mod:`.events`, :mod:`.jumps`, :mod:`.peaks`,
:mod:`.control`, :mod:`.phase`, :mod:`.solve` and the dispatchers of
:mod:`.plugin`) are templates: for each model, copies of them are made whose
globals are one shared namespace in which the plug-in slots name that model's
functions and sizes, and the copies are compiled with numba.  Nothing is
written into a module's globals.

Compilation and caching: numba's cache is keyed on the source file of the
function it compiles, so a function that merely *calls* a changed kernel would
keep stale machine code.  Each copy's qualified name therefore carries a
fingerprint of the engine's and the model's source files (and numba's and
numpy's versions): change any of them and a fresh compile happens; stale cache
files of the same model are removed.  First compile about 20-40 s on the
2-core machine, a cached load well under a second (``benchmarks/bench_sweeps.py
--cold``).  Set ``NUMBA_CACHE_DIR`` where the package directory is read-only.
"""

from __future__ import annotations

import glob
import hashlib
import os
import threading
import time
import types
from dataclasses import dataclass

import numpy as np

from . import control, dense, events, jumps, peaks, phase, plugin, solve, step, tableau
from .._jit import HAVE_NUMBA
from ..inputs.parameters import InputError
from ..inputs.statuses import RECONTACT, WATCH_HORIZON
from .model import BatchModel, never_stall, no_break, noop_handoff, noop_obs

__all__ = ["BatchEngine", "BatchOutput", "ENGINE_MODULES", "DEFAULT_RTOL", "DEFAULT_ATOL",
           "DEFAULT_T_MAX"]

#: Modules whose functions make up the engine (in dependency order).
ENGINE_MODULES = (plugin, step, dense, events, jumps, peaks, control, phase, solve)

#: Default relative tolerance of the batch integrator (DOP853 error norm).
DEFAULT_RTOL = 1e-7
#: Default absolute tolerance of the batch integrator.
DEFAULT_ATOL = 1e-12
#: Default bound on the time of each phase, s: a case whose event does not
#: happen by then is flagged (status 1 or 11), its row set to NaN.
DEFAULT_T_MAX = 60.0
_FASTMATH = {"contract", "arcp", "nsz"}  # FMA contraction etc.; no "nnan"/"ninf" (NaN must propagate)


@dataclass
class BatchOutput:
    """Raw engine output for a parameter batch.

    Attributes
    ----------
    columns : tuple of str
        Column names of ``data``.
    data : ndarray, shape (n_cases, n_columns)
        One row per case; NaN where the case failed (see ``status``).
    status : ndarray of int, shape (n_cases,)
        0 = ok, else a code of :data:`stagesep_core.engine.STATUS_TEXT`.
    n_steps : ndarray of int, shape (n_cases,)
        Accepted integration steps, all phases.
    """

    columns: tuple
    data: np.ndarray
    status: np.ndarray
    n_steps: np.ndarray

    def column(self, key: str) -> np.ndarray:
        """Values of one column."""
        return self.data[:, self.columns.index(key)]


def _engine_functions():
    for mod in ENGINE_MODULES:
        for name, obj in vars(mod).items():
            if isinstance(obj, types.FunctionType) and obj.__module__ == mod.__name__ \
                    and obj.__name__ == name and not name.startswith("_"):
                yield name, obj


def fingerprint(model: BatchModel) -> str:
    """Hash of everything frozen into a model's machine code."""
    try:
        import numba
        version = numba.__version__
    except ImportError:  # pragma: no cover
        version = "no numba"
    h = hashlib.sha256()
    paths = [m.__file__ for m in ENGINE_MODULES + (tableau,)] + [__file__] + list(model.sources)
    for path in paths:
        with open(path, "rb") as fh:
            h.update(fh.read())
    h.update(version.encode())
    h.update(np.__version__.encode())
    h.update(model.name.encode())
    # settings frozen into the machine code as constants
    h.update(repr((model.n_phase1, model.n_phase2, model.n_obs1, model.n_obs2,
                   model.n_switch1, model.n_switch2, model.first_step,
                   tuple(model.columns), model.n_phase3, model.n_obs3,
                   model.n_switch3, model.n_jump)).encode())
    return h.hexdigest()[:12]


def _as_compiled(fn, default):
    import numba

    fn = default if fn is None else fn
    if hasattr(fn, "py_func"):  # already a numba dispatcher
        return fn
    return numba.njit(error_model="numpy")(fn)


def _as_python(fn, default):
    fn = default if fn is None else fn
    return getattr(fn, "py_func", fn)


def namespace(model: BatchModel, compiled: bool = True) -> tuple[dict, str]:
    """The shared globals of one model's engine functions, and its fingerprint.

    With ``compiled=False`` everything stays plain Python (same source, no numba).
    """
    fp = fingerprint(model)
    bind = _as_compiled if compiled else _as_python
    g: dict = {}
    for mod in ENGINE_MODULES:
        g.update({k: v for k, v in vars(mod).items() if not k.startswith("__")})
    g.update(
        init1=bind(model.init1, None), rhs1=bind(model.rhs1, None), event1=bind(model.event1, None),
        to2=bind(model.to2, None), rhs2=bind(model.rhs2, None), event2=bind(model.event2, None),
        headline=bind(model.headline, None),
        obs1=bind(model.obs1, noop_obs), obs2=bind(model.obs2, noop_obs),
        stall1=bind(model.stall1, never_stall), stall2=bind(model.stall2, never_stall),
        switch1=bind(model.switch1, noop_obs), switch2=bind(model.switch2, noop_obs),
        # phase 3 (optional): the defaults make an empty phase that is never run
        to3=bind(model.to3, noop_handoff), rhs3=bind(model.rhs3, noop_obs),
        event3=bind(model.event3, never_stall), obs3=bind(model.obs3, noop_obs),
        stall3=bind(model.stall3, never_stall), switch3=bind(model.switch3, noop_obs),
        next_break=bind(model.next_break, no_break),
        N_SWITCH1=int(model.n_switch1 if model.switch1 is not None else 0),
        N_SWITCH2=int(model.n_switch2 if model.switch2 is not None else 0),
        N_SWITCH3=int(model.n_switch3 if model.switch3 is not None else 0),
        N_PHASE1=int(model.n_phase1), N_PHASE2=int(model.n_phase2),
        N_PHASE3=int(model.n_phase3 if model.rhs3 is not None else 0),
        N_OBS1=int(model.n_obs1 if model.obs1 is not None else 0),
        N_OBS2=int(model.n_obs2 if model.obs2 is not None else 0),
        N_OBS3=int(model.n_obs3 if model.obs3 is not None else 0),
        N_JUMP=int(model.n_jump),
        N_OUT=len(model.columns),
        FIRST_STEP=float(model.first_step or 0.0),
    )
    prefix = f"engine_{model.name}_{fp}"
    for name, src in list(_engine_functions()):
        fn = types.FunctionType(src.__code__, g, name, src.__defaults__, None)
        fn.__qualname__ = f"{prefix}.{name}"
        fn.__module__ = src.__module__
        fn.__doc__ = src.__doc__
        if compiled:
            import numba

            fn = numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=_FASTMATH)(fn)
        g[name] = fn
    return g, fp


def _prune_stale_cache(name, fp):
    """Remove numba cache files of older builds of the same model."""
    for mod in ENGINE_MODULES:
        path = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
            os.path.dirname(mod.__file__), "__pycache__")
        for f in glob.glob(os.path.join(path, "**", f"*engine_{name}_*"), recursive=True):
            if f"engine_{name}_{fp}." not in os.path.basename(f):
                try:
                    os.remove(f)
                except OSError:
                    pass


class BatchEngine:
    """The batch integrator of one :class:`BatchModel`.

    Built lazily: the first :meth:`solve` (or :meth:`compile`) compiles or
    loads from numba's cache.  The build is thread-safe and the compiled
    function releases the GIL, so a ``ThreadPoolExecutor`` runs chunks on
    several cores.

    Parameters
    ----------
    model : BatchModel
    compiled : bool
        False runs the very same engine functions as plain Python (no numba,
        no compile; ~1000x slower): for checking the algorithm on small
        problems, and the fallback when numba is missing.
    """

    def __init__(self, model: BatchModel, compiled: bool | None = None):
        self.model = model
        if compiled is None:        # the one numba switch (STAGESEP_NO_NUMBA=1: plain Python)
            compiled = HAVE_NUMBA
        self.compiled = bool(compiled)
        self._solve = None
        self._lock = threading.Lock()
        self.compile_seconds = None

    def compile(self) -> float:
        """Build (compile or load from cache) now; returns the seconds it took."""
        with self._lock:
            if self._solve is None:
                t0 = time.perf_counter()
                g, fp = namespace(self.model, compiled=self.compiled)
                if self.compiled:
                    _prune_stale_cache(self.model.name, fp)
                disp = g["solve_cases"]
                n = self.model
                P = np.zeros((max(len(n.param_names), 1), 0))
                out = np.empty((0, len(n.columns)))
                disp(P, DEFAULT_RTOL, DEFAULT_ATOL, DEFAULT_T_MAX, True, out,
                     np.empty(0, np.int64), np.empty(0, np.int64))
                self._solve = disp
                self.compile_seconds = time.perf_counter() - t0
        return self.compile_seconds

    def solve(self, P, *, rtol=None, atol=DEFAULT_ATOL, t_max=DEFAULT_T_MAX,
              refine_peaks=True) -> BatchOutput:
        """Integrate every column of ``P``.

        Parameters
        ----------
        P : array_like, shape (n_params, n_cases)
            Parameter vectors, one column per case.
        rtol, atol : float
            DOP853 tolerances (as ``solve_ivp``'s, scalar ``atol``); ``rtol=None``
            takes the model's ``default_rtol``.
        t_max : float
            Bound on each phase's duration, s.
        refine_peaks : bool
            Refine phase maxima between steps (else: maxima of step samples).

        Returns
        -------
        BatchOutput
        """
        P = np.ascontiguousarray(np.asarray(P, dtype=np.float64))
        if P.ndim == 1:
            P = P[:, None]
        if P.ndim != 2:
            raise InputError("P", P.shape, "must be (n_params, n_cases)")
        if self.model.check_params is not None:
            self.model.check_params(P)
        if rtol is None:
            rtol = self.model.default_rtol or DEFAULT_RTOL
        npar = len(self.model.param_names)
        if npar and P.shape[0] != npar:
            raise InputError("P", P.shape, f"must have {npar} rows ({', '.join(self.model.param_names)})")
        for name, val in (("rtol", rtol), ("atol", atol)):
            if not (float(val) > 0.0 and np.isfinite(float(val))):
                raise InputError(name, val, "must be a finite number > 0")
        if not (float(t_max) > 0.0):
            raise InputError("t_max", t_max, "must be > 0 s")
        self.compile()
        n = P.shape[1]
        out = np.full((n, len(self.model.columns)), np.nan)   # a column no slot writes stays NaN
        status = np.zeros(n, np.int64)
        steps = np.zeros(n, np.int64)
        self._solve(P, float(rtol), float(atol), float(t_max), bool(refine_peaks), out,
                    status, steps)
        if "t_recontact_s" in self.model.columns:     # recontact: its own status, numbers kept
            rc = (status == 0) & np.isfinite(out[:, self.model.columns.index("t_recontact_s")])
            status[rc] = RECONTACT
        if "recontact_at" in self.model.columns:      # the watch's horizon: its own status
            at = out[:, self.model.columns.index("recontact_at")]
            status[(status == 0) & (at == 3.0)] = WATCH_HORIZON
        if self.model.trust is not None:        # the trust rule, at the source
            self.model.trust(out, status)
        return BatchOutput(tuple(self.model.columns), out, status, steps)
