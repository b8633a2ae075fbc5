"""The outputs registry: one record per headline number.

Every list of outputs in the package derives from :data:`OUTPUTS`: the keys of
``summary()`` and of the batch engine's columns (:data:`HEADLINE_KEYS`, in this
order), their labels in CLI tables, report tables and charts, their physical
quantity (for US/SI conversion, :mod:`stagesep_core.inputs.units`), their display
format, the keys a requirements file may name, and which models and vehicles
can give them (:func:`unavailable`, the one availability rule).

Adding an output = one :class:`Output` record appended here, plus the code
that measures it on each path.  A number that is measured as it is reported (a
time, a peak force) names its *event value* (``event=``): the one-case path and
each batch plug-in fill that slot by name and
:func:`stagesep_core.models.headline.headline_row` copies it into the column; a
number that needs a formula gets its line there instead.  The column layout is
:data:`COLUMNS` (``COLUMNS.<key>`` is the column of ``key``).

This module imports only :class:`InputError` from the package: every layer may use it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .layout import layout
from .parameters import InputError

__all__ = ["Output", "OUTPUTS", "BY_KEY", "HEADLINE_KEYS", "COLUMNS", "EXACT_ONLY_KEYS", "ATTITUDES",
           "GEOMETRY", "SEPARATION", "output", "unavailable", "check_available"]

#: What a model or a vehicle must represent for an output to exist:
#: ``ATTITUDES``: the stages' absolute attitudes (the exact model; the reduced
#: models track relative rates only); ``GEOMETRY``: the vehicle's clearance
#: geometry (upper aft end, lower bore).
ATTITUDES = "attitudes"
GEOMETRY = "geometry"
#: ``SEPARATION``: the vehicle's separation system (springs or thrust tables).
SEPARATION = "separation"

_WHY = {ATTITUDES: "needs a model that tracks the stages' attitudes (exact)",
        GEOMETRY: "needs the vehicle's clearance geometry (upper.aft_end, upper.aft_radius, "
                  "lower.forward_end, lower.bore_radius)",
        SEPARATION: "needs the vehicle's separation system ([[springs]], [lower.thrust] or "
                    "[upper.thrust])"}


@dataclass(frozen=True)
class Output:
    """One headline number.

    Attributes
    ----------
    key : str
        Name in ``summary()``, JSON, CSV headers and requirements files; its
        suffix is its unit in the core's system (``_ft_lb``, ``_deg_s``, ...).
    label : str
        Long label (CLI tables, verdicts).
    table : str
        Label in the report's tables (may hold LaTeX math).
    quantity : str
        Physical quantity, a key of :data:`stagesep_core.inputs.units.QUANTITIES`.
    fmt : str
        Display format of report tables.
    requires : frozenset of str
        What a model/vehicle must represent (:data:`ATTITUDES`, :data:`GEOMETRY`).
    short : str or None
        Chart-axis and verdict-table label (None: ``label``).
    event : str or None
        The event value (:data:`stagesep_core.models.headline.EVENT_VALUES`) the column
        copies as it is (its core unit is the column's); None: a formula of
        :func:`~stagesep_core.models.headline.headline_row` fills it.
    """

    key: str
    label: str
    table: str
    quantity: str
    fmt: str
    requires: frozenset = frozenset()
    short: str | None = None
    event: str | None = None

    @property
    def chart(self) -> str:
        """The chart-axis and verdict-table label."""
        return self.short or self.label


_A, _AG = frozenset({ATTITUDES}), frozenset({ATTITUDES, GEOMETRY})
_AS = frozenset({ATTITUDES, SEPARATION})

#: Every headline number, in column order.
OUTPUTS = (
    Output("t_front_release_s", "front-shoe release time", "front-shoe release time",
           "time", ".4f", event="t_front"),
    Output("t_rear_release_s", "rear-shoe release time", "rear-shoe release time", "time", ".4f",
           event="t_rear"),
    Output("roll_between_releases_deg", "roll between releases", "roll between the releases",
           "angle", ".1f"),
    Output("upper_lateral_rate_at_front_release_deg_s", "upper lateral rate at front release",
           "rate at front release", "rate", ".3f"),
    Output("upper_lateral_rate_peak_deg_s", "upper lateral rate, phase-2 peak",
           "peak rate, phase 2", "rate", ".2f"),
    Output("upper_lateral_rate_at_rear_release_deg_s", "upper lateral rate at rear release",
           "rate at rear release", "rate", ".2f"),
    Output("lower_lateral_rate_at_rear_release_deg_s", "lower lateral rate at rear release",
           "lower-stage rate at rear release", "rate", ".2f"),
    Output("relative_angle_at_rear_release_deg", "relative angle at rear release",
           "relative angle at rear release", "angle", ".3f"),
    Output("separation_velocity_decrease_pct", "separation velocity decrease",
           r"$\Delta\dot x$ decrease", "percent", ".2f"),
    Output("friction_peak_phase1_lb", "friction peak, phase 1", "friction peak, phase 1",
           "force", ".4g", event="friction_peak1"),
    Output("friction_peak_phase2_lb", "friction peak, phase 2", "friction peak, phase 2",
           "force", ".4g", event="friction_peak2"),
    Output("tipoff_moment_peak_ft_lb", "tip-off moment peak (phase 2)", "tip-off moment peak",
           "moment", ".4g", short="tip-off moment peak", event="tipoff_peak"),
    Output("coning_angle_at_rear_release_deg", "coning angle at rear release, Eq. (60)",
           "coning angle at rear release", "angle", ".2f", short="coning angle, Eq. (60)"),
    Output("upper_momentum_pointing_deg", "upper momentum pointing",
           "angular-momentum pointing error", "angle", ".2f", _A,
           short="angular-momentum pointing error"),
    Output("upper_coning_half_angle_deg", "upper coning half-angle at rear release",
           "coning half-angle at rear release", "angle", ".2f", short="coning half-angle"),
    Output("aft_end_radial_excursion_max_ft", "aft-end radial excursion max",
           "aft-end radial excursion", "length", ".4f", _AG, short="aft-end radial excursion",
           event="excursion_max"),
    Output("clearance_min_ft", "clearance min", "minimum clearance", "length", ".4f", _AG,
           short="minimum clearance"),
    Output("t_aft_end_exit_s", "aft-end exit time", "aft-end exit time", "time", ".4f", _AG,
           event="t_exit"),
    # the separation system (springs, thrust tables): models/separation_forces.py
    Output("separation_velocity_ft_s", "separation velocity at rear release",
           "separation velocity at rear release", "speed", ".3f", short="separation velocity",
           event="dx_rear"),
    Output("spring_energy_ft_lb", "work done by the springs", "spring work", "energy", ".4g",
           _AS, short="spring work"),
    # NaN unless the gap between the stages closes again (status RECONTACT; issue 23)
    Output("t_recontact_s", "recontact time (stages close again)", "recontact time", "time",
           ".4f", _AS, event="t_recontact"),
    # the split of upper_momentum_pointing_deg (issue 15): the angle a release at t = 0 with
    # no guidance gives (the coning the vehicle already has), and the angle between the H1
    # after rear release and that one (what the rails and the separation add)
    Output("upper_pointing_inherited_deg", "upper pointing inherited (release at t = 0)",
           "pointing inherited (release at t = 0)", "angle", ".2f", _A,
           short="inherited pointing"),
    Output("upper_pointing_from_separation_deg", "upper pointing from separation",
           "pointing from the separation", "angle", ".2f", _A,
           short="pointing from separation"),
    # issue 27: the guide shoes' contact forces (l2 magnitude), rigid shoes from the
    # multipliers; impacts: upward crossings of |c| = δ (compliant shoes; 0 for rigid ones)
    Output("rear_shoe_force_peak_lb", "rear-shoe force peak (phases 1-2)",
           "rear-shoe force peak", "force", ".4g", _A, short="rear-shoe force peak",
           event="rear_shoe_peak"),
    Output("front_shoe_force_peak_lb", "front-shoe force peak (phase 1)",
           "front-shoe force peak", "force", ".4g", _A, short="front-shoe force peak",
           event="front_shoe_peak"),
    Output("shoe_impacts", "shoe impacts (both shoes)", "shoe impacts", "ratio", ".0f", _A,
           short="shoe impacts", event="shoe_impacts"),
    # the end of the separation (issue 23; docs/models.md, "The end of the separation"):
    # separation complete, and the recontact watch that runs on from rear release
    Output("t_separation_complete_s", "separation complete (shoes off, springs done)",
           "separation complete", "time", ".4f", _AS,
           event="t_sep_complete"),
    Output("recontact_at", "recontact at (1 rails, 2 aft end, 3 horizon)", "recontact at",
           "ratio", ".0f", _AS, event="recontact_at"),
    Output("recontact_closing_velocity_ft_s", "recontact closing velocity",
           "closing velocity at recontact", "speed", ".3f", _AS,
           event="recontact_closing_velocity"),
    Output("gap_min_after_release_ft", "closest re-approach after release (gap minimum)",
           "closest re-approach", "length", ".4f", _AS, event="gap_min_after_release"),
)

#: ``{key: Output}``.
BY_KEY = {o.key: o for o in OUTPUTS}
if len(BY_KEY) != len(OUTPUTS):   # pragma: no cover - a registry edit gone wrong
    raise ValueError("outputs registry: duplicate key")

#: Keys of ``summary()``, of ``stagesep run --json`` and of the batch engine's columns, in order.
HEADLINE_KEYS = tuple(o.key for o in OUTPUTS)
#: The columns' layout: ``COLUMNS.<key>`` is the column of ``key``.
COLUMNS = layout("Column", HEADLINE_KEYS)

#: Keys only a model that tracks attitudes gives (NaN from the reduced models); those
#: that also need the clearance geometry are NaN without it.
EXACT_ONLY_KEYS = tuple(o.key for o in OUTPUTS if ATTITUDES in o.requires)


def output(key: str) -> Output:
    """The record of ``key``; ``InputError`` naming the known keys if there is none."""
    try:
        return BY_KEY[key]
    except (KeyError, TypeError):
        raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS)) \
            from None


def unavailable(key: str, represents, has_geometry: bool, has_separation: bool = False) -> str:
    """Why ``key`` cannot be given ("" if it can): the one availability rule.

    Parameters
    ----------
    key : str
        Output key.
    represents : iterable of str
        What the model represents (its entry in the model table).
    has_geometry : bool
        Whether the vehicle has its clearance geometry.
    has_separation : bool
        Whether the vehicle has a separation system (springs or thrust tables).
    """
    have = (set(represents) | ({GEOMETRY} if has_geometry else set())
            | ({SEPARATION} if has_separation else set()))
    missing = sorted(output(key).requires - have)
    return " and ".join(_WHY[m] for m in missing)


def check_available(keys, model: str, represents, has_geometry: bool, what: str = "output",
                    has_separation: bool = False):
    """``InputError`` for the first of ``keys`` that cannot be given, naming it and why."""
    for key in keys:
        why = unavailable(key, represents, has_geometry, has_separation)
        if why:
            raise InputError(what, key, f"is not computed with model {model!r} for this "
                                        f"vehicle: it {why}")
