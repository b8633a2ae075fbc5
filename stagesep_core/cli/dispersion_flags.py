"""A vehicle flag and a dispersion of the same parameter (``--mu 1.5`` with
``mu = { dist = "uniform", low = 0.05, high = 0.15 }``): the flag is honoured or refused.

A dispersion relative to the nominal (``normal`` without ``mean``, ``fixed``
without ``value``) centres on the flag's value already.  An absolute one would
silently ignore the flag: a default one (``uniform`` of the defaults) is moved
with the flag, keeping its width about the nominal; one from a ``--dispersions``
file is refused, naming both.
"""

from __future__ import annotations

import dataclasses

from ..inputs import parameters as reg
from ..inputs.vehicle import InputError
from ..studies.sampling import default_dispersions, vehicle_dispersions
from .common import VEHICLE_FLAGS, flag_value, study_units

__all__ = ["add_dispersions_option", "centre_on_flags", "dispersions_of"]


def dispersions_of(args, vehicle) -> dict:
    """The dispersions a command runs: ``--dispersions``, else the vehicle file's
    ``[dispersions]``, else ``<stem>-dispersions.toml`` beside it, else the defaults of
    ``args.model`` for ``vehicle``; the vehicle flags then centre them
    (:func:`centre_on_flags`)."""
    own = vehicle_dispersions(args.dispersions, getattr(args, "vehicle", None), study_units(args))
    return centre_on_flags(args, default_dispersions(args.model, vehicle) if own is None
                           else own, own is None)


def _absolute(d) -> bool:
    return (d.dist == "uniform" or (d.dist == "normal" and d.mean is not None)
            or (d.dist == "fixed" and d.value is not None))


def centre_on_flags(args, dispersions: dict, defaults: bool) -> dict:
    """``dispersions`` with every absolute dispersion of a flag's parameter moved onto
    the flag (``defaults``: they are the built-in ones) or refused (a file's)."""
    out = dict(dispersions)
    system = study_units(args)
    for flag, name in VEHICLE_FLAGS.items():
        text = getattr(args, flag[2:].replace("-", "_"), None)
        p = reg.get(name)
        d = out.get(p.name)
        if text is None or d is None or not _absolute(d):
            continue
        value, converted = flag_value(flag, text, system)   # core units, whatever the flag's
        if not converted:
            text = value                                     # a plain number: shown as one
        if not defaults or d.dist != "uniform":
            raise InputError(flag, text, f"conflicts with the dispersion {p.name} = "
                             f"{{ dist = \"{d.dist}\", ... }} of --dispersions, whose values do "
                             "not depend on the nominal; drop the flag, or make the dispersion "
                             "relative (normal without mean, fixed without value)")
        # the default scatter keeps its width about the nominal it was written for
        shift = float(value) - p.default
        low, high = max(p.low, d.low + shift), min(p.high, d.high + shift)
        if not low < high:
            raise InputError(flag, text, f"leaves no room for the default dispersion of "
                             f"{p.name} (uniform {d.low:g}-{d.high:g} about {p.default:g})")
        out[p.name] = dataclasses.replace(d, low=low, high=high)
    return out


def add_dispersions_option(p, defaults: str = "those of stagesep montecarlo --help") -> None:
    """``--dispersions FILE.toml`` with the precedence :func:`dispersions_of` applies."""
    p.add_argument("--dispersions", metavar="FILE.toml",
                   help="dispersions (default: the vehicle file's [dispersions], else "
                        f"<stem>-dispersions.toml beside it, else {defaults})")
