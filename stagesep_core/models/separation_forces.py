"""Separation forces (issue 16): the force elements, registered once, applied in every frame.

A force element is its own module (:mod:`.force_springs`, :mod:`.force_thrust`) with one
kernel ``act(t, P, kin, acc)`` that says what acts through the primitives of
:mod:`.force_frames`; :data:`ELEMENTS` registers it and :func:`act_all` applies every
registered element.  The frames are the shoes on the rails (:func:`rail_forces`, phases 1-2)
and free flight (:func:`free_forces`): each fills its kinematics, lets the elements act and
returns what its equations need.  The parameters' layout is :mod:`.params`.

Adding an element: its module, and its line in :data:`ELEMENTS` and :func:`act_all`
(``docs/architecture.md``, "Add a force element").

numba's disk cache (``cache=True``) keys a kernel on its own file only: a kernel whose callee
in another file (an element, a :mod:`.params` constant) changed keeps its old machine code
until its own file changes or the ``__pycache__`` files are removed (``*.nbi``, ``*.nbc``).

Units slug, ft, s, lb, rad.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from . import force_frames, force_springs, force_thrust
from .force_frames import FREE_OUT, KIN, RAIL_OUT, free_frame, rails_frame
from .force_springs import (SPRING_SIDE0, full_stroke_work, spring_end, spring_extension,  # noqa: F401
                            spring_force, spring_point, spring_potential, springs_work)
from .force_thrust import (next_knot, thrust_direction, thrust_magnitude,  # noqa: F401
                           thrust_point)

__all__ = ["ELEMENTS", "SOURCES", "act_all", "rail_forces", "free_forces", "spring_force",
           "spring_point", "spring_end", "spring_potential", "spring_extension",
           "thrust_magnitude", "thrust_direction", "thrust_point", "next_knot", "springs_work",
           "full_stroke_work"]

#: The registered force elements, in the order they act (the order of the sums).
ELEMENTS = (force_springs, force_thrust)
#: The modules whose code the separation forces run (the batch engine's cache key).
SOURCES = (force_frames,) + ELEMENTS


@njit
def act_all(t, P, kin, acc):
    """Every registered element (:data:`ELEMENTS`) acting in the frame ``kin``."""
    force_springs.act(t, P, kin, acc)
    force_thrust.act(t, P, kin, acc)


@njit
def rail_forces(t, wk, c, rx, ry, rz, hx, hy, hz, nx, nz, s, m1, mt, P, out):
    """Separation forces on the shoes-on-rails phases (C_rel row-major at wk[c:c+9]).

    Fills ``out`` (lower-stage axes; :data:`.force_frames.RAIL_OUT`): [0:3] the resultant
    external force F_tot; [3:9] the generalized forces of the relative speeds r = [ω2, ṡ, β̇,
    γ̇] after the momentum rows are eliminated, Q_r − (m1/m_t) J_vᵀ F_tot (J_v: the upper
    c.g.'s partial velocities); [9:12] the applied force on the upper stage and [12:15] its
    moment about the upper c.g. (the shoe forces carry the rest); [15:15+n_springs] each
    spring's bearing-point station along x̂2 minus l30.  ρ = (rx, ry, rz) is the upper c.g.
    from the lower one, h = (hx, hy, hz) from the rear shoe (the joint), n = (nx, 0, nz) the
    γ axis.
    """
    for i in range(RAIL_OUT.stations):
        out[i] = 0.0
    kin = np.empty(len(KIN))
    rails_frame(wk, c, rx, ry, rz, hx, hy, hz, nx, nz, s, kin)
    act_all(t, P, kin, out)
    # eliminate the momentum rows: − (m1/m_t) J_vᵀ F_tot
    share = m1 / mt
    f, g = RAIL_OUT.force_total, RAIL_OUT.generalized
    fx, fy, fz = out[f], out[f + 1], out[f + 2]
    out[g] -= share * (ry * fz - rz * fy)
    out[g + 1] -= share * (rz * fx - rx * fz)
    out[g + 2] -= share * (rx * fy - ry * fx)
    out[g + 3] -= share * fx
    out[g + 4] -= share * (hz * fx - hx * fz)
    out[g + 5] -= share * (nx * (hy * fz - hz * fy) + nz * (hx * fy - hy * fx))


@njit
def free_forces(t, z, P, fo):
    """Separation forces in free flight, from the free-flight state ``z``.

    Fills ``fo`` (:data:`.force_frames.FREE_OUT`): [0:3] the force on the upper stage and
    [3:6] its moment about the upper c.g. (upper axes); [6:9], [9:12] the same for the lower
    stage (lower axes); [12:12+n_springs] each spring's bearing-point station along x̂2 from
    the lower c.g., minus l30 (its extension is this less l1 + station).
    """
    for i in range(FREE_OUT.stations):
        fo[i] = 0.0
    kin = np.empty(len(KIN))
    free_frame(z, kin)
    act_all(t, P, kin, fo)
