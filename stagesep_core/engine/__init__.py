"""The batch engine: many separations in compiled code, each with its own steps and events.

The one-case path (:func:`stagesep_core.runs.simulate`) integrates one vehicle with
``scipy.integrate.solve_ivp``; its cost is dominated by solve_ivp's per-step
Python overhead.  This package integrates a whole batch of parameter vectors
in compiled code, one case after another (chunks of cases run in parallel on
an executor: the compiled code releases the GIL).  Its parts, one module each:

* :mod:`.tableau` -- DOP853's coefficients and the controller's constants (solve_ivp's);
* :mod:`.step` -- one Runge-Kutta step, the error norm, the initial step;
* :mod:`.dense` -- the step's 7th-order dense output;
* :mod:`.events` -- event location on the dense output, kink aiming;
* :mod:`.jumps` -- jumps of the right-hand side (a spring's end of stroke): each step
  on one smooth branch, the step cut and restarted where a jump is crossed;
* :mod:`.control` -- step-size control (one accepted step);
* :mod:`.peaks` -- maxima of observables of the continuous solution;
* :mod:`.phase` -- the phase loop; :mod:`.solve` -- the case loop (phases 1, 2 and an
  optional phase 3: ``exact`` flies free until the aft end leaves the lower stage's bore);
* :mod:`.plugin` -- the slots a model fills; :mod:`.model` -- :class:`BatchModel`;
* :mod:`.build` -- binding a model, numba compile and cache, :class:`BatchEngine`;
* :mod:`.registry` -- the plug-ins by name (the model table,
  :mod:`stagesep_core.models.table`, registers ``exact`` and ``corrected``) and their engines;
  the engine imports no model.

Default tolerances: ``rtol = 1e-8`` for ``exact``, 1e-7 (:data:`DEFAULT_RTOL`) for
``corrected``: the headline numbers agree with the one-case path (rtol 1e-10) to
< 1e-4 relative (``tests/test_batch.py``, ``benchmarks/bench_sweeps.py``).
"""

from .build import DEFAULT_ATOL, DEFAULT_RTOL, DEFAULT_T_MAX, BatchEngine, BatchOutput  # noqa: F401
from .model import BatchModel  # noqa: F401
from ..inputs.statuses import STALLED  # noqa: F401
from ..inputs.statuses import TEXT as STATUS_TEXT  # noqa: F401
from .registry import (batch_models, default_model, get_engine, params_for,  # noqa: F401
                       register, simulate_batch)
