"""``njit`` when numba is importable, else a no-op (same code, slower)."""

from __future__ import annotations

import hashlib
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


def jit_module(*mods, cache: bool = True, depends=()) -> dict:
    """Compile every plain function of the modules ``mods`` with numba, calls between them included.

    Kernels call each other as plain Python functions; numba needs the callees
    to be dispatchers too, so each function is copied with one globals dict (the
    modules' names merged) in which their functions are replaced by compiled copies.
    Returns that dict (name -> dispatcher, plus the modules' constants).
    Without numba the modules' own functions are returned.  ``depends``: modules whose
    constants the kernels read (their source joins the cache key; nothing of them is compiled).
    """
    import types

    g: dict = {}
    for mod in mods:
        g.update(vars(mod))
    if not HAVE_NUMBA:
        return g
    # numba's cache is keyed on each function's own file: a kernel that calls a
    # changed kernel of another module would keep stale machine code, so the
    # names carry a hash of all the modules' sources.
    h = hashlib.sha256()
    for mod in mods + tuple(depends):
        with open(mod.__file__, "rb") as fh:
            h.update(fh.read())
    tag = "k" + h.hexdigest()[:10]
    for mod in mods:
        for name, obj in vars(mod).items():
            if isinstance(obj, types.FunctionType) and obj.__module__ == mod.__name__:
                fn = types.FunctionType(obj.__code__, g, name, obj.__defaults__, obj.__closure__)
                fn.__qualname__ = f"{tag}.{obj.__qualname__}"
                g[name] = _njit(cache=cache, error_model="numpy")(fn)
    return g


def bind_module(mod, overrides: dict, names) -> dict:
    """Compiled copies of the functions ``names`` of ``mod`` whose globals are ``mod``'s
    with the names of ``overrides`` replaced (e.g. kernels by their compiled copies).

    This is how a model's adaptor is tied to compiled kernels without writing into
    any module's globals.  Not cached on disk: the batch engine that calls them is
    (its fingerprint covers the adaptor's source).  Without numba the copies stay plain.
    """
    import types

    g = dict(vars(mod))
    g.update(overrides)
    own = [(n, getattr(mod, n)) for n in names]
    for name, obj in own:
        fn = types.FunctionType(obj.__code__, g, name, obj.__defaults__, obj.__closure__)
        fn.__qualname__ = obj.__qualname__
        g[name] = _njit(error_model="numpy")(fn) if HAVE_NUMBA else fn
    return {name: g[name] for name, _ in own}
