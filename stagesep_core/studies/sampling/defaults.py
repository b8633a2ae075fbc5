"""The default dispersions, each with its rationale, sized by the vehicle.

:data:`DEFAULT_DISPERSIONS_TOML` is the default set with each choice's rationale (also in
``docs/sweeps.md``); :func:`default_dispersions` sizes it by the vehicle and the model.
"""

from __future__ import annotations

import math
import tomllib

from ...inputs.vehicle import Vehicle, scanner
from .dispersions import Dispersion, parse_dispersions
from .slots import EXACT_ONLY_SLOTS, SEPARATION_SLOTS, VECTOR_SLOTS, present, separation_check

__all__ = ["DEFAULT_DISPERSIONS_TOML", "PRODUCT_TILT_SIGMA_RAD", "SEPARATION_SIGMAS",
           "default_dispersions", "separation_dispersions"]


#: The default dispersions; numbers shown for Scanner case 1 (vehicle-sized entries say so).
DEFAULT_DISPERSIONS_TOML = """\
# stagesep Monte Carlo dispersions (the defaults, valid TOML: copy and edit).  Nominal
# values come from the vehicle.  dist = "normal" (mean = nominal unless given; sigma or
# sigma_pct; optional truncation low/high), "uniform" (low, high) or "fixed" (value).
# Entries marked (sized by the vehicle) show Scanner's numbers; for another vehicle the
# default computes them from that vehicle as stated.  Illustrative engineering choices:
# the paper gives no tolerances.  Numbers are in US units (slug, ft, lb) as here; a file
# may say units = "SI" (kg, m, N) at its top, and a study in SI refuses a file with numbers
# in units that does not say which.

[upper]                   # upper stage, slug, slug ft^2
mass = { dist = "normal", sigma_pct = 1.0 }    # weighed stage: 1 %
ixx  = { dist = "normal", sigma_pct = 3.0 }    # computed/measured inertia: 3 %
iyy  = { dist = "normal", sigma_pct = 3.0 }    # izz (if written) scales with iyy: one rigid body
# exact model only: c.g. offsets from the geometric axis, ft: 0.001 ft (0.3 mm), a tight
# balance tolerance
cg_offset_y = { dist = "normal", sigma = 0.001 }
cg_offset_z = { dist = "normal", sigma = 0.001 }
# exact model only: products of inertia, normal about the vehicle's, sigma = 5e-4 x
# (iyy - ixx) of the upper stage: a 5e-4 rad (0.03 deg) principal-axis tilt (sized by the
# vehicle; Scanner 0.09229 slug ft^2)
ixy = { dist = "normal", sigma = 0.09229 }
ixz = { dist = "normal", sigma = 0.09229 }
iyz = { dist = "normal", sigma = 0.09229 }

[lower]                   # lower stage (the spent booster)
mass = { dist = "normal", sigma_pct = 1.0 }
ixx  = { dist = "normal", sigma_pct = 3.0 }
iyy  = { dist = "normal", sigma_pct = 3.0 }
cg_offset_y = { dist = "normal", sigma = 0.001 }   # exact model only
cg_offset_z = { dist = "normal", sigma = 0.001 }
# The imbalance, the product of inertia (I_xy2, I_xz2) in body axes, as an unknown vector:
# two normal components about 0 with sigma = |I_xz2| sqrt(2/pi), so that its magnitude is
# Rayleigh with mean |I_xz2| (Table 1: 3.4) and its direction uniform (sized by the vehicle;
# Scanner 2.7128).  Exact model only.  The old form, a magnitude and an azimuth (also the
# default of the reduced models, whose azimuth stays at the nominal):
#   ixz = { dist = "normal", sigma_pct = 30.0, low = 0.0 }
#   ixz_direction_deg = { dist = "uniform", low = 0.0, high = 360.0 }
ixy_body = { dist = "normal", mean = 0.0, sigma = 2.7128 }
ixz_body = { dist = "normal", mean = 0.0, sigma = 2.7128 }

[conditions]
# spin 7 %: a fin-spun stage's spin varies widely (the paper stresses it; notebook 3 scans
# +-33 %); 7 % puts +-21 % at 3 sigma
spin = { dist = "normal", sigma_pct = 7.0 }                 # p0, rad/s
dx0  = { dist = "normal", sigma_pct = 5.0, low = 1.0 }      # separation velocity, ft/s
mu   = { dist = "uniform", low = 0.05, high = 0.15 }        # shoe/rail friction (unknown)

[rates]
# Initial rates = the sample's own steady-coning centre (from its sampled mass properties,
# spin and imbalance direction; Scanner: the Eq. (63) centre (0, 0.0285) at the nominal)
# + a nutation vector of amplitude `radius` and phase `phase_deg` measured from the
# imbalance's direction.  radius: mean = the vehicle's own nominal amplitude (its (q0, r0)
# about its own centre; Scanner 0.0495 rad/s, the Eq. (63) radius), 10 % scatter.
phase_deg = { dist = "uniform", low = 0.0, high = 360.0 }
radius    = { dist = "normal", sigma_pct = 10.0, low = 0.0 }

# [separation]: a vehicle with springs or thrust tables (exact model only; Scanner has none)
# gets, for each spring k it has and each table it has (SEPARATION_SIGMAS):
#   spring{k}_force = { dist = "normal", sigma_pct = 3.0, low = 0.0 }   # lb, independent
#   spring{k}_radius = { dist = "normal", sigma = 0.003, low = 0.0 }    # ft
#   spring{k}_azimuth = { dist = "normal", sigma = 0.0087 }              # rad (0.5 deg)
#   lower_thrust_level = { dist = "normal", sigma_pct = 10.0, low = 0.0 }  # also upper_
#   lower_thrust_time_shift = { dist = "normal", sigma = 0.01 }          # s
#   lower_thrust_offset_y = { dist = "normal", sigma = 0.003 }           # ft (and _z)
#   lower_thrust_misalignment_y = { dist = "normal", sigma = 0.0017 }    # rad (0.1 deg; and _z)
"""

#: Scatter of the upper stage's principal-axis tilt behind the default product dispersions, rad.
PRODUCT_TILT_SIGMA_RAD = 5e-4


def default_dispersions(model: str = "exact", vehicle: Vehicle | None = None) -> dict:
    """The default dispersions, ``{slot: Dispersion}``, of :data:`DEFAULT_DISPERSIONS_TOML`
    sized by ``vehicle`` (default Scanner case 1).

    For ``exact``: the imbalance as a vector (sigma = |I_xz2| sqrt(2/pi) per component)
    and the upper stage's products (sigma = 5e-4 (iyy - ixx)).  For the reduced models
    (which carry the product in the pitch plane) the exact-only slots are dropped and the
    imbalance is the old magnitude form, its azimuth at the nominal (see
    :func:`check_representable`).
    """
    out = parse_dispersions(tomllib.loads(DEFAULT_DISPERSIONS_TOML), "defaults")
    v = vehicle or scanner(1)
    if model == "exact":
        sigma = PRODUCT_TILT_SIGMA_RAD * abs(v.upper.iyy - v.upper.ixx)   # tilt ~ I_xz/(I_yy-I_xx)
        for f in ("ixy", "ixz", "iyz"):
            out[f"upper.{f}"] = Dispersion(f"upper.{f}", "normal", sigma=sigma)
        s = math.hypot(v.lower.ixy, v.lower.ixz) * math.sqrt(2.0 / math.pi)  # Rayleigh mean = |I|
        for slot in VECTOR_SLOTS:
            out[slot] = Dispersion(slot, "normal", mean=0.0, sigma=s)
        out.update(separation_dispersions(v))
        return out
    for slot in EXACT_ONLY_SLOTS + VECTOR_SLOTS:
        out.pop(slot, None)
    out["lower.ixz"] = Dispersion("lower.ixz", "normal", sigma_pct=30.0, low=0.0)
    return out


#: Default scatter of a separation system's fields (issue 16 item 4): (kind, sigma) in core
#: units.  Illustrative engineering choices (the paper has no separation system): spring
#: forces 3 % (a matched set), spring position 0.003 ft (1 mm) and 0.5 deg, thrust level
#: 10 % and timing 0.01 s (a tail-off), line of action 0.1 deg and 0.003 ft.
SEPARATION_SIGMAS = {"force": ("sigma_pct", 3.0), "radius": ("sigma", 0.003),
                     "azimuth": ("sigma", math.radians(0.5)), "level": ("sigma_pct", 10.0),
                     "time_shift": ("sigma", 0.01), "offset_y": ("sigma", 0.003),
                     "offset_z": ("sigma", 0.003), "misalignment_y": ("sigma", math.radians(0.1)),
                     "misalignment_z": ("sigma", math.radians(0.1))}

def separation_dispersions(vehicle: Vehicle | None) -> dict:
    """Default dispersions of ``vehicle``'s separation system, ``{slot: Dispersion}`` (empty
    without one): :data:`SEPARATION_SIGMAS` for each of its springs (each force independent)
    and thrust tables; forces, radii and levels truncated at 0 (never negative)."""
    if vehicle is None or not vehicle.has_separation_system:
        return {}
    out = {}
    for slot in SEPARATION_SLOTS:
        if not present(slot, vehicle):
            continue
        field_ = separation_check(slot).split(".", 1)[1]
        kind, sigma = SEPARATION_SIGMAS[field_]
        low = 0.0 if field_ in ("force", "radius", "level") else None
        out[slot] = Dispersion(slot, "normal", low=low, **{kind: sigma})
    return out
