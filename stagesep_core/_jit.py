"""``njit`` when numba is importable, else a no-op (same code, slower)."""

from __future__ import annotations

import os

try:  # pragma: no cover - exercised by the environment, not by a test
    if os.environ.get("STAGESEP_NO_NUMBA"):
        raise ImportError
    from numba import njit as _njit

    def njit(fn=None, **kw):
        kw.setdefault("cache", True)
        kw.setdefault("fastmath", False)
        return _njit(fn, **kw) if fn is not None else _njit(**kw)

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    def njit(fn=None, **kw):
        return fn if fn is not None else (lambda f: f)

    HAVE_NUMBA = False
