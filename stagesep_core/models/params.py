"""The kernel parameter vector: one layout for every model's compiled kernels.

A case is a float vector ``P`` whose slots are :data:`PARAM_NAMES`; each slot is
read from one attribute of a :class:`~stagesep_core.Vehicle` (:data:`PARAM_SOURCES`).
The one-case path, the batch engine, sweeps and Monte Carlo all build ``P``
with :func:`params_from_vehicle` / :func:`params_batch`, so a slot is defined
here once.  Units: slug, slug ft², ft, rad/s, ft/s (the core's).

To add a parameter: add its slot name and vehicle attribute at the end of
:data:`PARAM_SOURCES` (appending keeps every existing index); a kernel reads
it as ``P[NAME]`` after ``from .params import NAME``.
"""

from __future__ import annotations

import operator

import numpy as np

__all__ = ["PARAM_SOURCES", "PARAM_NAMES", "params_from_vehicle", "params_batch", "index"]

#: (slot, vehicle attribute) in slot order.
PARAM_SOURCES = (
    ("m1", "upper.mass"),
    ("m2", "lower.mass"),
    ("ixx1", "upper.ixx"),
    ("iyy1", "upper.iyy"),
    ("ixx2", "lower.ixx"),
    ("iyy2", "lower.iyy"),
    ("ixz2", "lower.ixz"),
    ("l1", "guide.l1"),
    ("spacing", "guide.shoe_spacing"),
    ("l30", "guide.l30"),
    ("travel", "guide.phase1_travel"),
    ("mu", "conditions.mu"),
    ("u1", "conditions.u1"),
    ("dx0", "conditions.dx0"),
    ("p0", "conditions.spin"),
    ("q0", "conditions.q0"),
    ("r0", "conditions.r0"),
)
PARAM_NAMES = tuple(name for name, _ in PARAM_SOURCES)
(M1, M2, IXX1, IYY1, IXX2, IYY2, IXZ2,
 L1, SPACING, L30, TRAVEL, MU, U1, DX0, P0, Q0, R0) = range(len(PARAM_NAMES))
_GETTERS = tuple(operator.attrgetter(attr) for _, attr in PARAM_SOURCES)


def index(name: str) -> int:
    """Slot of parameter ``name`` (a :data:`PARAM_NAMES` entry or a vehicle attribute)."""
    for i, (slot, attr) in enumerate(PARAM_SOURCES):
        if name in (slot, attr):
            return i
    raise KeyError(name)


def params_from_vehicle(vehicle) -> np.ndarray:
    """Parameter vector (layout :data:`PARAM_NAMES`) of a :class:`~stagesep_core.Vehicle`."""
    return np.array([get(vehicle) for get in _GETTERS], dtype=float)


def params_batch(vehicles) -> np.ndarray:
    """Parameters of many vehicles, shape ``(len(PARAM_NAMES), n_cases)``."""
    vehicles = list(vehicles)
    if not vehicles:
        return np.zeros((len(PARAM_NAMES), 0))
    return np.stack([params_from_vehicle(v) for v in vehicles], axis=1)
