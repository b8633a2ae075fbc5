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


def jit_module(mod, cache: bool = True) -> dict:
    """Compile every plain function of ``mod`` with numba, calls between them included.

    Kernels call each other as plain Python functions; numba needs the callees
    to be dispatchers too, so each function is copied with a globals dict in
    which the module's functions are replaced by their compiled copies.
    Returns that dict (name -> dispatcher, plus the module's constants).
    Without numba the module's own functions are returned.
    """
    import types

    g = dict(vars(mod))
    if not HAVE_NUMBA:
        return g
    for name, obj in vars(mod).items():
        if isinstance(obj, types.FunctionType) and obj.__module__ == mod.__name__:
            fn = types.FunctionType(obj.__code__, g, name, obj.__defaults__, obj.__closure__)
            fn.__qualname__ = obj.__qualname__
            g[name] = _njit(cache=cache, error_model="numpy")(fn)
    return g
