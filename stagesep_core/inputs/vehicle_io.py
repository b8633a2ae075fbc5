"""Read a vehicle from a TOML file, in US customary or SI units.

The file declares its units; values are converted here, at the edge, into the
core's slug-ft-s system.  Example (Scanner, case 1)::

    units = "US"            # or "SI": kg, kg m^2, m, m/s
    name = "Scanner case 1"

    [upper]                 # slug, slug ft^2
    mass = 28.53
    ixx = 9.22
    iyy = 193.8
    # optional (exact model): izz (default iyy), products ixy, ixz, iyz (+∫xy dm ...),
    # c.g. offsets cg_offset_y, cg_offset_z from the geometric axis (ft, stage axes),
    # clearance geometry aft_end (ft behind the c.g.), aft_radius (ft)

    [lower]
    mass = 26.05
    ixx = 22.73
    iyy = 1344.0
    ixz = 3.4
    # optional: izz, ixy, iyz, cg_offset_y, cg_offset_z as for [upper];
    # clearance geometry forward_end (ft ahead of the c.g.), bore_radius (ft)

    [guide]                 # ft
    l1 = 2.966
    shoe_spacing = 2.541
    l30 = 9.63
    phase1_travel = 4.0

    [conditions]            # rad/s, ft/s
    spin = 29.8
    q0 = 0.0
    r0 = 0.078
    dx0 = 20.0
    u1 = 7433.0
    mu = 0.1
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from . import parameters as _reg
from .parameters import FT_M, SLUG_KG, SLUGFT2_KGM2  # noqa: F401 - re-exported
from .tomlio import MAX_TOML_BYTES, read_toml  # noqa: F401 - re-exported (the one TOML reader)
from .vehicle import (GuideGeometry, InputError, SeparationConditions, SeparationSystem, Spring,
                      Stage, ThrustTable, Vehicle)

__all__ = ["load_vehicle", "vehicle_from_dict", "read_toml", "in_si", "SLUG_KG", "FT_M"]



def _section(data: dict, section: str, units: str) -> dict:
    """The core-unit values of one table (keys, units and ranges from the registry)."""
    fields = _reg.GROUPS[section]
    table = data.get(section)
    if table is None:
        raise InputError(section, None, f"missing table [{section}] (fields: {', '.join(fields)})")
    if not isinstance(table, dict):
        raise InputError(section, table, f"must be a table [{section}] with fields "
                         f"{', '.join(fields)}, not a single value")
    extra = set(table) - set(fields)
    if extra:
        key = sorted(extra)[0]
        raise InputError(f"{section}.{key}", table[key],
                         f"unknown field; allowed: {', '.join(fields)}")
    values = {}
    for f in fields:
        p = _reg.get(f"{section}.{f}")
        if f not in table:
            if not p.required:
                continue
            raise InputError(f"{section}.{f}", None, f"is required ({p.meaning}, {p.unit})")
        x = _reg.as_number(f"{section}.{f}", table[f])
        core = x / p.si_factor if units == "SI" else x
        from_rest = p.name == "conditions.dx0" and core == 0   # release from rest: Vehicle decides
        if units == "SI" and not from_rest and not p.contains(core):   # said in the file's units
            raise InputError(f"{section}.{f}", table[f], p.violation(x, si=True))
        values[f] = core
    return values


def vehicle_from_dict(data: dict, source: str = "vehicle") -> Vehicle:
    """Build a :class:`Vehicle` from the parsed TOML structure (see module docs).

    Keys, units and SI factors come from :data:`stagesep_core.inputs.parameters.PARAMETERS`.
    """
    if not isinstance(data, dict):
        raise InputError("vehicle", data, "must be a dict of the vehicle file's tables")
    units = data.get("units")
    if units not in ("US", "SI"):
        raise InputError("units", units, 'must be "US" (slug, ft, s) or "SI" (kg, m, s)')
    try:
        data, separation = _split_separation(data, units)
    except InputError as exc:
        raise _separation_as_written(exc, units) from None
    # [dispersions]: the vehicle's own Monte Carlo set (dispersions.vehicle_dispersions)
    unknown = set(data) - {"units", "name", "dispersions", *_reg.GROUPS}
    if unknown:
        key = sorted(unknown)[0]
        raise InputError(key, data[key], "unknown entry; allowed: units, name and the tables "
                         + ", ".join(f"[{g}]" for g in _reg.GROUPS))
    name = data.get("name", source)
    if not isinstance(name, str):
        raise InputError("name", name, "must be a string")
    for g in _reg.GROUPS:          # a wrong type first: `guide = 5` is not "missing"
        if g in data and not isinstance(data[g], dict):
            _section(data, g, units)
    parts = {g: _section(data, g, units) for g in _reg.GROUPS}
    try:
        return Vehicle(
            upper=Stage(name="upper", **parts["upper"]),
            lower=Stage(name="lower", **parts["lower"]),
            guide=GuideGeometry(**parts["guide"]),
            conditions=SeparationConditions(**parts["conditions"]),
            name=name,
            separation=separation,
        )
    except InputError as exc:
        written = _separation_as_written(exc, units)
        if units != "SI" or written is not exc:
            raise written from None
        raise _in_si(exc) from None


#: Core units in a message and their SI factors (longest first: "slug ft^2" before "ft").
_SI_TEXT = (("slug ft^2", "kg m^2", _reg.SLUGFT2_KGM2), ("ft/s", "m/s", FT_M),
            ("slug", "kg", SLUG_KG), ("ft", "m", FT_M))
_NUMBER_UNIT = re.compile(r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?) (slug ft\^2|ft/s|slug|ft)\b")


# ------------------------------------------- separation system (issue 16): [[springs]],
# [lower.thrust], [upper.thrust]; keys, units and ranges from parameters.SEPARATION_PARAMETERS
_SPRING_KEYS = {"station": "station", "radius": "radius", "azimuth_deg": "azimuth",
                "force": "force", "rate": "rate", "stroke": "stroke"}
_THRUST_KEYS = {"time": "time", "force": "force", "offset_y": "offset_y", "offset_z": "offset_z",
                "misalignment_y_deg": "misalignment_y", "misalignment_z_deg": "misalignment_z",
                "level": "level", "time_shift": "time_shift", "station": "station"}


def _core_value(group: str, key: str, field: str, value, units: str, label: str):
    """One file value in core units: degrees to rad, SI by the registry's factor."""
    p = _reg.separation_parameter(f"{group}.{field}")

    def one(x):
        x = _reg.as_number(label, x)
        if key.endswith("_deg"):
            return math.radians(x)
        return x / p.si_factor if units == "SI" else x
    if field in ("time", "force") and group == "thrust":
        if not isinstance(value, list):
            raise InputError(label, value, "must be a list of numbers")
        return tuple(one(x) for x in value)
    return one(value)


def _entries(table, group: str, keys: dict, units: str, label: str) -> dict:
    if not isinstance(table, dict):
        raise InputError(label, table, f"must be a table with fields {', '.join(keys)}")
    extra = set(table) - set(keys)
    if extra:
        k = sorted(extra)[0]
        raise InputError(f"{label}.{k}", table[k], f"unknown field; allowed: {', '.join(keys)}")
    out = {}
    for key, field in keys.items():
        p = _reg.separation_parameter(f"{group}.{field}")
        if key not in table:
            if p.required:
                raise InputError(f"{label}.{key}", None, f"is required ({p.meaning}, "
                                 f"{p.si_unit if units == 'SI' else p.unit})")
            continue
        out[field] = _core_value(group, key, field, table[key], units, f"{label}.{key}")
    return out


def _split_separation(data: dict, units: str):
    """(data without the separation entries, SeparationSystem or None)."""
    data = dict(data)
    horizon = data.pop("recontact_horizon", None)      # s in both unit systems
    springs = data.get("springs")
    thrust = {g: data[g].get("thrust") for g in ("lower", "upper")
              if isinstance(data.get(g), dict) and "thrust" in data[g]}
    if springs is None and not thrust:
        return data, None
    data = dict(data)
    data.pop("springs", None)
    for g in thrust:
        data[g] = {k: v for k, v in data[g].items() if k != "thrust"}
    if springs is not None and not (isinstance(springs, list)
                                    and all(isinstance(x, dict) for x in springs)):
        raise InputError("springs", springs, "must be an array of tables [[springs]]")
    if units not in ("US", "SI"):
        return data, None              # the caller reports the units
    made = tuple(Spring(label=f"springs[{i}]", **_entries(t, "springs", _SPRING_KEYS, units,
                                                          f"springs[{i}]"))
                 for i, t in enumerate(springs or ()))
    tables = {g: ThrustTable(label=f"{g}.thrust", **_entries(t, "thrust", _THRUST_KEYS, units,
                                                            f"{g}.thrust"))
              for g, t in thrust.items()}
    extra = {} if horizon is None else {"watch_horizon": horizon}
    return data, SeparationSystem(springs=made, lower_thrust=tables.get("lower"),
                                  upper_thrust=tables.get("upper"), **extra)


_SEPARATION_LABEL = re.compile(r"^springs\[\d+\]\.(\w+)$|^(?:lower|upper)\.thrust\.(\w+)$")


def _separation_as_written(exc: InputError, units: str) -> InputError:
    """A separation-system message (checked in core units: rad, ft, lb) under the key as
    written and in the file's units: ``springs[0].radius = 40: must be <= 30.48 m`` in an
    SI file, ``springs[0].azimuth_deg`` in deg (issue 25; they were in ft and rad, the
    azimuth under its core name).  Other messages: ``exc`` itself."""
    m = _SEPARATION_LABEL.match(str(getattr(exc, "parameter", "")))
    if m is None:
        return exc
    group, field = ("springs", m.group(1)) if m.group(1) else ("thrust", m.group(2))
    keys = _SPRING_KEYS if group == "springs" else _THRUST_KEYS
    key = next((k for k, f in keys.items() if f == field), field)
    label = f"{exc.parameter.rsplit('.', 1)[0]}.{key}"
    try:
        p = _reg.separation_parameter(f"{group}.{field}")
    except KeyError:
        return exc
    if key.endswith("_deg"):
        f, unit_from, unit_to = 180.0 / math.pi, p.unit, "deg"
    elif units == "SI" and p.si_factor != 1.0:
        f, unit_from, unit_to = p.si_factor, p.unit, p.si_unit
    else:
        return exc if label == exc.parameter else InputError(label, exc.value, exc.allowed)
    value = exc.value
    if isinstance(value, float):
        value = float(f"{value * f:.10g}")
    num, unit = r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)", re.escape(unit_from) + r"(?![\w/^])"
    text = re.sub(rf"\[{num}, {num}\] {unit}", lambda n: f"[{float(n.group(1)) * f:.6g}, "
                  f"{float(n.group(2)) * f:.6g}] {unit_to}", exc.allowed)
    text = re.sub(rf"{num} {unit}", lambda n: f"{float(n.group(1)) * f:.6g} {unit_to}", text)
    return InputError(label, value, text)


def _in_si(exc: InputError) -> InputError:
    """A rule's message for a file in SI: the value and the numbers in SI units
    (the rules between values are checked in the core's US units)."""
    factor = {us: (si, f) for us, si, f in _SI_TEXT}

    def conv(m):
        si, f = factor[m.group(2)]
        return f"{float(m.group(1)) * f:.6g} {si}"

    value = exc.value
    try:
        p = _reg.get(exc.parameter)
        if isinstance(value, float):
            value = float(f"{value * p.si_factor:.10g}")
    except KeyError:
        pass
    text = _NUMBER_UNIT.sub(conv, exc.allowed)
    for us, si, _ in _SI_TEXT:          # unit names left without a number ("..., slug ft^2")
        text = re.sub(rf"(?<![\w/]){re.escape(us)}(?![\w/^])", si, text)
    return InputError(exc.parameter, value, text)


def in_si(exc: InputError) -> InputError:
    """``exc`` (checked in core units) with its value and numbers in SI, as a file in SI
    is answered (Monte Carlo rejections of an SI study use it too)."""
    return _in_si(exc)


def load_vehicle(path: str | Path) -> Vehicle:
    """Read a vehicle TOML file (see the module docstring for the layout)."""
    from .plausibility import warn_implausible

    data = read_toml(path, "vehicle")
    vehicle = vehicle_from_dict(data, source=Path(path).stem)
    warn_implausible(vehicle, data["units"])      # numbers that look like the other units
    return vehicle


# ---------------------------------------------------------------- template and check
_TABLE_NOTES = {
    "upper": "upper stage (the one that slides out of the shield)",
    "lower": "lower stage (burned out; carries the rails)",
    "guide": "guide shoes and rails",
    "conditions": "state of the vehicle when staging begins (t = 0)",
}


def template(units: str = "US") -> str:
    """A commented vehicle file: every key with Scanner's value, unit, range and meaning."""
    units = str(units).upper()
    if units not in ("US", "SI"):
        raise InputError("--units", units, "must be us or si")
    si = units == "SI"
    lines = ["# stagesep vehicle file (written by `stagesep vehicle --template`).",
             "# Values are Scanner's (Longren's Table 1, case 1 of Eq. 63); replace them by your",
             "# vehicle's.  Check the file with `stagesep vehicle --check FILE`.",
             f'units = "{units}"            # "US": slug, ft, s, lb;  "SI": kg, m, s, N',
             'name = "my vehicle"          # shown in tables, reports and file names']
    for group in _reg.GROUPS:
        lines += ["", f"[{group}]  # {_TABLE_NOTES.get(group, group)}"]
        for field in _reg.GROUPS[group]:
            p = _reg.get(f"{group}.{field}")
            unit = p.si_unit if si else p.unit
            unit = "" if unit == "-" else f"{unit}; "
            opt = "optional; " if not p.required else ""
            if p.default is None:       # not given by default: shown commented out
                entry = f"# {field} = "
            else:
                entry = f"{field} = {p.default * (p.si_factor if si else 1.0):.10g}"
            lines.append(entry.ljust(28) + f"# {opt}{unit}{p.range_text(si)}: {p.meaning}")
    return "\n".join(lines) + "\n"


def _field_problems(data: dict, units: str) -> list:
    out = []
    for group, fields in _reg.GROUPS.items():
        table = data.get(group)
        if table is None:
            out.append(f"[{group}]: missing table (fields: {', '.join(fields)})")
            continue
        if not isinstance(table, dict):
            out.append(f"{group} = {table!r}: must be a table [{group}], not a single value")
            continue
        out += [f"{group}.{k} = {table[k]!r}: unknown field; allowed: {', '.join(fields)}"
                for k in sorted(set(table) - set(fields))]
        for f in fields:
            p = _reg.get(f"{group}.{f}")
            if f not in table:
                if p.required:
                    out.append(f"{group}.{f}: is required ({p.meaning}, "
                               f"{p.si_unit if units == 'SI' else p.unit})")
                continue
            try:
                x = _reg.as_number(f"{group}.{f}", table[f])
            except InputError as exc:
                out.append(str(exc))
                continue
            if p.name == "conditions.dx0" and x == 0:      # release from rest: Vehicle decides
                continue
            if not p.contains(x / p.si_factor if units == "SI" else x):   # said in the file's units
                out.append(f"{group}.{f} = {x:g}: outside the allowed range "
                           f"{p.range_text(units == 'SI')} ({p.meaning})")
    return out


def _without_separation(data: dict) -> dict:
    """The file's tables without [[springs]] and the stages' thrust tables (checked when
    the vehicle is built)."""
    data = {k: v for k, v in data.items() if k != "springs"}
    for g in ("lower", "upper"):
        if isinstance(data.get(g), dict):
            data[g] = {k: v for k, v in data[g].items() if k != "thrust"}
    return data


def check_file(path) -> list:
    """Every problem of a vehicle file, one line each (empty: the file is good)."""
    try:
        data = read_toml(path, "vehicle")
    except InputError as exc:
        return [str(exc)]
    units = data.get("units")
    problems = []
    if units not in ("US", "SI"):
        problems.append(f"units = {units!r}: must be \"US\" (slug, ft, s) or \"SI\" (kg, m, s)")
    problems += [f"{k} = {data[k]!r}: unknown entry; allowed: units, name and the tables "
                 + ", ".join(f"[{g}]" for g in _reg.GROUPS)
                 for k in sorted(set(data) - {"units", "name", "dispersions", "springs",
                                              "recontact_horizon", *_reg.GROUPS})]
    if "name" in data and not isinstance(data["name"], str):
        problems.append(f"name = {data['name']!r}: must be a string")
    if units in ("US", "SI"):
        problems += _field_problems(_without_separation(data), units)
    if not problems:               # each value in range: now the rules between values
        try:
            vehicle_from_dict(data, source=Path(path).stem)
        except InputError as exc:
            problems.append(str(exc))
    return problems
