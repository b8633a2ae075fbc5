"""Sampling: the one owner of "rows of inputs -> kernel parameters -> results".

Contract
1. A *slot* is one dispersable input (:mod:`.slots`: ``SLOT_TABLE``, one row per input
   column); a *dispersion* turns a slot's uniform variate into a value (:mod:`.dispersions`;
   the defaults with their rationale :mod:`.defaults`, files :mod:`.files`).
2. A *row of inputs* is one case: the columns :data:`INPUT_COLUMNS` of a sample k, drawn from
   ``default_rng([seed, k])`` whatever the chunking (:mod:`.rows`), or of given variates (a
   Sobol design).
3. A row is valid exactly when :class:`~stagesep_core.inputs.vehicle.Vehicle` would accept
   it (:func:`validity`: status 90 and the reason, in US and SI, otherwise).
4. A valid row is packed for its model: kernel parameters (:func:`kernel_params`) for the
   batch engine, the vehicle of the row (:func:`sample_vehicle`) case by case; what a model
   reads (attitudes or the pitch-plane product) comes from the model table.
5. Rows run in blocks (:func:`run_rows`, :func:`run_block`, :func:`run_design`): the only
   place rows meet the engine.  Monte Carlo, one-at-a-time, Sobol, robust tuning and the
   clearance charts all run through it.
"""

from .blocks import BASIC_COLUMNS, run_block, run_design, run_rows, run_vehicles
from .defaults import (DEFAULT_DISPERSIONS_TOML, PRODUCT_TILT_SIGMA_RAD, SEPARATION_SIGMAS,
                       default_dispersions, separation_dispersions)
from .dispersions import Dispersion, as_dispersion, check_representable, parse_dispersions
from .files import dispersions_beside, load_dispersions, resolve_dispersions, vehicle_dispersions
from .packing import kernel_columns, kernel_params, sample_vehicle
from .rows import inputs_from_uniforms, nominals, sample_inputs, uniforms
from .slots import (EXACT_ONLY_SLOTS, INPUT_COLUMNS, SEPARATION_SLOTS, SLOT_TABLE, SLOTS,
                    SPRING_DISPERSED, THRUST_DISPERSED, VECTOR_SLOTS, SlotRow, present,
                    separation_check, slot_row)
from .validity import Reason, validity

__all__ = [
    "BASIC_COLUMNS", "run_block", "run_design", "run_rows", "run_vehicles",
    "DEFAULT_DISPERSIONS_TOML", "PRODUCT_TILT_SIGMA_RAD", "SEPARATION_SIGMAS",
    "default_dispersions", "separation_dispersions",
    "Dispersion", "as_dispersion", "check_representable", "parse_dispersions",
    "dispersions_beside", "load_dispersions", "resolve_dispersions", "vehicle_dispersions",
    "kernel_columns", "kernel_params", "sample_vehicle",
    "inputs_from_uniforms", "nominals", "sample_inputs", "uniforms",
    "EXACT_ONLY_SLOTS", "INPUT_COLUMNS", "SEPARATION_SLOTS", "SLOT_TABLE", "SLOTS",
    "SPRING_DISPERSED", "THRUST_DISPERSED", "VECTOR_SLOTS", "SlotRow", "present",
    "separation_check", "slot_row",
    "Reason", "validity",
]
