"""A small two-stage rocket in RocketPy for notebook 07 and the tests: the combined vehicle
(booster burning, canted fins to spin it up) and the upper stage alone (unpowered, with fins
of its own so that its continued flight is statically stable), both with the mass properties
of a stagesep :class:`~stagesep_core.inputs.vehicle.Vehicle` at staging
(:func:`.handover.rocketpy_mass_properties`).  Needs the extra ``stagesep[trajectory]``.

ILLUSTRATIVE NUMBERS: a plausible layout around examples/kestrel.toml (radius, lengths, fins,
drag coefficients, the motor's thrust and propellant), not the data of any real rocket.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..inputs.parameters import InputError
from .handover import rocketpy_mass_properties

__all__ = ["ExampleRockets", "example_rockets", "standard_environment"]

#: body radius, m; the upper stage's length and its c.g. above its aft end, m; nose length, m
RADIUS = 0.08
UPPER_LENGTH = 1.5
UPPER_CG_ABOVE_AFT = 0.6
NOSE_LENGTH = 0.4
#: the booster's thrust curve (s, N) and propellant, kg; the booster's dry part of the motor, kg
THRUST = ((0.0, 9000.0), (3.8, 7000.0), (4.0, 0.0))
PROPELLANT_KG = 30.0
MOTOR_DRY_KG = 2.0
MOTOR_DRY_INERTIA = (0.2, 0.2, 0.01)


@dataclass
class ExampleRockets:
    """The RocketPy objects of the example: ``environment``, ``combined`` (with its motor),
    ``upper`` (with an EmptyMotor), and the booster's ``burn_time`` (s)."""

    environment: object
    combined: object
    upper: object
    burn_time: float


def standard_environment():
    """A RocketPy Environment at sea level with the standard atmosphere (no network)."""
    from . import require_rocketpy

    rp = require_rocketpy()
    env = rp.Environment(latitude=0.0, longitude=0.0, elevation=0.0)
    env.set_atmospheric_model(type="standard_atmosphere")
    return env


def example_rockets(vehicle, *, fin_cant_deg: float = 2.0, upper_fins: bool = True,
                    drag_coefficient: float = 0.4) -> ExampleRockets:
    """The combined vehicle and the upper stage of ``vehicle`` as RocketPy rockets.

    Layout (tail to nose, m): the booster from 0 to the interstage, the upper stage above it
    (length :data:`UPPER_LENGTH`, its c.g. :data:`UPPER_CG_ABOVE_AFT` above its aft end), the
    stages' c.g.s ``l1 + l30`` apart as in the vehicle; four canted fins on the booster spin
    the combined vehicle up; ``upper_fins``: four uncanted fins on the upper stage (without
    them it is statically unstable, its flight needs a bounded ``max_time``).
    """
    from . import require_rocketpy

    rp = require_rocketpy()
    if not -10.0 <= fin_cant_deg <= 10.0:
        raise InputError("fin_cant_deg", fin_cant_deg, "must be in [-10, 10] deg")
    mp = rocketpy_mass_properties(vehicle)
    arm = mp["cg_distance_m"]
    interstage = arm - UPPER_CG_ABOVE_AFT + 1.1      # the booster's c.g. 1.1 m above its tail
    lower_cg, upper_cg = interstage + UPPER_CG_ABOVE_AFT - arm, interstage + UPPER_CG_ABOVE_AFT
    m1, m2 = mp["upper"]["mass_kg"], mp["combined"]["mass_kg"] - mp["upper"]["mass_kg"]
    cg = (m1 * upper_cg + m2 * lower_cg) / (m1 + m2)
    burn = THRUST[-1][0]
    motor = rp.GenericMotor(
        thrust_source=[list(p) for p in THRUST], burn_time=burn, chamber_radius=0.07,
        chamber_height=1.2, chamber_position=0.6, propellant_initial_mass=PROPELLANT_KG,
        nozzle_radius=0.05, dry_mass=MOTOR_DRY_KG, dry_inertia=MOTOR_DRY_INERTIA,
        center_of_dry_mass_position=cg,      # at the vehicle's c.g.: its burnt-out c.g. stays
        coordinate_system_orientation="nozzle_to_combustion_chamber")
    combined = rp.Rocket(radius=RADIUS, mass=mp["combined"]["mass_kg"] - MOTOR_DRY_KG,
                         inertia=tuple(i - d for i, d in zip(mp["combined"]["inertia"],
                                                             MOTOR_DRY_INERTIA)),
                         power_off_drag=drag_coefficient,
                         power_on_drag=drag_coefficient, center_of_mass_without_motor=cg,
                         coordinate_system_orientation="tail_to_nose")
    combined.add_motor(motor, position=0.0)
    combined.add_nose(length=NOSE_LENGTH, kind="vonKarman", position=interstage + UPPER_LENGTH)
    combined.add_trapezoidal_fins(n=4, root_chord=0.25, tip_chord=0.12, span=0.15, position=0.3,
                                  cant_angle=float(fin_cant_deg))
    upper = rp.Rocket(radius=RADIUS, mass=mp["upper"]["mass_kg"], inertia=mp["upper"]["inertia"],
                      power_off_drag=drag_coefficient, power_on_drag=drag_coefficient,
                      center_of_mass_without_motor=UPPER_CG_ABOVE_AFT,
                      coordinate_system_orientation="tail_to_nose")
    upper.add_motor(rp.motors.EmptyMotor(), position=0.0)
    upper.add_nose(length=NOSE_LENGTH, kind="vonKarman", position=UPPER_LENGTH)
    if upper_fins:
        upper.add_trapezoidal_fins(n=4, root_chord=0.2, tip_chord=0.1, span=0.12, position=0.2)
    return ExampleRockets(standard_environment(), combined, upper, burn)

