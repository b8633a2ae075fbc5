"""The slots of the Monte Carlo: every input column once (:data:`SLOT_TABLE`).

Every sample draws one uniform variate per *slot* of :data:`SLOTS` (always all of them, in
this fixed order).  Every Monte Carlo input column is one row of :data:`SLOT_TABLE` (slot,
column, kernel parameter, registry check, label): ``SLOTS``, ``VECTOR_SLOTS``,
``EXACT_ONLY_SLOTS``, :data:`INPUT_COLUMNS` and the sampling's columns, packing and
rejection derive from it.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...inputs import parameters as _reg
from ...inputs.vehicle import Vehicle

__all__ = ["SlotRow", "SLOT_TABLE", "SLOTS", "VECTOR_SLOTS", "EXACT_ONLY_SLOTS",
           "SEPARATION_SLOTS", "SPRING_DISPERSED", "THRUST_DISPERSED", "INPUT_COLUMNS",
           "slot_row", "separation_check", "present"]


@dataclass(frozen=True)
class SlotRow:
    """One row of :data:`SLOT_TABLE`: a Monte Carlo input column and what it does.

    Parameters
    ----------
    column : str
        Column of the sample table and CSV, its unit as suffix (``spin_rad_s``).
    label : str
        Chart label (``plots_margins``, contributions).
    slot : str or None
        Dispersion slot (``group.field`` of a dispersions file), None for a column
        computed from others.
    variate : int or None
        Index of the sample's uniform variate that slot draws (append-only, so
        existing draws never change).
    kernel : str or None
        Kernel parameter (:data:`stagesep_core.models.params.PARAM_NAMES`) the
        column sets; the vehicle attribute follows from ``PARAM_SOURCES``.
    models : {"all", "exact", "reduced"}
        Models whose kernel reads the column.
    check : str or None
        Registry parameter (:mod:`stagesep_core.inputs.parameters`) the column's values
        must satisfy (else the sample is rejected, status 90).
    nominal : bool
        The slot's nominal is the vehicle attribute ``slot`` (else computed).
    exact_only, vector : bool
        Only the exact model represents the slot; the slot is a component of the
        lower stage's product as a body-axis vector.
    regressor : bool
        A regressor of the contributions (False: it acts through other columns).
    """

    column: str
    label: str
    slot: str | None = None
    variate: int | None = None
    kernel: str | None = None
    models: str = "all"
    check: str | None = None
    nominal: bool = True
    exact_only: bool = False
    vector: bool = False
    regressor: bool = True


_R = SlotRow
#: THE table of Monte Carlo inputs, in column order.  Adding a dispersed parameter
#: = one row here with the next ``variate`` (after its registry entry and its
#: ``PARAM_SOURCES`` row); everything else derives from it.
SLOT_TABLE = (
    _R("upper_mass_slug", "upper-stage mass $m_1$", "upper.mass", 0, "m1", check="upper.mass"),
    _R("upper_ixx_slug_ft2", "upper roll inertia $I_{xx1}$", "upper.ixx", 1, "ixx1",
       check="upper.ixx"),
    _R("upper_iyy_slug_ft2", "upper pitch inertia $I_{yy1}$", "upper.iyy", 2, "iyy1",
       check="upper.iyy"),
    _R("lower_mass_slug", "lower-stage mass $m_2$", "lower.mass", 3, "m2", check="lower.mass"),
    _R("lower_ixx_slug_ft2", "lower roll inertia $I_{xx2}$", "lower.ixx", 4, "ixx2",
       check="lower.ixx"),
    _R("lower_iyy_slug_ft2", "lower pitch inertia $I_{yy2}$", "lower.iyy", 5, "iyy2",
       check="lower.iyy"),
    # |I_xz2| in the pitch plane (the reduced models'); checked so at any azimuth psi
    _R("lower_ixz_slug_ft2", "lower product of inertia $|I_{xz2}|$", "lower.ixz", 6, "ixz2",
       "reduced", check="lower.ixz", nominal=False),
    _R("lower_ixz_direction_deg", "direction of $I_{xz2}$", "lower.ixz_direction_deg", 7,
       nominal=False, regressor=False),
    _R("l1_ft", "rear-shoe arm $l_1$", "guide.l1", 8, "l1", check="guide.l1"),
    _R("shoe_spacing_ft", "shoe spacing", "guide.shoe_spacing", 9, "spacing",
       check="guide.shoe_spacing"),
    _R("l30_ft", "rail station $l_{30}$", "guide.l30", 10, "l30", check="guide.l30"),
    _R("phase1_travel_ft", "rail travel", "guide.phase1_travel", 11, "travel",
       check="guide.phase1_travel"),
    _R("spin_rad_s", "spin $p_0$", "conditions.spin", 12, "p0", check="conditions.spin"),
    _R("dx0_ft_s", r"separation velocity $\Delta\dot x_0$", "conditions.dx0", 13, "dx0",
       check="conditions.dx0"),
    _R("mu", r"friction $\mu$", "conditions.mu", 14, "mu", check="conditions.mu"),
    _R("u1_ft_s", "forward speed $u_1$", "conditions.u1", 15, "u1", check="conditions.u1"),
    _R("rate_phase_deg", "phase of the initial rates", "rates.phase_deg", 16, nominal=False,
       regressor=False),
    _R("rate_radius_rad_s", "size of the initial rates", "rates.radius", 17, nominal=False,
       regressor=False),
    _R("q0_rad_s", "initial rate $q_0$", kernel="q0", models="exact", regressor=False),
    _R("r0_rad_s", "initial rate $r_0$", kernel="r0", models="exact", regressor=False),
    # rotated by -psi: what the reduced models integrate
    _R("q0_model_rad_s", "initial rate $q_0$ (product-of-inertia axes)", kernel="q0",
       models="reduced", check="conditions.q0"),
    _R("r0_model_rad_s", "initial rate $r_0$ (product-of-inertia axes)", kernel="r0",
       models="reduced", check="conditions.r0"),
    # exact-model mass properties
    _R("upper_cg_offset_y_ft", "upper c.g. offset $y$", "upper.cg_offset_y", 20, "ey1",
       check="upper.cg_offset_y", exact_only=True),
    _R("upper_cg_offset_z_ft", "upper c.g. offset $z$", "upper.cg_offset_z", 21, "ez1",
       check="upper.cg_offset_z", exact_only=True),
    _R("lower_cg_offset_y_ft", "lower c.g. offset $y$", "lower.cg_offset_y", 22, "ey2",
       check="lower.cg_offset_y", exact_only=True),
    _R("lower_cg_offset_z_ft", "lower c.g. offset $z$", "lower.cg_offset_z", 23, "ez2",
       check="lower.cg_offset_z", exact_only=True),
    _R("upper_ixy_slug_ft2", "upper product $I_{xy1}$", "upper.ixy", 24, "ixy1",
       check="upper.ixy", exact_only=True),
    _R("upper_ixz_slug_ft2", "upper product $I_{xz1}$", "upper.ixz", 25, "ixz1",
       check="upper.ixz", exact_only=True),
    _R("upper_iyz_slug_ft2", "upper product $I_{yz1}$", "upper.iyz", 26, "iyz1",
       check="upper.iyz", exact_only=True),
    # the lower stage's product as a body-axis vector (I_xy2, I_xz2): |I_xz2| at psi
    _R("lower_ixy_body_slug_ft2", "lower product $I_{xy2}$ (body axes)", "lower.ixy_body", 27,
       "ixy2", "exact", nominal=False, vector=True),
    _R("lower_ixz_body_slug_ft2", "lower product $I_{xz2}$ (body axes)", "lower.ixz_body", 28,
       "ixz2", "exact", nominal=False, vector=True),
    # scaled with iyy (one rigid body); checked only when the vehicle gives izz
    _R("upper_izz_slug_ft2", "upper yaw inertia $I_{zz1}$", kernel="izz1", regressor=False),
    _R("lower_izz_slug_ft2", "lower yaw inertia $I_{zz2}$", kernel="izz2", regressor=False),
    # the sample's steady-coning centre (an absolute centre when dispersed)
    _R("rate_center_q_rad_s", "coning centre $q_c$", "rates.center_q", 18, nominal=False,
       regressor=False),
    _R("rate_center_r_rad_s", "coning centre $r_c$", "rates.center_r", 19, nominal=False,
       regressor=False),
)
#: The separation system's dispersed fields (issue 16 item 4) and their columns' unit suffixes:
#: per spring (k < 8) and per thrust table (lower, upper).
SPRING_DISPERSED = (("force", "_lb", "force"), ("radius", "_ft", "radius"),
                    ("azimuth", "_rad", "azimuth"))
THRUST_DISPERSED = (("level", "", "level"), ("time_shift", "_s", "time shift"),
                    ("offset_y", "_ft", "offset $y$"), ("offset_z", "_ft", "offset $z$"),
                    ("misalignment_y", "_rad", "misalignment $y$"),
                    ("misalignment_z", "_rad", "misalignment $z$"))
# labels count springs from 1, in the vehicle file's order (slots and columns from 0)
_SEP_ROWS = [(f"spring{k}_{f}", f"spring {k + 1} {what}", u)
             for k in range(_reg.MAX_SPRINGS) for f, u, what in SPRING_DISPERSED]
_SEP_ROWS += [(f"{g}_thrust_{f}", f"{g}-stage thrust {what}", u)
              for g in ("lower", "upper") for f, u, what in THRUST_DISPERSED]
# appended (existing draws unchanged): the kernel parameter is the slot's own name; the
# nominal is the vehicle's parameter vector (0 where the vehicle has no such spring/table)
SLOT_TABLE += tuple(_R(name + unit, label, f"separation.{name}", 29 + i, name, "exact",
                       nominal=False) for i, (name, label, unit) in enumerate(_SEP_ROWS))
del _R, _SEP_ROWS
#: Dispersable parameters, in slot (variate) order.
SLOTS = tuple(r.slot for r in sorted((r for r in SLOT_TABLE if r.slot), key=lambda r: r.variate))
#: The vector form of the lower stage's product of inertia (else magnitude + azimuth).
VECTOR_SLOTS = tuple(r.slot for r in SLOT_TABLE if r.vector)
#: Slots only the exact model represents (c.g. offsets, upper products; the vector form
#: is :data:`VECTOR_SLOTS`).
EXACT_ONLY_SLOTS = tuple(s for s in SLOTS if any(r.exact_only for r in SLOT_TABLE if r.slot == s))
#: The separation system's slots (issue 16; exact model only, like the system itself).
SEPARATION_SLOTS = tuple(s for s in SLOTS if s.startswith("separation."))


def slot_row(slot: str) -> SlotRow:
    """The :data:`SLOT_TABLE` row of dispersion ``slot``."""
    return next(r for r in SLOT_TABLE if r.slot == slot)


#: Columns of the sample inputs in a Monte Carlo table (before the headline keys).
INPUT_COLUMNS = ("sample",) + tuple(r.column for r in SLOT_TABLE)


def separation_check(slot: str) -> str:
    """Separation-registry entry (:func:`stagesep_core.inputs.parameters.separation_parameter`) the
    values of a :data:`SEPARATION_SLOTS` slot must satisfy (``springs.force``)."""
    name = slot.split(".", 1)[1]
    if name.startswith("spring"):
        return "springs." + name.split("_", 1)[1]
    return "thrust." + name.split("_thrust_", 1)[1]


def present(slot: str, vehicle: Vehicle) -> bool:
    """The vehicle has the spring or thrust table of separation ``slot``."""
    sep, name = vehicle.separation, slot.split(".", 1)[1]
    if sep is None:
        return False
    if name.startswith("spring"):
        return int(name[6:].split("_", 1)[0]) < len(sep.springs)
    return getattr(sep, name.split("_thrust_", 1)[0] + "_thrust") is not None
