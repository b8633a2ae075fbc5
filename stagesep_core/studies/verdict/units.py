"""The units of a verdict's numbers: labels and units of keys, a verdict in US or SI."""

from __future__ import annotations

import dataclasses

from ...inputs import units
from ...inputs.units import HEADLINE_QUANTITY, check_system, factor, headline_unit
from ...models.headline import HEADLINE_UNITS

__all__ = ["label_and_unit", "label_unit", "in_units"]


def label_and_unit(key: str) -> tuple:
    """(label, unit) of an output key: :data:`HEADLINE_UNITS`, else from the
    key's name (``clearance_min_ft`` -> ``("clearance min", "ft")``)."""
    if key in HEADLINE_UNITS:
        return HEADLINE_UNITS[key]
    suffix, quantity = units.unit_suffix(key)      # the one table of unit suffixes
    if quantity is None:
        return key.replace("_", " "), ""
    return key[: -len(suffix)].replace("_", " "), units.unit(quantity, "US")



def label_unit(key: str, system: str) -> tuple:
    """(label, unit) of a key in ``system``."""
    label, unit = label_and_unit(key)
    if system == "SI" and key in HEADLINE_QUANTITY:
        unit = headline_unit(key, "SI")
    return label, unit


def in_units(v, system: str):
    """``v`` with each row's values (limit, nominal, margins, bound, scatter) in ``system``."""
    system = check_system(system.upper())

    def scale(key):
        f = (factor(HEADLINE_QUANTITY[key], system) / factor(HEADLINE_QUANTITY[key], v.units)
             if key in HEADLINE_QUANTITY else 1.0)
        return lambda x: None if x is None else x * f

    rows = []
    for r in v.rows:
        f = scale(r.key)
        st = r.statistics
        if st is not None:
            st = dataclasses.replace(st, value=f(st.value), margin=f(st.margin),
                                     scatter=tuple(f(x) for x in st.scatter))
        rows.append(dataclasses.replace(r, limit=f(r.limit), nominal=f(r.nominal),
                                        margin=f(r.margin), statistics=st))
    return dataclasses.replace(v, rows=rows, units=system)
