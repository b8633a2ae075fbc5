"""Vehicle, guide geometry and separation conditions; the Scanner preset.

The core works in one consistent unit system, US customary as in the paper:
slug, ft, s, lb, rad.  Conversions from SI live in :mod:`stagesep_core.inputs.vehicle_io`.

Conventions (Longren's Fig. 1, reconstructed in ``docs/models.md``):

* body axes x forward (roll), y pitch, z yaw; subscript 1 = upper stage,
  2 = lower stage;
* ``l1``: rear shoe, aft of the upper-stage c.g. (fixed); the front shoe sits at
  ``l2 = l1 - shoe_spacing`` aft of the c.g. (negative = ahead of it);
* ``l30``: rail point of the rear shoe, forward of the lower-stage c.g., at t = 0;
  the front shoe's rail point is ``l40 = l30 + shoe_spacing``;
* the rails end at ``l40 + phase1_travel``: the front shoes come free after a
  travel ``phase1_travel``, the rear ones after ``phase1_travel + shoe_spacing``;
* ``I_xz`` is ``+∫xz dm`` (the inertia matrix carries ``-I_xz``), Eq. (2).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from . import parameters as _reg
from .parameters import InputError
from .textsafe import terminal_text

__all__ = [
    "InputError",
    "Stage",
    "GuideGeometry",
    "SeparationConditions",
    "Spring",
    "ThrustTable",
    "SeparationSystem",
    "Vehicle",
    "scanner",
    "eq63_rates",
    "SCANNER_CASES",
    "DEFAULT_PHASE1_TRAVEL_FT",
]


def _finite(name: str, value) -> float:
    """A finite real number (booleans and strings refused)."""
    x = _reg.as_number(name, value)
    if not math.isfinite(x):
        raise InputError(name, value, "must be a finite number")
    return x


#: Inertia-tensor fields of a stage (the registry's cross rules use them).
_TENSOR = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
#: Clearance fields that belong to the *other* stage's group.
_CLEARANCE = {"upper": ("forward_end", "bore_radius"), "lower": ("aft_end", "aft_radius")}


def _checked(obj, group: str, label_group: str | None = None) -> None:
    """Validate and store (as floats) the registry fields of ``obj``'s dataclass."""
    for f in _reg.GROUPS[group]:
        p = _reg.get(f"{group}.{f}")
        label = f"{label_group}.{f}" if label_group else p.label
        object.__setattr__(obj, f, _reg.check(p.name, getattr(obj, f), label))


@dataclass(frozen=True)
class Stage:
    """One rigid stage.

    Longren's reduced models take the stage axisymmetric on its geometric axis
    (I_yy = I_zz, assumption 1) with the only product of inertia I_xz of the lower
    stage (assumption 2); the ``exact`` model takes the general fields below.

    Parameters
    ----------
    mass : float
        Mass, slug.
    ixx : float
        Roll moment of inertia about the stage c.g., slug ft².
    iyy : float
        Pitch moment of inertia about the stage c.g., slug ft².
    ixz : float
        Product of inertia ``+∫xz dm``, slug ft² (the tensor carries ``−I_xz``, Eq. 2).
    izz : float or None
        Yaw moment of inertia, slug ft² (None: equal to ``iyy``).
    ixy, iyz : float
        Products of inertia ``+∫xy dm``, ``+∫yz dm``, slug ft².
    cg_offset_y, cg_offset_z : float
        The c.g. lies at (0, cg_offset_y, cg_offset_z) from the stage's geometric axis
        (on which the shoes or the rails are), in the stage's body axes, ft.
    aft_end, aft_radius : float or None
        Upper stage: centre of its aft-end circle (e.g. the nozzle exit), ft behind the
        c.g. along the geometric axis, and the circle's radius, ft (clearance geometry).
    forward_end, bore_radius : float or None
        Lower stage: its forward end, ft ahead of the c.g. along the geometric axis, and
        the inner radius of its forward section around the geometric axis, ft.
    """

    mass: float
    ixx: float
    iyy: float
    ixz: float = 0.0
    name: str = field(default="stage", compare=False)
    izz: float | None = None
    ixy: float = 0.0
    iyz: float = 0.0
    cg_offset_y: float = 0.0
    cg_offset_z: float = 0.0
    aft_end: float | None = None
    aft_radius: float | None = None
    forward_end: float | None = None
    bore_radius: float | None = None

    def __post_init__(self):
        # Ranges and the inertia-tensor rules (triangle inequality of the moments,
        # positive definite) come from the registry; a stage named "upper" has the
        # aft-end geometry fields, any other the lower stage's (bore).
        if not isinstance(self.name, str):
            raise InputError("Stage.name", self.name, "must be a string")
        group = "upper" if self.name == "upper" else "lower"
        _checked(self, group, label_group=self.name)
        for f in _CLEARANCE[group]:          # the other stage's geometry: refused by Vehicle
            if getattr(self, f) is not None:
                object.__setattr__(self, f, _finite(f"{self.name}.{f}", getattr(self, f)))
        _reg.check_cross({f"{group}.{f}": getattr(self, f) for f in _TENSOR},
                         groups=(group,), label_prefix={group: self.name})

    @property
    def yaw_inertia(self) -> float:
        """I_zz, slug ft²: ``izz`` if given, else ``iyy`` (axisymmetric)."""
        return self.iyy if self.izz is None else self.izz

    def inertia_tensor(self):
        """The inertia tensor about the c.g. in body axes, Eq. (2) convention (−products
        off the diagonal), slug ft², as a 3 × 3 numpy array."""
        import numpy as np

        return np.array([[self.ixx, -self.ixy, -self.ixz],
                         [-self.ixy, self.iyy, -self.iyz],
                         [-self.ixz, -self.iyz, self.yaw_inertia]])

    def principal_moments(self) -> tuple[float, float, float]:
        """Principal moments of the inertia tensor, ascending, slug ft²."""
        import numpy as np

        return tuple(float(x) for x in np.linalg.eigvalsh(self.inertia_tensor()))


@dataclass(frozen=True)
class GuideGeometry:
    """Guide shoes and rails.

    Parameters
    ----------
    l1 : float
        Rear shoe, distance aft of the upper-stage c.g., ft (> 0).
    shoe_spacing : float
        Rear-to-front shoe distance ``l1 - l2``, ft (> 0).
    l30 : float
        Rail point of the rear shoe at t = 0, forward of the lower-stage c.g., ft (> 0).
    phase1_travel : float
        Sliding travel until the front shoes come free, ft (>= 0).  The paper
        does not give it; see :data:`DEFAULT_PHASE1_TRAVEL_FT`.
    shoe_stiffness : float or None
        Contact stiffness of each shoe, lb/ft (None: rigid shoes; issue 27, docs/shoes.md).
    shoe_free_play : float
        Radius δ of each shoe's circular dead band, ft (needs ``shoe_stiffness``).
    shoe_damping, shoe_damping_ratio : float
        Contact damping c_d, lb s/ft, or its ratio ζ (c_d = 2ζ√(k m12)); at most one.
    """

    l1: float
    shoe_spacing: float
    l30: float
    phase1_travel: float
    # issue 27: compliant shoes (None: rigid, as the paper)
    shoe_stiffness: float | None = None
    shoe_free_play: float = 0.0
    shoe_damping: float = 0.0
    shoe_damping_ratio: float = 0.0

    def __post_init__(self):
        _checked(self, "guide")
        values = {f"guide.{f}": getattr(self, f) for f in _reg.GROUPS["guide"]}
        values["guide.shoe_stiffness"] = (math.nan if self.shoe_stiffness is None
                                          else self.shoe_stiffness)
        _reg.check_cross(values, groups=("guide",))      # issue 27: the shoes' keys

    @property
    def compliant(self) -> bool:
        """Whether the shoes are compliant (issue 27): ``shoe_stiffness`` is given."""
        return self.shoe_stiffness is not None

    @property
    def l2(self) -> float:
        """Front shoe, distance aft of the upper-stage c.g., ft (negative = ahead)."""
        return self.l1 - self.shoe_spacing

    @property
    def l40(self) -> float:
        """Rail point of the front shoe at t = 0, forward of the lower-stage c.g., ft."""
        return self.l30 + self.shoe_spacing

    @property
    def rail_end(self) -> float:
        """Forward end of the rails, measured from the lower-stage c.g., ft."""
        return self.l40 + self.phase1_travel

    @property
    def front_release_travel(self) -> float:
        """Sliding travel at which the front shoes come free, ft."""
        return self.phase1_travel

    @property
    def rear_release_travel(self) -> float:
        """Sliding travel at which the rear shoes come free, ft."""
        return self.phase1_travel + self.shoe_spacing


@dataclass(frozen=True)
class SeparationConditions:
    """State of the vehicle when staging begins (t = 0).

    Parameters
    ----------
    spin : float
        Roll rate p0 of the combined vehicle, rad/s (> 0).
    q0, r0 : float
        Pitch and yaw body rates at t = 0, rad/s.
    dx0 : float
        Initial separation velocity Δẋ0, ft/s (> 0).
    u1 : float
        Forward speed of the upper stage, ft/s (>= 0).  With no aerodynamics it
        cannot matter to the relative motion; it enters the paper's phase-2
        equations and is kept so that this can be shown.
    mu : float
        Shoe/rail sliding-friction coefficient (>= 0).
    """

    spin: float
    q0: float
    r0: float
    dx0: float
    u1: float
    mu: float

    def __post_init__(self):
        # dx0 = 0 exactly: release from rest, allowed when a separation system drives the
        # stages apart (Vehicle checks that); any other value by the registry's range
        from_rest = not isinstance(self.dx0, (bool, np.bool_)) and isinstance(
            self.dx0, (int, float, np.floating, np.integer)) and self.dx0 == 0
        if from_rest:
            object.__setattr__(self, "dx0", 1.0)
        _checked(self, "conditions")
        if from_rest:
            object.__setattr__(self, "dx0", 0.0)


# ------------------------------------------------ separation system (issue 16)
def _sep(obj, group: str, fields, label: str) -> None:
    for f in fields:
        object.__setattr__(obj, f, _reg.check_separation(f"{group}.{f}", getattr(obj, f),
                                                         f"{label}.{f}"))


@dataclass(frozen=True)
class Spring:
    """A spring (pusher) between the stages (docs/models.md, "Separation forces").

    It pushes along the lower stage's x axis through the point P fixed in the upper
    stage at (station, radius cos azimuth, radius sin azimuth) from the upper c.g.'s
    station on the geometric axis (upper body axes): +F x̂2 on the upper stage at P,
    −F x̂2 on the lower stage at the same point.  F = max(0, force − rate · e) while
    the extension e (P's travel along x̂2 relative to the lower stage) is below
    ``stroke``, 0 beyond.

    Parameters
    ----------
    station : float
        Along the upper axis from the upper c.g., ft (negative = aft).
    radius : float
        From the geometric axis, ft.
    azimuth : float
        From the body y axis toward z, rad.
    force : float
        Force at t = 0 (fully compressed), lb.
    rate : float
        Spring rate, lb/ft.
    stroke : float
        Extension at which it stops pushing, ft (> 0).
    """

    station: float
    radius: float
    force: float
    stroke: float
    azimuth: float = 0.0
    rate: float = 0.0
    label: str = field(default="springs", compare=False)

    def __post_init__(self):
        _sep(self, "springs", ("station", "radius", "azimuth", "force", "rate", "stroke"),
             self.label)

    def work(self) -> float:
        """Work of a full stroke, ft lb: ∫ max(0, force − rate e) de over [0, stroke]."""
        e = self.stroke if self.rate == 0.0 else min(self.stroke, self.force / self.rate)
        return self.force * e - 0.5 * self.rate * e * e


@dataclass(frozen=True)
class ThrustTable:
    """Thrust (or net drag) of one stage against time, on that stage only.

    Parameters
    ----------
    time : tuple of float
        Increasing times from t = 0, s (2 to 32 points; linear between them, 0 before the
        first time and after the last).
    force : tuple of float
        Force along the stage's +x axis at ``time``, lb (negative = net drag).
    offset_y, offset_z : float
        Line of action's offset from the geometric axis, body axes, ft.
    misalignment_y, misalignment_z : float
        Tilt of the line of action toward +y / +z, rad.
    level : float
        Factor on the forces (dispersion of the level; 1 as given).
    time_shift : float
        Delay of the whole table, s (dispersion of ignition or tail-off timing): no force
        before its first time (plus the shift).
    station : float
        Where the line of action crosses the stage's axis (e.g. the nozzle throat), ft along
        it from the stage's c.g. (negative = aft; measured like the springs' stations); the
        offsets and misalignments are about this point.  0: the c.g. station.
    """

    time: tuple
    force: tuple
    offset_y: float = 0.0
    offset_z: float = 0.0
    misalignment_y: float = 0.0
    misalignment_z: float = 0.0
    level: float = 1.0
    time_shift: float = 0.0
    station: float = 0.0
    label: str = field(default="thrust", compare=False)

    def __post_init__(self):
        lab = self.label
        for f in ("time", "force"):
            v = getattr(self, f)
            if isinstance(v, (str, bytes)) or not hasattr(v, "__len__"):
                raise InputError(f"{lab}.{f}", v, "must be a list of numbers")
            object.__setattr__(self, f, tuple(_reg.check_separation(f"thrust.{f}", x, f"{lab}.{f}")
                                              for x in v))
        n = len(self.time)
        if not 2 <= n <= _reg.MAX_THRUST_POINTS:
            raise InputError(f"{lab}.time", list(self.time),
                             f"must have 2 to {_reg.MAX_THRUST_POINTS} points")
        if len(self.force) != n:
            raise InputError(f"{lab}.force", list(self.force),
                             f"must have as many points as {lab}.time ({n})")
        if any(b <= a for a, b in zip(self.time, self.time[1:])):
            raise InputError(f"{lab}.time", list(self.time), "must be strictly increasing")
        _sep(self, "thrust", ("offset_y", "offset_z", "misalignment_y", "misalignment_z",
                              "level", "time_shift", "station"), lab)

    def at(self, t: float) -> float:
        """Force at time t (level and shift applied; 0 before the first time and after the
        last), lb."""
        u = t - self.time_shift
        if u > self.time[-1] or u < self.time[0]:
            return 0.0
        return self.level * float(np.interp(u, self.time, self.force))


@dataclass(frozen=True)
class SeparationSystem:
    """Springs and the stages' thrust tables (all optional; issue 16)."""

    springs: tuple = ()
    lower_thrust: ThrustTable | None = None
    upper_thrust: ThrustTable | None = None
    #: How long the recontact watch follows the stages (from t = 0), s (issue 23).
    watch_horizon: float = 30.0

    def __post_init__(self):
        object.__setattr__(self, "watch_horizon", _reg.check_separation(
            "recontact.horizon", self.watch_horizon, "recontact_horizon"))
        springs = tuple(self.springs)
        if len(springs) > _reg.MAX_SPRINGS:
            raise InputError("springs", len(springs), f"at most {_reg.MAX_SPRINGS} springs")
        for s in springs:
            if not isinstance(s, Spring):
                raise InputError("springs", s, "must be Spring objects")
        object.__setattr__(self, "springs", springs)
        for f in ("lower_thrust", "upper_thrust"):
            t = getattr(self, f)
            if t is not None and not isinstance(t, ThrustTable):
                raise InputError(f.replace("_", "."), t, "must be a ThrustTable or None")

    @property
    def active(self) -> bool:
        """True when anything acts (a spring, or a thrust table)."""
        return bool(self.springs) or self.lower_thrust is not None or self.upper_thrust is not None

    def drives_apart(self) -> bool:
        """True when at t = 0 something pushes the stages apart: a spring's force, the upper
        stage's positive or the lower stage's negative thrust."""
        if any(s.force > 0.0 for s in self.springs):
            return True
        up = self.upper_thrust.at(0.0) if self.upper_thrust is not None else 0.0
        lo = self.lower_thrust.at(0.0) if self.lower_thrust is not None else 0.0
        return up > 0.0 or lo < 0.0

    def spring_work(self) -> float:
        """Work of all the springs over their full strokes, ft lb."""
        return float(sum(s.work() for s in self.springs))


# Flat names accepted by Vehicle.replace(), mapped to (part, field): from the registry.
_FLAT = {p.flat: (p.group, p.field) for p in _reg.PARAMETERS}
_PART_TYPES = {"upper": Stage, "lower": Stage, "guide": GuideGeometry,
               "conditions": SeparationConditions}


@dataclass(frozen=True)
class Vehicle:
    """Two stages, their guides and the conditions at the start of staging."""

    upper: Stage
    lower: Stage
    guide: GuideGeometry
    conditions: SeparationConditions
    name: str = "vehicle"
    #: springs and thrust (issue 16); None: the separation is driven by dx0 alone
    separation: SeparationSystem | None = None

    def __post_init__(self):
        for part, kind in _PART_TYPES.items():
            if not isinstance(getattr(self, part), kind):
                raise InputError(part, getattr(self, part), f"must be a {kind.__name__}")
        if not isinstance(self.name, str):
            raise InputError("name", self.name, "must be a string")
        # a name is a label shown on terminals and in reports: no control characters
        # (escape sequences, newlines) -- each run becomes one space
        object.__setattr__(self, "name", terminal_text(self.name))
        sep = self.separation
        if sep is not None and not isinstance(sep, SeparationSystem):
            raise InputError("separation", sep, "must be a SeparationSystem or None")
        if sep is not None and not sep.active:
            object.__setattr__(self, "separation", None)     # empty: as without one
        if self.conditions.dx0 == 0.0 and not (self.has_separation_system
                                                and self.separation.drives_apart()):
            raise InputError("dx0", 0.0, "must be > 0 ft/s unless springs or thrust drive the "
                             "stages apart at t = 0 (nothing else separates them)")
        # Clearance geometry: the upper stage's aft end and the lower stage's bore,
        # all four or none.  (The reduced models' limits on the mass properties are
        # checked where those models run: models.params.check_reduced.)
        for stage, own, other in ((self.upper, ("aft_end", "aft_radius"), ("forward_end", "bore_radius")),
                                  (self.lower, ("forward_end", "bore_radius"), ("aft_end", "aft_radius"))):
            for f in other:
                if getattr(stage, f) is not None:
                    raise InputError(f"{stage.name}.{f}", getattr(stage, f),
                                     f"belongs to the {'lower' if stage is self.upper else 'upper'} stage")
        given = {f"upper.{f}": self.upper.__dict__[f] for f in ("aft_end", "aft_radius")}
        given.update({f"lower.{f}": self.lower.__dict__[f] for f in ("forward_end", "bore_radius")})
        missing = [k for k, v in given.items() if v is None]
        if missing and len(missing) < 4:
            raise InputError(missing[0], None, "clearance geometry needs all of "
                             + ", ".join(given) + " (or none)")
        if not missing:
            self._check_clearance_geometry()

    def _check_clearance_geometry(self) -> None:
        """The aft end starts inside the bore and is still inside it at rear release."""
        up, lo = self.upper, self.lower
        if not up.aft_radius < lo.bore_radius:
            raise InputError("upper.aft_radius", up.aft_radius,
                             f"must be < lower.bore_radius = {lo.bore_radius:g} ft (the aft end "
                             "starts inside the bore, on its axis)")
        # The aft end must still be inside the bore when the rear shoes come free
        # (the rails end on the lower stage): the clearance window ends in free flight.
        # This also puts it inside at t = 0, l30 + l1 - aft_end ahead of the lower c.g.
        # (shoe_spacing + phase1_travel further aft), and the forward end beyond it.
        need = self.guide.rail_end + max(0.0, self.guide.l1 - self.upper.aft_end)
        if self.lower.forward_end < need:
            raise InputError("lower.forward_end", self.lower.forward_end,
                             f"must be >= rail end + max(0, l1 - upper.aft_end) = {need:g} ft "
                             "(the rails end on the lower stage and the aft end is inside "
                             "the bore at rear-shoe release)")

    @property
    def has_clearance_geometry(self) -> bool:
        """True when the aft end and the bore are given (clearance outputs are computed)."""
        return self.upper.aft_end is not None

    @property
    def has_separation_system(self) -> bool:
        """True when springs or thrust tables are given (issue 16)."""
        return self.separation is not None

    @property
    def reduced_mass(self) -> float:
        """m_{1,2} = m1 m2 / (m1 + m2), slug (Nomenclature)."""
        m1, m2 = self.upper.mass, self.lower.mass
        return m1 * m2 / (m1 + m2)

    def replace(self, **changes) -> "Vehicle":
        """A copy with flat fields changed: ``spin, q0, r0, dx0, u1, mu, l1,
        shoe_spacing, l30, phase1_travel, upper_mass, lower_ixz, ...`` (the
        flat names of :data:`stagesep_core.inputs.parameters.PARAMETERS`), or whole
        parts ``upper, lower, guide, conditions, name``."""
        parts = {"upper": self.upper, "lower": self.lower, "guide": self.guide,
                 "conditions": self.conditions, "name": self.name,
                 "separation": self.separation}
        grouped: dict[str, dict] = {}
        for key, value in changes.items():
            if key in parts:
                parts[key] = value
            elif key in _FLAT:
                part, fname = _FLAT[key]
                grouped.setdefault(part, {})[fname] = value
            else:
                allowed = ", ".join(sorted(list(_FLAT) + list(parts)))
                raise InputError(key, value, f"unknown parameter; allowed: {allowed}")
        for part, kw in grouped.items():
            parts[part] = dataclasses.replace(parts[part], **kw)
        return Vehicle(**parts)


# --- Scanner, Table 1 (labels corrected as in shared/paper/READING-NOTES.md) ---
# The registry's defaults are Table 1's values (with the citations there).
_D = _reg.defaults()
SCANNER_UPPER = {f: _D[f"upper.{f}"] for f in _reg.GROUPS["upper"]}
SCANNER_LOWER = {f: _D[f"lower.{f}"] for f in _reg.GROUPS["lower"]}
SCANNER_L1 = _D["guide.l1"]
SCANNER_SHOE_SPACING = _D["guide.shoe_spacing"]
SCANNER_L30 = _D["guide.l30"]
SCANNER_SPIN = _D["conditions.spin"]
SCANNER_U1 = _D["conditions.u1"]
SCANNER_DX0 = _D["conditions.dx0"]
SCANNER_MU = _D["conditions.mu"]

#: Eq. (63): q0² + (r0 − 0.0285)² = 24.5e-4, radius 0.0495 rad/s.
EQ63_CENTER_R = 0.0285
EQ63_RADIUS = math.sqrt(24.5e-4)

#: Cases 1-3 of the illustrative example, (q0, r0) rad/s.
SCANNER_CASES = {1: (0.0, 0.078), 2: (-0.0495, 0.0285), 3: (0.0, -0.021)}

#: The paper does not say where the rails end.  This default is the travel at
#: which Longren's printed equations best reproduce the paper's stated results
#: (peak rate near 30 deg/s, 6 % loss of separation velocity, 0.26 deg relative
#: angle): ``stagesep_core.studies.paper.fit_phase1_travel()`` finds 5.35 ft; see
#: tests/test_paper_results.py and docs/models.md.
DEFAULT_PHASE1_TRAVEL_FT = 5.3


def eq63_rates(phase_deg: float) -> tuple[float, float]:
    """Initial rates (q0, r0) at a phase angle on the Eq. (63) circle, rad/s.

    ``q0 = R sin φ``, ``r0 = 0.0285 + R cos φ`` with R = (24.5e-4)^½: φ = 0°
    is case 1 (r0 ≈ 0.078), 180° case 3 (r0 = −0.021), 270° case 2 (q0 = −0.0495).
    """
    phi = _finite("phase_deg", phase_deg)
    if abs(phi) > 3600.0:          # beyond ten turns a float keeps few digits of its phase
        raise InputError("phase_deg", phase_deg, "must be in [-3600, 3600] deg (an angle)")
    phi = math.radians(phi)
    return EQ63_RADIUS * math.sin(phi), EQ63_CENTER_R + EQ63_RADIUS * math.cos(phi)


def scanner(case: int | None = 1, *, phase_deg: float | None = None, **changes) -> Vehicle:
    """The Scanner vehicle of Table 1.

    Parameters
    ----------
    case : {1, 2, 3} or None
        Initial rates of the paper's case 1, 2 or 3 (Eq. 63 examples).
    phase_deg : float, optional
        Instead of ``case``, any point of the Eq. (63) circle by its phase angle
        (see :func:`eq63_rates`).
    **changes
        Flat overrides passed to :meth:`Vehicle.replace` (``spin``,
        ``shoe_spacing``, ``phase1_travel``, ``mu``, ...).
    """
    if phase_deg is not None:
        q0, r0 = eq63_rates(phase_deg)
        name = f"Scanner, Eq. 63 phase {float(phase_deg):g} deg"
    else:
        if isinstance(case, (bool, np.bool_)) or case not in SCANNER_CASES:
            raise InputError("case", case, "must be 1, 2 or 3 (or give phase_deg)")
        q0, r0 = SCANNER_CASES[case]
        name = f"Scanner case {case}"
    vehicle = Vehicle(
        upper=Stage(name="upper", **SCANNER_UPPER),
        lower=Stage(name="lower", **SCANNER_LOWER),
        guide=GuideGeometry(l1=SCANNER_L1, shoe_spacing=SCANNER_SHOE_SPACING,
                            l30=SCANNER_L30, phase1_travel=DEFAULT_PHASE1_TRAVEL_FT),
        conditions=SeparationConditions(spin=SCANNER_SPIN, q0=q0, r0=r0, dx0=SCANNER_DX0,
                                        u1=SCANNER_U1, mu=SCANNER_MU),
        name=name,
    )
    return vehicle.replace(**changes) if changes else vehicle
