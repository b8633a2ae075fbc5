"""The parameter registry: one entry per vehicle parameter, one rule set.

Every vehicle parameter appears exactly once in :data:`PARAMETERS`, with its
dotted name (``conditions.spin``), the flat name :meth:`Vehicle.replace`
accepts (``spin``), its core unit (US customary: slug, ft, s, rad), its SI
unit and factor, the allowed range, the default (Scanner, Table 1) and a
one-line meaning.  Derived from it:

* validation of :class:`~stagesep_core.inputs.vehicle.Stage`, ``GuideGeometry``,
  ``SeparationConditions`` and ``Vehicle`` (:func:`check`, :func:`check_cross`);
* the TOML reader's keys, units and SI conversion (:mod:`stagesep_core.inputs.vehicle_io`);
* Monte Carlo sample rejection, vectorised (:func:`check_arrays`);
* the CLI flags' help text (:func:`help_text`);
* the reference table of ``docs/parameters.md`` (:func:`reference_table`).

The ranges are physically plausible bounds, wide enough for any vehicle of
the kind the paper treats (Scanner and sweeps of it from 0.1x to 10x), and
narrow enough that no value inside them makes the integration overflow or run
for ever (``--q0 1e300``, ``--shoe-spacing 1e-300``, ``--u1 1e12``).
Integrator tolerances have their own rule, :func:`check_tolerances`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

__all__ = [
    "InputError",
    "Parameter",
    "PARAMETERS",
    "GROUPS",
    "get",
    "names",
    "defaults",
    "as_number",
    "check",
    "check_cross",
    "check_arrays",
    "check_tolerances",
    "help_text",
    "reference_table",
    "RTOL_RANGE",
    "ATOL_MAX",
    "SEPARATION_PARAMETERS",
    "separation_parameter",
    "check_separation",
]


def _shown(value):
    """A value as it reads in a message: numpy scalars/arrays as plain Python."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class InputError(ValueError):
    """A vehicle or condition value outside its allowed range.

    The message names the parameter, its value and what is allowed:
    ``"spin = -3.0: must be > 0 rad/s (allowed (0, 500] rad/s)"``.
    """

    def __init__(self, name: str, value, allowed: str):
        self.parameter = name
        self.value = _shown(value)
        self.allowed = allowed
        super().__init__(f"{name} = {self.value!r}: {allowed}")


# Units: SI value = core value * factor.
SLUG_KG = 14.593902937206364   # kg per slug (NIST SP 811)
FT_M = 0.3048                  # m per ft (exact, international foot)
SLUGFT2_KGM2 = SLUG_KG * FT_M ** 2
LBF_PER_FT_N_M = 4.4482216152605 / FT_M     # N/m per lb/ft (and N s/m per lb s/ft)


@dataclass(frozen=True)
class Parameter:
    """One vehicle parameter.

    Attributes
    ----------
    name : str
        Dotted name, ``group.field`` (``"conditions.spin"``): the TOML key.
    flat : str
        Name accepted by :meth:`Vehicle.replace` and used in messages of the
        guide and the conditions (``"spin"``); stages are named ``upper.mass``.
    unit, si_unit : str
        Core (US customary) and SI unit.
    si_factor : float
        SI value = core value x ``si_factor``.
    low, high : float
        Allowed range; ``low_open``/``high_open`` exclude the bound itself.
    default : float
        Scanner's value (Table 1) or the project default.
    meaning : str
        One line: what the number is physically.
    required : bool
        Must be given in a vehicle file (else the default is taken).
    nullable : bool
        May be None: not given (``izz`` then equals ``iyy``; no clearance geometry).
    """

    name: str
    flat: str
    unit: str
    si_unit: str
    si_factor: float
    low: float
    high: float
    default: float
    meaning: str
    low_open: bool = False
    high_open: bool = False
    required: bool = True
    nullable: bool = False

    @property
    def group(self) -> str:
        return self.name.split(".")[0]

    @property
    def field(self) -> str:
        return self.name.split(".")[1]

    @property
    def label(self) -> str:
        """Name in messages: ``upper.mass`` for stages, the flat name otherwise."""
        return self.name if self.group in ("upper", "lower") else self.flat

    def range_text(self, si: bool = False) -> str:
        """``"(0, 500] rad/s"``."""
        f, unit = (self.si_factor, self.si_unit) if si else (1.0, self.unit)
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        unit = "" if unit == "-" else f" {unit}"
        return f"{lo}{self.low * f:.6g}, {self.high * f:.6g}{hi}{unit}"

    def contains(self, x):
        """Elementwise: finite and inside the range (works on arrays)."""
        x = np.asarray(x, dtype=float)
        with np.errstate(invalid="ignore"):
            above = x > self.low if self.low_open else x >= self.low
            below = x < self.high if self.high_open else x <= self.high
        return np.isfinite(x) & above & below

    def violation(self, x: float, si: bool = False) -> str:
        """Which bound ``x`` breaks, and the range (for a message); ``si``: ``x`` and
        the text in SI units (a file in SI is answered in its own units)."""
        f, unit = (self.si_factor, self.si_unit) if si else (1.0, self.unit)
        unit = f" {unit}" if unit != "-" else ""
        low, high = self.low * f, self.high * f
        if not math.isfinite(x):
            said = "must be a finite number"
        elif x <= 0.0 < low or (x <= 0.0 == low and self.low_open):
            said = f"must be > 0{unit}"
        elif x < low or (x == low and self.low_open):
            said = f"must be {'>' if self.low_open else '>='} {low:.6g}{unit}"
        else:
            said = f"must be {'<' if self.high_open else '<='} {high:.6g}{unit}"
        return f"{said} (allowed {self.range_text(si)})"


#: Ceiling of a moment of inertia, slug ft^2: far above any rocket stage (a large launch
#: vehicle stage is ~1e8); it catches unit mistakes and 1e300s, and leaves room for the
#: "infinitely stiff" limit cases the tests use.
INERTIA_MAX = 1e12


def _stage(group: str, which: str, mass, ixx, iyy, ixz) -> list:
    g = group
    inertia = dict(unit="slug ft^2", si_unit="kg m^2", si_factor=SLUGFT2_KGM2)
    length = dict(unit="ft", si_unit="m", si_factor=FT_M)
    out = [
        Parameter(f"{g}.mass", f"{g}_mass", "slug", "kg", SLUG_KG, 1e-3, 1e6, mass,
                  f"mass of the {which} stage"),
        Parameter(f"{g}.ixx", f"{g}_ixx", low=1e-3, high=INERTIA_MAX, default=ixx, **inertia,
                  meaning=f"roll moment of inertia of the {which} stage about its c.g."),
        Parameter(f"{g}.iyy", f"{g}_iyy", low=1e-3, high=INERTIA_MAX, default=iyy, **inertia,
                  meaning=f"pitch moment of inertia of the {which} stage about its c.g."),
        Parameter(f"{g}.ixz", f"{g}_ixz", low=-INERTIA_MAX, high=INERTIA_MAX, default=ixz, **inertia,
                  meaning=f"product of inertia +int(xz dm) of the {which} stage (Eq. 2 "
                          "writes -I_xz)" + (" (0: Longren's assumption 2)" if g == "upper"
                                             else ""), required=False),
        # issue "design": general mass properties (the exact model; the reduced models
        # refuse them, models.params.check_reduced)
        Parameter(f"{g}.izz", f"{g}_izz", low=1e-3, high=INERTIA_MAX, default=None, **inertia,
                  meaning=f"yaw moment of inertia of the {which} stage (default: = iyy)",
                  required=False, nullable=True),
        Parameter(f"{g}.ixy", f"{g}_ixy", low=-INERTIA_MAX, high=INERTIA_MAX, default=0.0, **inertia,
                  meaning=f"product of inertia +int(xy dm) of the {which} stage",
                  required=False),
        Parameter(f"{g}.iyz", f"{g}_iyz", low=-INERTIA_MAX, high=INERTIA_MAX, default=0.0, **inertia,
                  meaning=f"product of inertia +int(yz dm) of the {which} stage",
                  required=False),
        Parameter(f"{g}.cg_offset_y", f"{g}_cg_offset_y", low=-10.0, high=10.0, default=0.0,
                  **length, meaning=f"lateral c.g. offset of the {which} stage from its "
                                    "geometric axis, body y", required=False),
        Parameter(f"{g}.cg_offset_z", f"{g}_cg_offset_z", low=-10.0, high=10.0, default=0.0,
                  **length, meaning=f"lateral c.g. offset of the {which} stage from its "
                                    "geometric axis, body z", required=False),
    ]
    if g == "upper":        # clearance geometry (all four or none; Vehicle checks)
        out += [
            Parameter("upper.aft_end", "upper_aft_end", low=0.0, high=1000.0, default=None,
                      **length, meaning="aft end (e.g. nozzle exit plane), distance behind "
                      "the upper c.g. along the geometric axis", required=False, nullable=True),
            Parameter("upper.aft_radius", "upper_aft_radius", low=0.0, high=100.0,
                      default=None, **length, meaning="radius of the aft-end circle (e.g. "
                      "the nozzle exit)", required=False, nullable=True),
        ]
    else:
        out += [
            Parameter("lower.forward_end", "lower_forward_end", low=0.0, high=1000.0,
                      default=None, **length, meaning="forward end of the lower stage's "
                      "bore, distance ahead of the lower c.g.", required=False, nullable=True),
            Parameter("lower.bore_radius", "lower_bore_radius", low=0.0, high=100.0,
                      default=None, **length, meaning="inner radius of the lower stage's "
                      "forward section around the aft end", required=False, nullable=True,
                      low_open=True),
        ]
    return out


#: The registry, in TOML order.  Defaults: Scanner, Table 1 (labels as corrected
#: in shared/paper/READING-NOTES.md); phase1_travel: DEFAULT_PHASE1_TRAVEL_FT.
PARAMETERS: tuple = tuple(
    # Table 1: m1, I_xx1 (printed "I_xz1 = 9.22"), I_yy1
    _stage("upper", "upper", 28.53, 9.22, 193.8, 0.0)
    # Table 1: m2, I_xx2 (printed "I_xxz"), I_yy2, I_xz2 (printed "l_xz2")
    + _stage("lower", "lower", 26.05, 22.73, 1344.0, 3.4)
    + [
        # Table 1: l1 = 2.966 ft; spacing l1 - l2 = 2.966 - 0.425; l30 = 9.63 ft
        # (l40 = 12.17 is l30 + spacing, rounded)
        Parameter("guide.l1", "l1", "ft", "m", FT_M, 1e-3, 1000.0, 2.966,
                  "rear shoe, distance aft of the upper-stage c.g."),
        Parameter("guide.shoe_spacing", "shoe_spacing", "ft", "m", FT_M, 1e-3, 100.0, 2.541,
                  "rear-to-front shoe spacing l1 - l2 (moves the front shoe and the rail end)"),
        Parameter("guide.l30", "l30", "ft", "m", FT_M, 1e-3, 1000.0, 9.63,
                  "rail point of the rear shoe at t = 0, forward of the lower-stage c.g."),
        Parameter("guide.phase1_travel", "phase1_travel", "ft", "m", FT_M, 0.0, 100.0, 5.3,
                  "sliding travel until the front shoes come free (not in the paper)"),
        # issue 27: compliant shoes (penalty contact with a circular dead band); without
        # shoe_stiffness the shoes are rigid and the other three keys are an input error
        Parameter("guide.shoe_stiffness", "shoe_stiffness", "lb/ft", "N/m", LBF_PER_FT_N_M,
                  0.0, 1e12, None, "contact stiffness of each guide shoe in its rail (series "
                  "stiffness of shoe, rail and structure; not given: rigid shoes)",
                  low_open=True, required=False, nullable=True),
        Parameter("guide.shoe_free_play", "shoe_free_play", "ft", "m", FT_M, 0.0, 1.0, 0.0,
                  "radius of each shoe's circular dead band (diametral clearance 2x)",
                  required=False),
        Parameter("guide.shoe_damping", "shoe_damping", "lb s/ft", "N s/m", LBF_PER_FT_N_M,
                  0.0, 1e9, 0.0, "contact damping c_d of each shoe (or shoe_damping_ratio)",
                  required=False),
        Parameter("guide.shoe_damping_ratio", "shoe_damping_ratio", "-", "-", 1.0, 0.0, 10.0,
                  0.0, "contact damping ratio: c_d = 2 ratio (k m12)^1/2 (or shoe_damping)",
                  required=False),
        # Table 1: p0 = 29.8 rad/s, dx0 (printed "Δẋ_3") = 20 ft/s, u1 = 7433 ft/s, mu = 0.1;
        # q0, r0: case 1 of Eq. (63)
        Parameter("conditions.spin", "spin", "rad/s", "rad/s", 1.0, 0.0, 500.0, 29.8,
                  "spin (roll) rate p0 of the combined vehicle at t = 0", low_open=True),
        Parameter("conditions.q0", "q0", "rad/s", "rad/s", 1.0, -10.0, 10.0, 0.0,
                  "pitch body rate at t = 0"),
        Parameter("conditions.r0", "r0", "rad/s", "rad/s", 1.0, -10.0, 10.0, 0.078,
                  "yaw body rate at t = 0"),
        Parameter("conditions.dx0", "dx0", "ft/s", "m/s", FT_M, 0.0, 1000.0, 20.0,
                  "initial separation velocity (sliding speed of the shoes on the rails; "
                  "exactly 0 allowed when springs or thrust drive the stages apart)",
                  low_open=True),
        Parameter("conditions.u1", "u1", "ft/s", "m/s", FT_M, 0.0, 1e5, 7433.0,
                  "forward speed of the upper stage (enters only the printed phase-2 equations)"),
        Parameter("conditions.mu", "mu", "-", "-", 1.0, 0.0, 2.0, 0.1,
                  "shoe/rail sliding-friction coefficient"),
    ]
)

# ----------------------------------------------------- separation system (issue 16)
#: Largest number of springs (pushers) and of points of a thrust table.
MAX_SPRINGS = 8
MAX_THRUST_POINTS = 32
_LEN = dict(unit="ft", si_unit="m", si_factor=FT_M)
_FORCE = dict(unit="lb", si_unit="N", si_factor=4.4482216152605)
#: The separation system's parameters: ``springs.<field>`` (one set per ``[[springs]]``
#: entry) and ``thrust.<field>`` (``[lower.thrust]``, ``[upper.thrust]``).  Optional as a
#: whole: a vehicle without them behaves exactly as before.  Not in :data:`PARAMETERS`
#: (whose groups are the vehicle file's single tables); same rules (:func:`check`).
SEPARATION_PARAMETERS: tuple = (
    Parameter("springs.station", "spring_station", low=-1000.0, high=1000.0, default=0.0,
              meaning="where the spring bears on the upper stage, along its axis from the "
                      "upper c.g. (negative = aft)", **_LEN),
    Parameter("springs.radius", "spring_radius", low=0.0, high=100.0, default=0.0,
              meaning="distance of the spring's line of action from the geometric axis", **_LEN),
    Parameter("springs.azimuth", "spring_azimuth", "rad", "rad", 1.0, -2.0 * math.pi,
              2.0 * math.pi, 0.0, "azimuth of the spring from the body y axis toward z "
              "(file key azimuth_deg, deg)", required=False),
    Parameter("springs.force", "spring_force", low=0.0, high=1e7, default=0.0,
              meaning="spring force at t = 0 (fully compressed)", **_FORCE),
    Parameter("springs.rate", "spring_rate", "lb/ft", "N/m", 4.4482216152605 / FT_M, 0.0, 1e9,
              0.0, "spring rate: force = force - rate * extension, never below 0",
              required=False),
    Parameter("springs.stroke", "spring_stroke", low=0.0, high=100.0, default=0.0,
              meaning="extension at which the spring stops pushing", low_open=True, **_LEN),
    Parameter("thrust.time", "thrust_time", "s", "s", 1.0, 0.0, 1000.0, 0.0,
              "table times from t = 0 (increasing; linear between points, 0 before the first "
              "and after the last)"),
    Parameter("thrust.force", "thrust_force", low=-1e7, high=1e7, default=0.0,
              meaning="thrust along the stage's +x axis at the table times (negative = net "
                      "drag)", **_FORCE),
    Parameter("thrust.offset_y", "thrust_offset_y", low=-100.0, high=100.0, default=0.0,
              meaning="line of action's offset from the geometric axis, body y", required=False,
              **_LEN),
    Parameter("thrust.offset_z", "thrust_offset_z", low=-100.0, high=100.0, default=0.0,
              meaning="line of action's offset from the geometric axis, body z", required=False,
              **_LEN),
    Parameter("thrust.misalignment_y", "thrust_misalignment_y", "rad", "rad", 1.0, -0.5, 0.5,
              0.0, "tilt of the line of action toward +y (file key misalignment_y_deg, deg)",
              required=False),
    Parameter("thrust.misalignment_z", "thrust_misalignment_z", "rad", "rad", 1.0, -0.5, 0.5,
              0.0, "tilt of the line of action toward +z (file key misalignment_z_deg, deg)",
              required=False),
    Parameter("thrust.level", "thrust_level", "-", "-", 1.0, 0.0, 100.0, 1.0,
              "factor on the table's forces (a dispersion of the thrust level)", required=False),
    Parameter("thrust.time_shift", "thrust_time_shift", "s", "s", 1.0, -100.0, 100.0, 0.0,
              "delay of the whole table (a dispersion of ignition or tail-off timing)",
              required=False),
    Parameter("thrust.station", "thrust_station", low=-1000.0, high=1000.0, default=0.0,
              meaning="where the line of action crosses the stage's axis (e.g. the nozzle "
                      "throat), along it from the stage's c.g. (negative = aft; the offsets "
                      "and misalignments are about this point)", required=False, **_LEN),
    # issue 23: how long the recontact watch may run (from t = 0) before it gives up
    Parameter("recontact.horizon", "recontact_horizon", "s", "s", 1.0, 0.0, 50.0, 30.0,
              "longest time (from t = 0) the recontact watch follows the stages in free flight "
              "(vehicle file key recontact_horizon; within the engine's 60 s time limit)",
              low_open=True, required=False),
)
_BY_SEPARATION = {p.name: p for p in SEPARATION_PARAMETERS}


def separation_parameter(name: str) -> Parameter:
    """The entry of a separation-system parameter (``springs.force``, ``thrust.level``)."""
    p = _BY_SEPARATION.get(name)
    if p is None:
        raise KeyError(f"{name!r} is not a separation-system parameter; known: "
                       f"{', '.join(_BY_SEPARATION)}")
    return p


def check_separation(name: str, value, label: str) -> float:
    """Validate one separation-system value (core units) against its entry; as a float."""
    p = separation_parameter(name)
    x = as_number(label, value)
    if not p.contains(x):
        raise InputError(label, value, p.violation(x))
    return x


_BY_NAME = {p.name: p for p in PARAMETERS}
_BY_FLAT = {p.flat: p for p in PARAMETERS}
#: Groups (TOML tables) and their fields, in order.
GROUPS = {g: tuple(p.field for p in PARAMETERS if p.group == g)
          for g in dict.fromkeys(p.group for p in PARAMETERS)}


def get(name: str) -> Parameter:
    """The entry of a dotted (``conditions.spin``) or flat (``spin``) name."""
    p = _BY_NAME.get(name) or _BY_FLAT.get(name)
    if p is None:
        raise KeyError(f"{name!r} is not a vehicle parameter; known: {', '.join(_BY_NAME)}")
    return p


def names(flat: bool = False) -> tuple:
    """All dotted (or flat) names, in registry order."""
    return tuple(p.flat if flat else p.name for p in PARAMETERS)


def defaults() -> dict:
    """``{dotted name: default}`` (Scanner case 1)."""
    return {p.name: p.default for p in PARAMETERS}


def as_number(label: str, value) -> float:
    """``value`` as a float: real numbers and numpy scalars; not booleans or strings."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(label, value, "must be a number, not a boolean")
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if not isinstance(value, numbers.Real):
        raise InputError(label, value, "must be a real number")
    return float(value)


def check(name: str, value, label: str | None = None) -> float:
    """Validate one value of parameter ``name`` (core units); return it as a float.

    Raises :class:`InputError` naming ``label`` (default: the parameter's
    label), the value, the broken bound and the allowed range.
    """
    p = get(name)
    label = label or p.label
    if value is None and p.nullable:
        return None
    x = as_number(label, value)
    if not bool(p.contains(x)):
        raise InputError(label, value, p.violation(x))
    return x


# ---------------------------------------------------------------- cross rules
def _tensor(c, g):
    """Inertia tensors of stage ``g`` from columns ``c`` (arrays or scalars), Eq. (2)
    convention (-products off the diagonal); I_zz = I_yy where not given (NaN/None)."""
    ixx, iyy = np.asarray(c[f"{g}.ixx"], float), np.asarray(c[f"{g}.iyy"], float)
    izz = c.get(f"{g}.izz")
    izz = iyy if izz is None else np.where(np.isnan(np.asarray(izz, float)), iyy, izz)
    prod = [np.asarray(c.get(f"{g}.{k}", 0.0), float) + 0.0 * ixx for k in ("ixy", "ixz", "iyz")]
    t = np.empty(np.shape(ixx) + (3, 3))
    t[..., 0, 0], t[..., 1, 1], t[..., 2, 2] = ixx, iyy, izz
    t[..., 0, 1] = t[..., 1, 0] = -prod[0]
    t[..., 0, 2] = t[..., 2, 0] = -prod[1]
    t[..., 1, 2] = t[..., 2, 1] = -prod[2]
    return np.where(np.isfinite(t), t, 1.0)


def _stage_rules(g: str) -> list:
    """Rules of one stage's inertia tensor: a real mass distribution has moments that
    satisfy the triangle inequality (I_xx = int(y^2 + z^2) dm <= I_yy + I_zz, in any
    axes) and a positive-definite tensor."""
    ixx, iyy = f"{g}.ixx", f"{g}.iyy"

    def triangle(c):
        t = _tensor(c, g)
        d = np.stack([t[..., 0, 0], t[..., 1, 1], t[..., 2, 2]], axis=-1)
        return np.all(d <= d.sum(axis=-1, keepdims=True) - d, axis=-1)

    def izz_given(c):
        izz = c.get(f"{g}.izz")
        return np.zeros(np.shape(c[ixx]), bool) if izz is None else ~np.isnan(
            np.asarray(izz, float))

    def triangle_text(c):
        # name the inequality that breaks, with the numbers (the largest moment's)
        t = _tensor(c, g)
        d = [float(t[i, i]) for i in range(3)]
        names = ["ixx", "iyy", "izz" if bool(izz_given(c)) else "iyy"]
        i = int(np.argmax(d))
        o = [j for j in range(3) if j != i]
        rhs = (f"{names[o[0]]} + {names[o[1]]}" if names[o[0]] != names[o[1]]
               else f"2*{names[o[0]]} (izz not given: = iyy)")
        return (f"breaks the triangle inequality of the moments: {names[i]} <= {rhs} "
                f"({d[i]:g} slug ft^2 > {d[o[0]] + d[o[1]]:g} slug ft^2)")

    def definite(c):
        return np.linalg.eigvalsh(_tensor(c, g))[..., 0] > 0.0

    def blamed_product(c):
        # the product largest against its two moments (|ixy|/sqrt(ixx*iyy), ...): the
        # one a non-definite tensor is blamed on
        t = _tensor(c, g)
        d = np.abs(np.stack([t[..., 0, 1] / np.sqrt(np.abs(t[..., 0, 0] * t[..., 1, 1])),
                             t[..., 0, 2] / np.sqrt(np.abs(t[..., 0, 0] * t[..., 2, 2])),
                             t[..., 1, 2] / np.sqrt(np.abs(t[..., 1, 1] * t[..., 2, 2]))], axis=-1))
        return np.argmax(np.where(np.isfinite(d), d, 0.0), axis=-1)

    def definite_for(k):
        return lambda c: definite(c) | (blamed_product(c) != k)

    def triangle_principal(c):
        lam = np.linalg.eigvalsh(_tensor(c, g))
        return lam[..., 2] <= lam[..., 0] + lam[..., 1]

    pairs = {"ixy": "ixx*iyy", "ixz": "ixx*izz", "iyz": "iyy*izz"}
    return [
        # izz given: it is the key blamed; otherwise (izz = iyy) only ixx can break it
        (ixx, (ixx, iyy), lambda c: triangle(c) | izz_given(c), triangle_text),
        (f"{g}.izz", (ixx, iyy), lambda c: triangle(c) | ~izz_given(c), triangle_text),
    ] + [
        (f"{g}.{k}", (ixx, iyy), definite_for(j),
         lambda c, k=k: "must keep the inertia tensor positive-definite (with the other "
                        f"products 0: |{k}| < sqrt({pairs[k]}))")
        for j, k in enumerate(pairs)
    ] + [
        (f"{g}.{k}", (ixx, iyy), lambda c, j=j: triangle_principal(c) | (blamed_product(c) != j),
         lambda c: "gives principal moments that violate the triangle inequality")
        for j, k in enumerate(pairs)
    ]


def _shoe_rules():
    """Issue 27: free play and damping belong to compliant shoes (shoe_stiffness given);
    one of shoe_damping and shoe_damping_ratio."""
    def stiff(c):
        return np.isfinite(np.asarray(c.get("guide.shoe_stiffness", np.nan), dtype=float))

    rules = [(f"guide.{f}", (f"guide.{f}",),
              lambda c, f=f: (np.asarray(c[f"guide.{f}"]) == 0.0) | stiff(c),
              lambda c: "needs guide.shoe_stiffness (free play and damping belong to "
                        "compliant shoes; rigid shoes have neither)")
             for f in ("shoe_free_play", "shoe_damping", "shoe_damping_ratio")]
    both = ("guide.shoe_damping", "guide.shoe_damping_ratio")
    return rules + [("guide.shoe_damping_ratio", both,
                     lambda c: (np.asarray(c[both[0]]) == 0.0) | (np.asarray(c[both[1]]) == 0.0),
                     lambda c: "give shoe_damping or shoe_damping_ratio, not both")]


#: Rules between parameters: (reported name, names used, ok(cols), message(cols)).
CROSS_RULES = _stage_rules("upper") + _stage_rules("lower") + _shoe_rules()


def check_cross(values: dict, groups=("upper", "lower"), label_prefix: dict | None = None) -> None:
    """Apply the cross rules whose parameters all lie in ``values`` (dotted names, scalars).

    ``label_prefix`` renames a group in messages (a Stage named ``"x"``).
    """
    for reported, used, ok, message in CROSS_RULES:
        if reported.split(".")[0] not in groups or not all(u in values for u in used):
            continue
        if not bool(ok(values)):
            g, f = reported.split(".")
            label = f"{(label_prefix or {}).get(g, g)}.{f}"
            raise InputError(label, values.get(reported, 0.0), message(values))


def check_arrays(columns: dict) -> tuple:
    """Vectorised validation of many samples (Monte Carlo rejection).

    Parameters
    ----------
    columns : dict
        ``{dotted name: 1-D array}`` in core units (any subset of the registry).

    Returns
    -------
    (ok, reasons) : (ndarray of bool, ndarray of object)
        ``ok[i]``: sample i passes every range and every cross rule whose
        parameters are all given; ``reasons[i]``: ``""`` or the first rule it
        breaks, as :class:`InputError` would word it.
    """
    cols = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
    n = len(next(iter(cols.values()))) if cols else 0
    ok = np.ones(n, bool)
    reasons = np.full(n, "", dtype=object)

    def flag(bad, text_of):
        new = bad & ok
        for i in np.flatnonzero(new):
            reasons[i] = text_of(i)
        ok[new] = False

    for name, x in cols.items():
        p = get(name)
        bad = ~p.contains(x)
        if p.nullable:
            bad &= ~np.isnan(x)                                   # NaN: "not given"
        flag(bad, lambda i, p=p, x=x: f"{p.name} = {x[i]:.6g}: {p.violation(x[i])}")
    for reported, used, rule, message in CROSS_RULES:
        if not all(u in cols for u in used):
            continue
        with np.errstate(invalid="ignore"):
            good = rule(cols)
        flag(~good, lambda i, r=reported, m=message: (
            f"{r} = {cols[r][i] if r in cols else 0.0:.6g}: "
            f"{m({k: float(v[i]) for k, v in cols.items()})}"))
    return ok, reasons


# ---------------------------------------------------------------- tolerances
#: Allowed relative tolerance of the integrators.  Below ~1e-14 (100 machine
#: epsilons) double precision cannot meet it; above 1e-3 the headline numbers
#: are not worth reporting (``--rtol 10`` once gave 1e39 deg/s beside "ok").
RTOL_RANGE = (1e-14, 1e-3)
#: Largest absolute tolerance: the states include rates of ~0.05 rad/s.
ATOL_MAX = 1e-3


def check_tolerances(rtol, atol, names=("rtol", "atol")) -> tuple:
    """Validate integrator tolerances; return ``(rtol, atol)`` as floats.

    ``rtol`` in [1e-14, 1e-3], ``atol`` in (0, 1e-3], both finite; booleans
    and strings are refused.  ``None`` passes through unchanged (the caller's
    default).  Raises :class:`InputError` naming ``names[0]``/``names[1]``.
    """
    out = []
    for label, value, lo, lo_open in ((names[0], rtol, RTOL_RANGE[0], False),
                                      (names[1], atol, 0.0, True)):
        if value is None:
            out.append(None)
            continue
        x = as_number(label, value)
        hi = RTOL_RANGE[1] if label == names[0] else ATOL_MAX
        above = x > lo if lo_open else x >= lo
        if not (math.isfinite(x) and above and x <= hi):
            rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
            raise InputError(label, value, f"must be a finite number in {rng}")
        out.append(x)
    return tuple(out)


# ---------------------------------------------------------------- documentation
def help_text(name: str) -> str:
    """CLI help of a parameter: meaning, unit and range."""
    p = get(name)
    unit = "" if p.unit == "-" else f", {p.unit}"
    dflt = "not given" if p.default is None else f"{p.default:g}"
    return f"{p.meaning}{unit}; allowed {p.range_text()} (Scanner {dflt})"


def reference_table() -> str:
    """The Markdown reference table of every parameter (``docs/parameters.md``)."""
    head = ("| key | `replace()` name | US unit | SI unit | default (US) | allowed range (US) "
            "| allowed range (SI) | meaning |\n|---|---|---|---|---|---|---|---|")
    rows = [f"| `{p.name}` | `{p.flat}` | {p.unit} | {p.si_unit} | "
            f"{'--' if p.default is None else format(p.default, 'g')} | "
            f"{p.range_text()} | {p.range_text(si=True)} | "
            f"{p.meaning}{'' if p.required else ' (optional)'} |" for p in PARAMETERS]
    return "\n".join([head, *rows])
