"""Separation requirements: limits on headline outputs, read from TOML.

Format (units as in each key's name)::

    [limits]
    upper_lateral_rate_at_rear_release_deg_s = { max = 10.0, source = "ACS capture rate" }
    clearance_min_ft = { min = 0.05 }
    relative_angle_at_rear_release_deg = { min = 0.0, max = 2.0 }   # both: a range
    [statistics]            # optional; these are the defaults
    probability = 0.99865
    confidence = 0.90

A key may also be written in SI, as the CSV columns of ``--units si`` name it
(``tipoff_moment_peak_N_m``, ``clearance_min_m``): its limits are converted to
the core's units (:func:`si_aliases`) and the key as written is kept
(``Limit.written``).

Each limit is an inline table with ``max`` and/or ``min`` (finite numbers;
``max > min`` when both are given) and an optional ``source`` string (where
the limit comes from, or why).  Keys must be known outputs
(:data:`KNOWN_OUTPUT_KEYS` by default).  ``probability`` is the coverage of
the statistical bound and ``confidence`` its confidence level
(:mod:`stagesep_core.studies.orderstats`), each in (0, 1).

Bad input raises :class:`stagesep_core.inputs.vehicle.InputError` naming the file,
the key, the value and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .statistics.orderstats import DEFAULT_CONFIDENCE, DEFAULT_PROBABILITY
from ..inputs.outputs import HEADLINE_KEYS
from ..inputs.tomlio import read_toml
from ..inputs.vehicle import InputError

__all__ = [
    "KNOWN_OUTPUT_KEYS",
    "Limit",
    "Requirements",
    "parse_requirements",
    "load_requirements",
]

#: Keys a requirement may name (when no other list is passed): the outputs registry's.
KNOWN_OUTPUT_KEYS = HEADLINE_KEYS

_LIMIT_FIELDS = ("max", "min", "source")
_STAT_FIELDS = {"probability": DEFAULT_PROBABILITY, "confidence": DEFAULT_CONFIDENCE}


@dataclass(frozen=True)
class Limit:
    """One requirement on one output.

    Attributes
    ----------
    key : str
        Output key (units as in its name).
    max, min : float or None
        Upper and lower limit (at least one given).
    source : str
        Origin or rationale of the limit ("" if not given).
    """

    key: str
    max: float | None = None
    min: float | None = None
    source: str = ""
    #: the key as written in the file (an SI column name, e.g. ``tipoff_moment_peak_N_m``,
    #: whose limits are converted to the core's units in ``max``/``min``); "" = ``key``
    written: str = ""

    def __post_init__(self):
        # the API's checks are the file's (the CLI's messages): a limit checks something
        if not isinstance(self.key, str) or not self.key:
            raise InputError("Limit.key", self.key, "must be an output key (a non-empty string)")
        if self.max is None and self.min is None:
            raise InputError(f"limits.{self.key}", None, "needs max, min or both")
        for side in ("max", "min"):
            if getattr(self, side) is not None:
                object.__setattr__(self, side, _number(f"limits.{self.key}.{side}",
                                                       getattr(self, side)))
        if self.max is not None and self.min is not None and not self.max > self.min:
            raise InputError(f"limits.{self.key}.max", self.max, f"must be > min = {self.min:g}")
        if not isinstance(self.source, str):
            raise InputError(f"limits.{self.key}.source", self.source, "must be a string")

    @property
    def sides(self) -> tuple:
        """``("max",)``, ``("min",)`` or ``("max", "min")``: one check per side."""
        return tuple(s for s in ("max", "min") if getattr(self, s) is not None)


@dataclass(frozen=True)
class Requirements:
    """A set of limits and the statistical levels of their verification.

    Attributes
    ----------
    limits : tuple of Limit
        In file order.
    probability : float
        Coverage of the statistical bound (default 0.99865).
    confidence : float
        Confidence of the bound (default 0.90).
    source : str
        Where the requirements came from (file path or a label).
    """

    limits: tuple
    probability: float = DEFAULT_PROBABILITY
    confidence: float = DEFAULT_CONFIDENCE
    source: str = "<requirements>"

    def __post_init__(self):
        limits = self.limits
        if isinstance(limits, Limit) or not isinstance(limits, (tuple, list)) or not limits:
            raise InputError("Requirements.limits", limits if not isinstance(limits, (tuple, list))
                             else list(limits), "must be a non-empty tuple of Limit (an empty "
                             "set of requirements checks nothing)")
        bad = [x for x in limits if not isinstance(x, Limit)]
        if bad:
            raise InputError("Requirements.limits", bad[0], "must hold only Limit objects")
        object.__setattr__(self, "limits", tuple(limits))
        for name in _STAT_FIELDS:
            x = _number(f"statistics.{name}", getattr(self, name))
            if not 0.0 < x < 1.0:
                raise InputError(f"statistics.{name}", x, "must lie strictly between 0 and 1 "
                                 f"(e.g. {_STAT_FIELDS[name]})")
            object.__setattr__(self, name, x)

    @property
    def keys(self) -> tuple:
        """Output keys named, in order."""
        return tuple(lim.key for lim in self.limits)


def _number(where: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where, value, "must be a number")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(where, value, "must be a finite number")
    return x


def si_aliases(known: tuple) -> dict:
    """``{SI column name: (core key, factor from core to SI)}`` of the keys with a unit
    suffix (``clearance_min_m`` -> ``("clearance_min_ft", 0.3048)``)."""
    from ..inputs.units import column

    out = {}
    for k in known:
        name, f = column(k, "SI")
        if name != k:
            out[name] = (k, f)
    return out


def _parse_limit(source: str, key: str, spec, known: tuple) -> Limit:
    where = f"{source}: limits.{key}"
    aliases = si_aliases(known)
    if key not in known and key not in aliases:
        raise InputError(where, key, "unknown output key; allowed: " + ", ".join(known)
                         + "; or in SI: " + ", ".join(aliases))
    if not isinstance(spec, dict):
        raise InputError(where, spec, "must be an inline table, e.g. { max = 10.0, source = \"...\" }")
    unknown = sorted(set(spec) - set(_LIMIT_FIELDS))
    if unknown:
        raise InputError(f"{where}.{unknown[0]}", spec[unknown[0]],
                         "unknown field; allowed: " + ", ".join(_LIMIT_FIELDS))
    if "max" not in spec and "min" not in spec:
        raise InputError(where, spec, "needs max, min or both")
    hi = _number(f"{where}.max", spec["max"]) if "max" in spec else None
    lo = _number(f"{where}.min", spec["min"]) if "min" in spec else None
    if hi is not None and lo is not None and not hi > lo:
        raise InputError(f"{where}.max", hi, f"must be > min = {lo:g}")
    text = spec.get("source", "")
    if not isinstance(text, str):
        raise InputError(f"{where}.source", text, "must be a string")
    if key in aliases:                              # an SI key: the core works in US units
        core, f = aliases[key]
        return Limit(key=core, max=None if hi is None else hi / f,
                     min=None if lo is None else lo / f, source=text, written=key)
    return Limit(key=key, max=hi, min=lo, source=text)


def _parse_statistics(source: str, table) -> dict:
    if not isinstance(table, dict):
        raise InputError(f"{source}: statistics", table, "must be a table")
    unknown = sorted(set(table) - set(_STAT_FIELDS))
    if unknown:
        raise InputError(f"{source}: statistics.{unknown[0]}", table[unknown[0]],
                         "unknown field; allowed: " + ", ".join(_STAT_FIELDS))
    out = dict(_STAT_FIELDS)
    for name, value in table.items():
        where = f"{source}: statistics.{name}"
        x = _number(where, value)
        if not 0.0 < x < 1.0:
            raise InputError(where, value, "must lie strictly between 0 and 1 "
                             f"(e.g. {_STAT_FIELDS[name]})")
        out[name] = x
    return out


def parse_requirements(doc: dict, source: str = "<requirements>",
                       known_keys=None) -> Requirements:
    """Requirements from a parsed TOML document.

    Parameters
    ----------
    doc : dict
        ``tomllib`` output with tables ``limits`` (required) and ``statistics``.
    source : str
        Name used in error messages (the file path).
    known_keys : sequence of str, optional
        Allowed output keys (default :data:`KNOWN_OUTPUT_KEYS`).

    Returns
    -------
    Requirements

    Raises
    ------
    InputError
        Unknown tables, keys or fields; non-numeric or non-finite limits;
        neither max nor min; max <= min; levels outside (0, 1); no limits.
    """
    if not isinstance(doc, dict):
        raise InputError("requirements", doc if not hasattr(doc, "__len__") else
                         type(doc).__name__, "must be a dict of tables [limits] and "
                         "[statistics] (a parsed TOML document)")
    known = tuple(KNOWN_OUTPUT_KEYS if known_keys is None else known_keys)
    unknown = sorted(set(doc) - {"limits", "statistics"})
    if unknown:
        raise InputError(f"{source}: [{unknown[0]}]", unknown[0],
                         "unknown table; allowed: [limits], [statistics]")
    limits = doc.get("limits")
    if not isinstance(limits, dict) or not limits:
        raise InputError(f"{source}: [limits]", limits,
                         "must be a table with at least one limit, e.g. "
                         "upper_lateral_rate_at_rear_release_deg_s = { max = 10.0 }")
    parsed = tuple(_parse_limit(source, k, v, known) for k, v in limits.items())
    seen = {}
    for lim in parsed:             # one output written twice (US and SI keys): which limit?
        first = seen.setdefault(lim.key, lim.written or lim.key)
        if first != (lim.written or lim.key):
            raise InputError(f"{source}: limits.{lim.written or lim.key}", lim.max if lim.min is None
                             else lim.min, f"is the output of limits.{first} (in other units); "
                             "give its limits once, max and min in one entry")
    stats = _parse_statistics(source, doc.get("statistics", {}))
    return Requirements(limits=parsed, source=source, **stats)


def load_requirements(path, known_keys=None) -> Requirements:
    """Requirements of a TOML file (see module docs).

    Raises
    ------
    InputError
        The file cannot be read or parsed, or holds bad input.
    """
    return parse_requirements(read_toml(path, "--requirements"), str(path), known_keys)
