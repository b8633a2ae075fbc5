"""Named layouts: the slots of a float vector declared once, by name.

A layout is a named tuple whose fields are the slot names and whose values are their
indices: ``EV = layout("EventValue", ("t_front", "t_rear"))`` gives ``EV.t_rear == 1``,
``len(EV) == 2`` and ``EV._fields`` the names in order.  Kernels index with it
(``ev[EV.t_rear]``; numba reads a module-level named tuple as constants, so the index
costs nothing), so that adding a slot is one name in one place and no index is written
by position.

This module imports nothing of the package: every layer may use it.
"""

from __future__ import annotations

from collections import namedtuple

__all__ = ["layout", "pairs"]


def layout(typename: str, names):
    """The layout of ``names`` (distinct identifiers), slot i = names[i]."""
    names = tuple(names)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"layout {typename}: duplicate slot names {dup}")
    return namedtuple(typename, names)(*range(len(names)))


def pairs(source, target) -> tuple:
    """``((source slot, target slot), ...)`` for every name the two layouts share, in
    ``source``'s order: what a loop copies from one vector into the other."""
    return tuple((i, getattr(target, n)) for i, n in enumerate(source._fields)
                 if n in target._fields)
