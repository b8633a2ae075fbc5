"""Dispersion files: a dispersions TOML file, a vehicle file's ``[dispersions]`` table, the
file beside a vehicle file; their units (US or SI)."""

from __future__ import annotations

import os
from pathlib import Path

from ...inputs.vehicle import InputError
from .defaults import default_dispersions
from .dispersions import as_dispersion, parse_dispersions
from .slots import SLOT_TABLE

__all__ = ["load_dispersions", "vehicle_dispersions", "dispersions_beside", "resolve_dispersions"]


def dispersions_beside(vehicle_path) -> Path | None:
    """A vehicle's own dispersions: ``<stem>-dispersions.toml`` beside its file, if any."""
    if vehicle_path is None:
        return None
    p = Path(vehicle_path)
    own = p.with_name(f"{p.stem}-dispersions.toml")
    return own if own.is_file() else None


def _si_factor(slot: str) -> float:
    """SI value = core value x this, for the numbers of ``slot``'s dispersion (1: none)."""
    from ...inputs.units import column

    rows = [r for r in SLOT_TABLE if r.slot == slot]
    return column(rows[0].column, "SI")[1] if rows else 1.0


def _first_dimensional(doc: dict) -> str | None:
    """``"upper.cg_offset_y.sigma"``: the first number of ``doc`` that has a unit."""
    for group, table in doc.items():
        for key, spec in (table.items() if isinstance(table, dict) else ()):
            if isinstance(spec, dict) and _si_factor(f"{group}.{key}") != 1.0:
                for k, v in spec.items():
                    if k not in ("dist", "sigma_pct") and isinstance(v, (int, float)) \
                            and not isinstance(v, bool):
                        return f"{group}.{key}.{k}"
    return None


def _to_core(doc: dict, units: str) -> dict:
    """A dispersions table written in ``units`` ("US" or "SI") in the core's units: each
    slot's numbers (not ``sigma_pct``) divided by the SI factor of its column's unit."""
    if units != "SI":
        return doc
    out = {}
    for group, table in doc.items():
        if not isinstance(table, dict):
            out[group] = table
            continue
        out[group] = {}
        for key, spec in table.items():
            f = _si_factor(f"{group}.{key}")
            if isinstance(spec, dict) and f != 1.0:
                spec = {k: (v / f if k not in ("dist", "sigma_pct") and not isinstance(v, bool)
                            and isinstance(v, (int, float)) else v) for k, v in spec.items()}
            out[group][key] = spec
    return out


def vehicle_dispersions(given=None, vehicle_path=None, units: str | None = None) -> dict | None:
    """The dispersions a run uses, ``{slot: Dispersion}`` or None for the defaults.

    Precedence: ``given`` (a file, ``--dispersions``) > the vehicle file's own
    ``[dispersions]`` table (the format of a dispersions file, one sub-table per group,
    in the vehicle file's ``units``) > ``<stem>-dispersions.toml`` beside the vehicle
    file (:func:`dispersions_beside`) > None (:func:`default_dispersions`).  ``units``:
    the study's ("US"/"SI"; default the vehicle file's), for :func:`load_dispersions`.
    """
    if units is None:
        from ...inputs.units import file_system

        units = file_system(vehicle_path) if vehicle_path is not None else "US"
    if given is not None:
        return load_dispersions(given, units)
    if vehicle_path is not None and Path(vehicle_path).is_file():
        from ...inputs.vehicle_io import read_toml

        data = read_toml(vehicle_path, "--vehicle")
        if "dispersions" in data:
            table = data["dispersions"]
            source = f"{vehicle_path}: [dispersions]"
            if not isinstance(table, dict):
                raise InputError(source, table, "must be a table of groups, e.g. "
                                 "[dispersions.conditions]")
            return parse_dispersions(_to_core(table, data.get("units")), source)
    beside = dispersions_beside(vehicle_path)
    return None if beside is None else load_dispersions(beside, units)

def load_dispersions(path, study_units: str = "US") -> dict:
    """Dispersions of a TOML file, ``{slot: Dispersion}`` (see module docs).

    Its numbers are in its own ``units = "US"`` or ``"SI"``; a file without it is in US
    units, and for a study in SI (``study_units``) it is refused when it has a number
    with a unit: read as US it would silently mean other values than an SI user wrote.
    """
    from ...inputs.vehicle_io import read_toml

    doc = dict(read_toml(path, "--dispersions"))
    own = doc.pop("units", None)
    if own is not None and own not in ("US", "SI"):
        raise InputError(f"{path}: units", own, 'must be "US" (slug, ft, lb) or "SI" (kg, m, N)')
    if own is None and study_units == "SI":
        number = _first_dimensional(doc)
        if number is not None:
            raise InputError("--dispersions", str(path), f"gives {number} with a unit but no "
                             'units = "US" or "SI"; the study is in SI: write units = "SI" '
                             '(or "US") at the top of the file')
    return parse_dispersions(_to_core(doc, own or "US"), str(path))


def resolve_dispersions(dispersions, model: str, vehicle=None) -> dict:
    """The one reading of a ``dispersions=`` argument: ``{slot: Dispersion}`` (each entry
    checked as a file's would be), a TOML file name, or None for the defaults of ``model``
    sized by ``vehicle`` (:func:`~.defaults.default_dispersions`)."""
    if dispersions is None:
        return default_dispersions(model, vehicle)
    if isinstance(dispersions, dict):
        return {k: as_dispersion(k, d) for k, d in dispersions.items()}
    if isinstance(dispersions, (str, os.PathLike)):
        return load_dispersions(dispersions)
    raise InputError("dispersions", type(dispersions).__name__,
                     "must be a dict {slot: Dispersion}, a TOML file name or None")
