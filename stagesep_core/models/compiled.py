"""The reduced models' and the headline formulas' kernels, compiled once per process.

The kernels of :mod:`.reduced` and :mod:`.headline` are plain-number functions
(they also run on numpy arrays); numba compiles copies of them in which calls
between kernels go to the compiled copies (:func:`stagesep_core._jit.jit_module`).
"""

from __future__ import annotations

import threading

from .._jit import jit_module
from ..inputs import outputs
from . import headline, reduced

_COMPILED: dict = {}
_LOCK = threading.Lock()


def kernel(name: str):
    """Kernel ``name`` of :mod:`.reduced` or :mod:`.headline`, compiled (cached on disk)."""
    with _LOCK:
        if not _COMPILED:
            # the outputs registry: headline_row's column and event-value layouts derive from it
            _COMPILED.update(jit_module(reduced, headline, depends=(outputs,)))
    return _COMPILED[name]
