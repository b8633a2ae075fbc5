"""The kernel parameter vector: one layout for every model's compiled kernels.

A case is a float vector ``P`` whose slots are :data:`PARAM_NAMES`; each slot is
read from one attribute of a :class:`~stagesep_core.Vehicle` (:data:`PARAM_SOURCES`).
The one-case path, the batch engine, sweeps and Monte Carlo all build ``P``
with :func:`params_from_vehicle` / :func:`params_batch`, so a slot is defined
here once.  Units: slug, slug ft², ft, rad/s, ft/s (the core's).

To add a parameter: add its slot name and vehicle attribute at the end of
:data:`PARAM_SOURCES` (appending keeps every existing index); a kernel reads
it as ``P[PRM.name]`` (:data:`PRM`, the layout every index derives from).
"""

from __future__ import annotations

import math
import operator

import numpy as np

from ..inputs.layout import layout
from ..inputs.parameters import InputError

__all__ = ["PARAM_SOURCES", "PARAM_NAMES", "PRM", "SPRING", "THRUST", "params_from_vehicle",
           "params_batch", "index", "check_reduced", "check_rigid_shoes"]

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
    # general mass properties (the exact model; the reduced models refuse non-zero values)
    ("ey1", "upper.cg_offset_y"),      # upper c.g. from its geometric axis, upper axes, ft
    ("ez1", "upper.cg_offset_z"),
    ("ey2", "lower.cg_offset_y"),      # lower c.g. from its geometric axis, lower axes, ft
    ("ez2", "lower.cg_offset_z"),
    ("izz1", "upper.yaw_inertia"),     # I_zz1 (= I_yy1 unless given)
    ("ixy1", "upper.ixy"),             # products +∫xy dm etc. (Eq. 2 writes −I_xy)
    ("ixz1", "upper.ixz"),
    ("iyz1", "upper.iyz"),
    ("izz2", "lower.yaw_inertia"),
    ("ixy2", "lower.ixy"),
    ("iyz2", "lower.iyz"),
    # clearance geometry (NaN = not given)
    ("aft_end", "upper.aft_end"),      # aft-end centre, ft behind the upper c.g. on its axis
    ("aft_radius", "upper.aft_radius"),
    ("forward_end", "lower.forward_end"),  # forward end, ft ahead of the lower c.g. on its axis
    ("bore_radius", "lower.bore_radius"),
)
# separation system (issue 16), appended: "separation.<slot>" is read by _separation_slot.
#: Fields of one spring's slots, in order (azimuth in rad).
SPRING_FIELDS = ("station", "radius", "azimuth", "force", "rate", "stroke")
#: Scalar fields of a thrust table's slots, before its time and force points.
THRUST_FIELDS = ("n", "level", "time_shift", "offset_y", "offset_z", "misalignment_y",
                 "misalignment_z", "station")
_MAX_SPRINGS, _MAX_POINTS = 8, 32          # = parameters.MAX_SPRINGS, MAX_THRUST_POINTS
PARAM_SOURCES = PARAM_SOURCES + (
    ("sep_on", "separation.sep_on"),           # 1: springs or thrust given, else 0
    ("n_springs", "separation.n_springs"),
) + tuple((f"spring{k}_{f}", f"separation.spring{k}_{f}")
          for k in range(_MAX_SPRINGS) for f in SPRING_FIELDS) + tuple(
    (f"{g}_thrust_{f}", f"separation.{g}_thrust_{f}")
    for g in ("lower", "upper")
    for f in THRUST_FIELDS + tuple(f"t{j}" for j in range(_MAX_POINTS))
    + tuple(f"f{j}" for j in range(_MAX_POINTS))) + (
    ("watch_horizon", "separation.watch_horizon"),   # issue 23: the recontact watch's end, s
    # compliant guide shoes (issue 27): NaN stiffness = rigid shoes
    ("shoe_stiffness", "guide.shoe_stiffness"),
    ("shoe_free_play", "guide.shoe_free_play"),
    ("shoe_damping", "guide.shoe_damping"),
    ("shoe_damping_ratio", "guide.shoe_damping_ratio"),
)
PARAM_NAMES = tuple(name for name, _ in PARAM_SOURCES)
#: The vector's layout: ``PRM.<slot>`` is the index of slot ``<slot>`` (every index below
#: derives from it, by name).
PRM = layout("Param", PARAM_NAMES)
#: The layouts of one spring's and one thrust table's fields (offsets from its first slot).
SPRING = layout("SpringField", SPRING_FIELDS)
THRUST = layout("ThrustField", THRUST_FIELDS)
# the kernels' names of the scalar slots
M1, M2, IXX1, IYY1, IXX2, IYY2, IXZ2 = PRM.m1, PRM.m2, PRM.ixx1, PRM.iyy1, PRM.ixx2, PRM.iyy2, PRM.ixz2
L1, SPACING, L30, TRAVEL = PRM.l1, PRM.spacing, PRM.l30, PRM.travel
MU, U1, DX0, P0, Q0, R0 = PRM.mu, PRM.u1, PRM.dx0, PRM.p0, PRM.q0, PRM.r0
EY1, EZ1, EY2, EZ2 = PRM.ey1, PRM.ez1, PRM.ey2, PRM.ez2
IZZ1, IXY1, IXZ1, IYZ1 = PRM.izz1, PRM.ixy1, PRM.ixz1, PRM.iyz1
IZZ2, IXY2, IYZ2 = PRM.izz2, PRM.ixy2, PRM.iyz2
AFT_END, AFT_RADIUS, FORWARD_END, BORE_RADIUS = (PRM.aft_end, PRM.aft_radius, PRM.forward_end,
                                                 PRM.bore_radius)
SEP_ON, N_SPRINGS, HORIZON = PRM.sep_on, PRM.n_springs, PRM.watch_horizon
#: First slot of spring k: SPRING0 + SPRING_STRIDE * k + SPRING.<field>.
SPRING0, SPRING_STRIDE = PRM.spring0_station, len(SPRING_FIELDS)
#: First slot of a thrust table (+ THRUST.<field>); its times start at + THRUST_T, forces at
#: + THRUST_F.
THRUST_STRIDE = len(THRUST_FIELDS) + 2 * _MAX_POINTS
LOWER_THRUST0, UPPER_THRUST0 = PRM.lower_thrust_n, PRM.upper_thrust_n
THRUST_T, THRUST_F = PRM.lower_thrust_t0 - LOWER_THRUST0, PRM.lower_thrust_f0 - LOWER_THRUST0
SHOE_K, SHOE_DELTA, SHOE_CD, SHOE_ZETA = (PRM.shoe_stiffness, PRM.shoe_free_play, PRM.shoe_damping,
                                          PRM.shoe_damping_ratio)
assert SPRING0 + SPRING_STRIDE * _MAX_SPRINGS == LOWER_THRUST0
assert LOWER_THRUST0 + THRUST_STRIDE == UPPER_THRUST0
assert UPPER_THRUST0 + THRUST_STRIDE == HORIZON


def _separation_slot(vehicle, slot: str) -> float:
    """Value of a separation-system slot (0 where nothing is given)."""
    sep = vehicle.separation
    if sep is None:
        return 0.0
    if slot == "sep_on":
        return 1.0
    if slot == "n_springs":
        return float(len(sep.springs))
    if slot == "watch_horizon":
        return float(sep.watch_horizon)
    if slot.startswith("spring"):
        k, f = slot[6:].split("_", 1)
        return float(getattr(sep.springs[int(k)], f)) if int(k) < len(sep.springs) else 0.0
    g, f = slot.split("_thrust_")
    table = getattr(sep, f"{g}_thrust")
    if table is None:
        return 0.0
    if f == "n":
        return float(len(table.time))
    if f[0] in "tf" and f[1:].isdigit():
        pts = table.time if f[0] == "t" else table.force
        return float(pts[int(f[1:])]) if int(f[1:]) < len(pts) else 0.0
    return float(getattr(table, f))


def _getter(attr: str):
    if attr.startswith("separation."):
        slot = attr.split(".", 1)[1]
        return lambda v: _separation_slot(v, slot)
    return operator.attrgetter(attr)


_GETTERS = tuple(_getter(attr) for _, attr in PARAM_SOURCES)


def index(name: str) -> int:
    """Slot of parameter ``name`` (a :data:`PARAM_NAMES` entry or a vehicle attribute)."""
    for i, (slot, attr) in enumerate(PARAM_SOURCES):
        if name in (slot, attr):
            return i
    raise KeyError(name)


def params_from_vehicle(vehicle) -> np.ndarray:
    """Parameter vector (layout :data:`PARAM_NAMES`) of a :class:`~stagesep_core.Vehicle`.

    An optional value that is not given (``None``: the clearance geometry) becomes NaN.
    """
    return np.array([_value(get(vehicle)) for get in _GETTERS], dtype=float)


def _value(x):
    return math.nan if x is None else x


def params_batch(vehicles) -> np.ndarray:
    """Parameters of many vehicles, shape ``(len(PARAM_NAMES), n_cases)``."""
    vehicles = list(vehicles)
    if not vehicles:
        return np.zeros((len(PARAM_NAMES), 0))
    return np.stack([params_from_vehicle(v) for v in vehicles], axis=1)


#: Slots the reduced models (``longren``, ``corrected``) cannot represent: they
#: must be 0 (c.g. offsets, products other than I_xz2) ...
_REDUCED_ZERO = ("ey1", "ez1", "ey2", "ez2", "ixy1", "ixz1", "iyz1", "ixy2", "iyz2")
#: ... or equal to another slot (axisymmetric stages, Longren's assumption 1).
_REDUCED_EQUAL = (("izz1", "iyy1"), ("izz2", "iyy2"))


def check_reduced(P, model: str) -> None:
    """Raise InputError if parameters ``P`` (one vector or (n_params, n_cases)) use mass
    properties a reduced model cannot represent (Longren's assumptions 1-2: axisymmetric
    stages on their geometric axes, the only product of inertia I_xz2)."""
    P = np.asarray(P, dtype=float)
    P = P[:, None] if P.ndim == 1 else P
    why = (f"must be 0 for model {model!r} (Longren's reduced equations have axisymmetric "
           "stages on their axes, the only product of inertia lower.ixz); use model='exact'")
    check_rigid_shoes(P, f"model {model!r} (Longren's shoes are rigid constraints); use "
                         "model='exact' on the one-case path")
    on = np.flatnonzero(P[index("sep_on")] != 0.0) if P.shape[0] > SEP_ON else np.array([], int)
    if on.size:                                       # issue 16: separation forces
        raise InputError("springs / lower.thrust / upper.thrust", "given",
                         f"the separation system (keys [[springs]], [lower.thrust], "
                         f"[upper.thrust]) is modelled only by model='exact', not {model!r} "
                         "(Longren's reduced equations have no separation forces)")
    for slot in _REDUCED_ZERO:
        bad = np.flatnonzero(P[index(slot)] != 0.0)
        if bad.size:
            raise InputError(PARAM_SOURCES[index(slot)][1], float(P[index(slot), bad[0]]), why)
    for slot, other in _REDUCED_EQUAL:
        bad = np.flatnonzero(P[index(slot)] != P[index(other)])
        if bad.size:
            raise InputError(PARAM_SOURCES[index(slot)][1].replace("yaw_inertia", "izz"),
                             float(P[index(slot), bad[0]]),
                             f"must equal {PARAM_SOURCES[index(other)][1]} = "
                             f"{float(P[index(other), bad[0]]):g} for model {model!r} "
                             "(axisymmetric stages, Longren's assumption 1); use model='exact'")


def check_rigid_shoes(P, who: str = "the batch engine (compliant shoes run on the one-case "
                      "path: simulate(), or a sweep/Monte Carlo with one_case)") -> None:
    """Raise InputError if parameters ``P`` (one vector or (n_params, n_cases)) give
    compliant shoes (issue 27: ``guide.shoe_stiffness``), which ``who`` does not model."""
    P = np.asarray(P, dtype=float)
    P = P[:, None] if P.ndim == 1 else P
    if P.shape[0] <= SHOE_K:
        return
    given = np.flatnonzero(np.isfinite(P[SHOE_K]))
    if given.size:
        raise InputError("guide.shoe_stiffness", float(P[SHOE_K, given[0]]),
                         f"compliant shoes are not modelled by {who}")
