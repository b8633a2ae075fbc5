"""Separation requirements: limits on headline outputs, read from TOML.

Format (units as in each key's name)::

    [limits]
    upper_lateral_rate_at_rear_release_deg_s = { max = 10.0, source = "ACS capture rate" }
    clearance_min_ft = { min = 0.05 }
    relative_angle_at_rear_release_deg = { min = 0.0, max = 2.0 }   # both: a range
    [statistics]            # optional; these are the defaults
    probability = 0.99865
    confidence = 0.90

Each limit is an inline table with ``max`` and/or ``min`` (finite numbers;
``max > min`` when both are given) and an optional ``source`` string (where
the limit comes from, or why).  Keys must be known outputs
(:data:`KNOWN_OUTPUT_KEYS` by default).  ``probability`` is the coverage of
the statistical bound and ``confidence`` its confidence level
(:mod:`stagesep_core.orderstats`), each in (0, 1).

Bad input raises :class:`stagesep_core.vehicle.InputError` naming the file,
the key, the value and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .orderstats import DEFAULT_CONFIDENCE, DEFAULT_PROBABILITY
from .outputs import HEADLINE_KEYS
from .tomlio import read_toml
from .vehicle import InputError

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


def _parse_limit(source: str, key: str, spec, known: tuple) -> Limit:
    where = f"{source}: limits.{key}"
    if key not in known:
        raise InputError(where, key, "unknown output key; allowed: " + ", ".join(known))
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
