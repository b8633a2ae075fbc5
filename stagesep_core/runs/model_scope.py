"""Which vehicles a model can take, said before a notebook runs it (issue 14, item 6).

Longren's reduced models (``longren``, ``corrected``) have axisymmetric stages on
their geometric axes with the only product of inertia ``lower.ixz`` (assumptions
1-2); a vehicle file with the exact model's further mass properties is refused by
them (:func:`stagesep_core.models.params.check_reduced`).  A notebook comparing
models asks :func:`model_refusal` first and says why a comparison is left out,
instead of dying on the InputError.
"""

from __future__ import annotations

from ..models.params import check_reduced, params_from_vehicle
from ..models.table import MODEL_TABLE, model_entry
from ..inputs.vehicle import InputError

__all__ = ["REDUCED_MODELS", "model_refusal", "admitted_values"]

#: Models with Longren's assumptions 1-2 on the mass properties (from the model table: those
#: that do not track the stages' attitudes).
REDUCED_MODELS = tuple(m.name for m in MODEL_TABLE if not m.attitudes)


def model_refusal(vehicles, model: str) -> str:
    """Why ``model`` cannot take one of ``vehicles`` ('' when it takes them all), as a
    sentence (it ends with a full stop).

    Parameters
    ----------
    vehicles : iterable of Vehicle
    model : str
        A model name (``exact`` takes every valid vehicle).
    """
    entry = model_entry(model)
    for v in vehicles:
        # one line, not check_reduced's whole list of keys
        if v.has_separation_system and not entry.separation_system:
            return (f"{v.name} has a separation system (springs or thrust tables), which the "
                    f"reduced model {model} does not carry (in Longren's equations the shoes "
                    "are the only forces between the stages).")
        if entry.attitudes:
            continue
        try:
            check_reduced(params_from_vehicle(v), model)
        except InputError as exc:
            return f"{v.name}: {str(exc).rstrip('.')}."
    return ""


def admitted_values(vehicle, name: str, values) -> tuple:
    """The values of parameter ``name`` the vehicle admits, and why the others are not.

    A scan of, e.g., the shoe spacing moves the rails' end; a vehicle with clearance
    geometry admits only spacings whose rails still end on the lower stage with the
    aft end in the bore (:class:`~stagesep_core.inputs.vehicle.Vehicle` refuses the others).

    Returns
    -------
    (kept, reason) : (list of float, str)
        The admitted values in order; '' or the first refused value's InputError text.
    """
    kept, reason = [], ""
    for x in values:
        try:
            vehicle.replace(**{name: float(x)})
        except InputError as exc:
            reason = reason or f"{name} = {float(x):g}: {exc}"
            continue
        kept.append(float(x))
    return kept, reason
