"""The state of the combined vehicle at staging (from a trajectory), its JSON form, and the
vehicle with those conditions.  No RocketPy here: the CLI reads a state file without the extra.

A staging state is kept as the trajectory gives it: SI units, RocketPy's inertial frame
(x east, y north, z up) and body frame (z to the nose); :func:`at_staging` turns it into this
project's axes and units (frames: :mod:`.frames`, docs/trajectory.md).  JSON form (every key
required, numbers finite)::

    {"format": "stagesep-staging-state", "version": 1,
     "time_s": 3.0, "position_m": [x, y, z], "velocity_m_s": [vx, vy, vz],
     "quaternion": [e0, e1, e2, e3], "body_rates_rad_s": [w1, w2, w3],
     "roll_offset_deg": 0.0, "dynamic_pressure_pa": 7.4e4, "mach": 1.06,
     "source": "RocketPy 1.13.0 Flight"}
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs.parameters import FT_M, InputError
from .frames import quat_normalized, quat_to_matrix, to_project_body

__all__ = ["StagingState", "FORMAT", "VERSION", "read_staging_state", "at_staging",
           "staged_vehicle", "add_staging_state_option", "STATE_FLAGS", "SET_FORMAT",
           "write_staging_states", "read_staging_states"]

FORMAT = "stagesep-staging-state"
VERSION = 1
#: key -> number of components (1: a number)
_KEYS = {"time_s": 1, "position_m": 3, "velocity_m_s": 3, "quaternion": 4,
         "body_rates_rad_s": 3, "roll_offset_deg": 1, "dynamic_pressure_pa": 1, "mach": 1}
#: keys that must not be negative
_NON_NEGATIVE = ("time_s", "dynamic_pressure_pa", "mach")


def _number(key: str, value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{where}{key}", value, "must be a number")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"{where}{key}", value, "must be a finite number")
    return x


def _checked(key: str, value, where: str = ""):
    n = _KEYS[key]
    if n == 1:
        x = _number(key, value, where)
        if key in _NON_NEGATIVE and x < 0.0:
            raise InputError(f"{where}{key}", value, "must be >= 0")
        return x
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != n:
        raise InputError(f"{where}{key}", value, f"must be a list of {n} numbers")
    return tuple(_number(f"{key}[{i}]", v, where) for i, v in enumerate(value))


@dataclass(frozen=True)
class StagingState:
    """The combined vehicle at the staging time, as a RocketPy flight gives it (SI).

    Parameters
    ----------
    time_s : float
        Staging time on the flight's clock, s.
    position_m : 3 floats
        The combined vehicle's c.g., inertial (x east, y north, z up), m.
    velocity_m_s : 3 floats
        Its velocity, inertial, m/s.
    quaternion : 4 floats
        Attitude, scalar first, body (RocketPy axes) to inertial; normalized on reading.
    body_rates_rad_s : 3 floats
        ``(w1, w2, w3)`` in RocketPy body axes, rad/s (``w3``: roll, the spin).
    roll_offset_deg : float
        Angle from RocketPy's body x axis to this project's y axis, about the roll axis, deg.
    dynamic_pressure_pa, mach : float
        At staging (recorded for studies with aerodynamics; the separation models have none).
    source : str
        Where the state came from (free text).
    """

    time_s: float
    position_m: tuple
    velocity_m_s: tuple
    quaternion: tuple
    body_rates_rad_s: tuple
    roll_offset_deg: float = 0.0
    dynamic_pressure_pa: float = 0.0
    mach: float = 0.0
    source: str = field(default="", compare=False)

    def __post_init__(self):
        for key in _KEYS:
            object.__setattr__(self, key, _checked(key, getattr(self, key)))
        unit = quat_normalized(self.quaternion)
        if abs(float(np.linalg.norm(self.quaternion)) - 1.0) > 4e-16:    # a unit one is kept as
            object.__setattr__(self, "quaternion", tuple(float(x) for x in unit))   # read
        else:
            object.__setattr__(self, "quaternion", tuple(float(x) for x in self.quaternion))
        if abs(self.roll_offset_deg) > 360.0:
            raise InputError("roll_offset_deg", self.roll_offset_deg, "must be in [-360, 360] deg")
        if not isinstance(self.source, str):
            raise InputError("source", self.source, "must be a string")

    # --- derived, in the project's axes -------------------------------------------
    @property
    def body_rates_project(self) -> np.ndarray:
        """``(p, q, r)``: the body rates in this project's axes, rad/s."""
        return to_project_body(self.body_rates_rad_s, self.roll_offset_deg)

    @property
    def body_to_inertial(self) -> np.ndarray:
        """``K``: RocketPy body components -> inertial (3 × 3)."""
        return quat_to_matrix(self.quaternion)

    @property
    def forward_speed_m_s(self) -> float:
        """The velocity's component along the longitudinal axis (body z), m/s."""
        return float((self.body_to_inertial.T @ np.asarray(self.velocity_m_s))[2])

    @property
    def speed_m_s(self) -> float:
        """|velocity|, m/s."""
        return float(np.linalg.norm(self.velocity_m_s))

    # --- JSON -------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The JSON form (module docstring)."""
        out = {"format": FORMAT, "version": VERSION}
        for key in _KEYS:
            v = getattr(self, key)
            out[key] = list(v) if isinstance(v, tuple) else v
        out["source"] = self.source
        return out

    def to_json(self, path=None) -> str:
        """The JSON text; written to ``path`` too when given."""
        text = json.dumps(self.to_dict(), indent=1)
        if path is not None:
            Path(path).write_text(text + "\n", encoding="utf-8")
        return text

    @classmethod
    def from_dict(cls, data, where: str = "") -> "StagingState":
        """From the JSON form; a missing or bad key is an :class:`InputError` naming it
        (``where``: a prefix for the names, e.g. the file's)."""
        if not isinstance(data, dict):
            raise InputError(f"{where}staging state", type(data).__name__, "must be a JSON object")
        if data.get("format") != FORMAT:
            raise InputError(f"{where}format", data.get("format"), f"must be {FORMAT!r}")
        if data.get("version") != VERSION:
            raise InputError(f"{where}version", data.get("version"), f"must be {VERSION}")
        unknown = sorted(set(data) - set(_KEYS) - {"format", "version", "source"})
        if unknown:
            raise InputError(f"{where}{unknown[0]}", data[unknown[0]],
                             "unknown key; allowed: " + ", ".join(_KEYS) + ", source")
        for key in _KEYS:
            if key not in data:
                raise InputError(f"{where}{key}", None, "missing from the staging state")
        values = {key: _checked(key, data[key], where) for key in _KEYS}
        try:
            quat_normalized(values["quaternion"])
        except InputError as exc:
            raise InputError(f"{where}quaternion", data["quaternion"], exc.allowed) from None
        return cls(**values, source=str(data.get("source", "")))


#: a set of staging states (one per flight of a trajectory Monte Carlo), in one file
SET_FORMAT = "stagesep-staging-states"


def write_staging_states(states, path=None) -> str:
    """The JSON text of a set of staging states, ``{"format": "stagesep-staging-states",
    "version": 1, "states": [each state's JSON form]}``, written to ``path`` if given: the
    rows a Monte Carlo would draw whole (each flight's spin, rates and speed together)."""
    states = list(states)
    for i, s in enumerate(states):
        if not isinstance(s, StagingState):
            raise InputError(f"states[{i}]", type(s).__name__, "must be a StagingState")
    if not states:
        raise InputError("states", [], "must hold at least one staging state")
    text = json.dumps({"format": SET_FORMAT, "version": VERSION,
                       "states": [s.to_dict() for s in states]}, indent=1)
    if path is not None:
        Path(path).write_text(text + "\n", encoding="utf-8")
    return text


def _read_json(path, flag: str):
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(flag, str(path), "file not found") from None
    except UnicodeDecodeError:
        raise InputError(flag, str(path), "not UTF-8 text (a JSON file?)") from None
    except OSError as exc:
        raise InputError(flag, str(path), f"cannot be read ({exc.strerror})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(flag, str(path),
                         f"not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None


def read_staging_states(path) -> list:
    """The set of staging states of :func:`write_staging_states`; a bad one is an InputError
    naming it (``FILE: states[3].mach``)."""
    data = _read_json(path, "staging states")
    name = Path(path).name
    if not isinstance(data, dict) or data.get("format") != SET_FORMAT:
        raise InputError(f"{name}: format", data.get("format") if isinstance(data, dict) else data,
                         f"must be {SET_FORMAT!r}")
    if data.get("version") != VERSION:
        raise InputError(f"{name}: version", data.get("version"), f"must be {VERSION}")
    states = data.get("states")
    if not isinstance(states, list) or not states:
        raise InputError(f"{name}: states", states, "must be a non-empty list of staging states")
    return [StagingState.from_dict(s, where=f"{name}: states[{i}].") for i, s in enumerate(states)]


def read_staging_state(path) -> StagingState:
    """A staging state from its JSON file (:meth:`StagingState.to_json`); a missing, unreadable
    or malformed file, or a bad key, is an :class:`InputError` naming ``--staging-state`` or the key."""
    data = _read_json(path, "--staging-state")
    return StagingState.from_dict(data, where=f"{Path(path).name}: ")


def at_staging(vehicle, state: StagingState):
    """The vehicle with the conditions at staging from ``state``: spin p0 and the transverse
    rates (q0, r0) in this project's axes (:func:`.frames.to_project_body`), and the upper
    stage's forward speed u1 = the combined vehicle's forward speed + (m2 / m_t) Δẋ0 (its share
    of the initial separation velocity; the system c.g. keeps the combined vehicle's speed).
    The dynamic pressure and Mach stay in the state (the separation models have no
    aerodynamics).  An InputError names the state's value if the project refuses it (spin
    must be > 0: a vehicle spinning the other way is the mirror image, roll_offset does not
    change the sign)."""
    p, q, r = state.body_rates_project
    if not p > 0.0:
        raise InputError("staging state body_rates_rad_s[2] (w3, the spin)", p,
                         "must be > 0 rad/s (this project's spin p0 is positive)")
    share = vehicle.lower.mass / (vehicle.upper.mass + vehicle.lower.mass)
    u1 = state.forward_speed_m_s / FT_M + share * vehicle.conditions.dx0
    if u1 < 0.0:
        raise InputError("staging state velocity_m_s", list(state.velocity_m_s),
                         "must have a forward component along the body axis (u1 >= 0)")
    return vehicle.replace(spin=float(p), q0=float(q), r0=float(r), u1=float(u1))


#: the vehicle flags a staging state sets (given both ways: refused)
STATE_FLAGS = ("--spin", "--q0", "--r0", "--u1")


def staged_vehicle(vehicle, args):
    """The CLI's vehicle with ``--staging-state`` applied (``vehicle`` itself without it);
    one of :data:`STATE_FLAGS` given too is refused, naming it."""
    path = getattr(args, "staging_state", None)
    if path is None:
        return vehicle
    for flag in STATE_FLAGS:
        if getattr(args, flag[2:].replace("-", "_"), None) is not None:
            raise InputError(flag, getattr(args, flag[2:].replace("-", "_")),
                             "cannot be combined with --staging-state (the state sets it)")
    return at_staging(vehicle, read_staging_state(path))


def add_staging_state_option(parser) -> None:
    """``--staging-state FILE.json`` (``run``, ``check``)."""
    parser.add_argument("--staging-state", metavar="FILE.json", default=None,
                        help="the conditions at staging (spin, q0, r0, u1) from a trajectory: a "
                             "file of stagesep_core.trajectory.staging_state(...).to_json() "
                             "(docs/trajectory.md); RocketPy is not needed to read it")
