"""``import stagesep_core`` stays light: the models (numba, scipy.integrate) load on first use
of a name that needs them, and every name of the package top still resolves."""

from __future__ import annotations

import subprocess
import sys

import stagesep_core


def test_import_loads_neither_numba_nor_scipy_integrate():
    heavy = ("numba", "scipy.integrate", "stagesep_core.runs.simulate", "stagesep_core.models")
    code = f"import sys, stagesep_core; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_lazy_names_resolve_to_the_core_definitions():
    from stagesep_core.models.headline import HEADLINE_KEYS
    from stagesep_core.models.table import MODELS
    from stagesep_core.runs.result import SeparationResult
    from stagesep_core.runs.simulate import simulate

    assert stagesep_core.simulate is simulate
    assert stagesep_core.MODELS is MODELS
    assert stagesep_core.SeparationResult is SeparationResult
    assert stagesep_core.HEADLINE_KEYS is HEADLINE_KEYS
    assert set(stagesep_core.__all__) <= set(dir(stagesep_core))
    for name in stagesep_core.__all__:
        getattr(stagesep_core, name)
