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

import tomllib
from pathlib import Path

from .vehicle import GuideGeometry, InputError, SeparationConditions, Stage, Vehicle

__all__ = ["load_vehicle", "vehicle_from_dict", "SLUG_KG", "FT_M"]

SLUG_KG = 14.593902937206364   # kg per slug (NIST SP 811)
FT_M = 0.3048                  # m per ft (exact, international foot)
SLUGFT2_KGM2 = SLUG_KG * FT_M**2

# Field -> SI-to-core factor (divide the SI value by it).
_SI_FACTOR = {
    "mass": SLUG_KG, "ixx": SLUGFT2_KGM2, "iyy": SLUGFT2_KGM2, "ixz": SLUGFT2_KGM2,
    "izz": SLUGFT2_KGM2, "ixy": SLUGFT2_KGM2, "iyz": SLUGFT2_KGM2,
    "cg_offset_y": FT_M, "cg_offset_z": FT_M, "aft_end": FT_M, "aft_radius": FT_M,
    "forward_end": FT_M, "bore_radius": FT_M,
    "l1": FT_M, "shoe_spacing": FT_M, "l30": FT_M, "phase1_travel": FT_M,
    "spin": 1.0, "q0": 1.0, "r0": 1.0, "dx0": FT_M, "u1": FT_M, "mu": 1.0,
}
_MASS_EXTRA = ("izz", "ixy", "iyz", "cg_offset_y", "cg_offset_z")
_SECTIONS = {
    "upper": ("mass", "ixx", "iyy", "ixz") + _MASS_EXTRA + ("aft_end", "aft_radius"),
    "lower": ("mass", "ixx", "iyy", "ixz") + _MASS_EXTRA + ("forward_end", "bore_radius"),
    "guide": ("l1", "shoe_spacing", "l30", "phase1_travel"),
    "conditions": ("spin", "q0", "r0", "dx0", "u1", "mu"),
}
_OPTIONAL = {(sec, f) for sec in ("upper", "lower") for f in _SECTIONS[sec][3:]}


def vehicle_from_dict(data: dict, source: str = "vehicle") -> Vehicle:
    """Build a :class:`Vehicle` from the parsed TOML structure (see module docs)."""
    units = data.get("units")
    if units not in ("US", "SI"):
        raise InputError("units", units, 'must be "US" (slug, ft, s) or "SI" (kg, m, s)')
    unknown = set(data) - {"units", "name", *_SECTIONS}
    if unknown:
        key = sorted(unknown)[0]
        raise InputError(key, data[key], f"unknown entry; allowed sections: {', '.join(_SECTIONS)}")
    parts = {}
    for section, fields in _SECTIONS.items():
        table = data.get(section)
        if not isinstance(table, dict):
            raise InputError(section, table, "missing table [" + section + "]")
        extra = set(table) - set(fields)
        if extra:
            key = sorted(extra)[0]
            raise InputError(f"{section}.{key}", table[key],
                             f"unknown field; allowed: {', '.join(fields)}")
        values = {}
        for f in fields:
            if f not in table:
                if (section, f) in _OPTIONAL:
                    continue
                raise InputError(f"{section}.{f}", None, "is required")
            value = table[f]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{section}.{f}", value, "must be a number")
            values[f] = value / _SI_FACTOR[f] if units == "SI" else float(value)
        parts[section] = values
    return Vehicle(
        upper=Stage(name="upper", **parts["upper"]),
        lower=Stage(name="lower", **parts["lower"]),
        guide=GuideGeometry(**parts["guide"]),
        conditions=SeparationConditions(**parts["conditions"]),
        name=str(data.get("name", source)),
    )


def load_vehicle(path: str | Path) -> Vehicle:
    """Read a vehicle TOML file (see the module docstring for the layout)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("vehicle", str(path), "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError("vehicle", str(path), f"is not valid TOML ({exc})") from None
    return vehicle_from_dict(data, source=path.stem)
