"""The guide shoes' contact law (issue 27): one force element, plain numbers.

A compliant shoe is a penalty contact with a circular dead band.  ``c`` is the lateral
offset (two components) of the shoe point from its rail line, ``ċ`` its rate in the
rail's (the lower stage's) axes; δ the dead band's radius (the free play), k the
stiffness, c_d the damping:

* |c| ≤ δ: no force;
* beyond δ: F = −(k (|c| − δ) + c_d d|c|/dt) c/|c| on the upper stage at the shoe point
  (the lower stage takes −F there), clipped at 0 so that it never pulls;
* friction μN, N = |F_y| + |F_z| (Eq. 26), along the rail, against the slip.

The law is written once here and used by the compliant phases of the ``exact`` model
(:mod:`.exact_compliant`).  For the step control the law has a *mode*: while a shoe is
``on`` the unclipped law is applied (a smooth right-hand side), while ``off`` none; the
switching function :func:`contact_switch` ``= min(k (|c| − δ), f)`` (f the unclipped
magnitude) crosses 0 exactly where the clipped law switches (|c| = δ, or the clip's
zero), so an integrator that stops there and flips the mode integrates the clipped law
without ever stepping across its corners.  Units: lb, ft, s.
"""

from __future__ import annotations

import math

from .._jit import njit

__all__ = ["ON", "OFF", "CLIPPED", "contact_force", "contact_switch", "penetration",
           "elastic_energy", "critical_damping"]

#: Mode of a shoe: the unclipped law applied (on), no force (off), or the clipped law as
#: it stands (no mode: for a caller that does not stop at the switches).
ON, OFF, CLIPPED = 1.0, -1.0, 0.0


@njit
def _unclipped(cy, cz, dcy, dcz, delta, k, c_d):
    """(|c|, d|c|/dt, f = k (|c| − δ) + c_d d|c|/dt) of the offset c and its rate."""
    r = math.sqrt(cy * cy + cz * cz)
    if r > 0.0:
        rate = (cy * dcy + cz * dcz) / r
    else:                              # at the centre |c| grows at |ċ|
        rate = math.sqrt(dcy * dcy + dcz * dcz)
    return r, rate, k * (r - delta) + c_d * rate


@njit
def contact_force(cy, cz, dcy, dcz, delta, k, c_d, mode):
    """Contact force on the upper stage at the shoe point, (F_y, F_z), lb.

    ``mode``: :data:`ON` applies the unclipped law −f c/|c| (a smooth continuation past
    the switches, for an integrator that stops at them), :data:`OFF` no force,
    :data:`CLIPPED` the law itself (0 within the dead band or where f < 0).
    """
    if mode == OFF:
        return 0.0, 0.0
    r, _, f = _unclipped(cy, cz, dcy, dcz, delta, k, c_d)
    if mode == CLIPPED and (r <= delta or f <= 0.0):
        return 0.0, 0.0
    if r == 0.0:
        return 0.0, 0.0
    return -f * cy / r, -f * cz / r


@njit
def contact_switch(cy, cz, dcy, dcz, delta, k, c_d):
    """min(k (|c| − δ), f), lb: > 0 exactly where the clipped law pushes."""
    r, _, f = _unclipped(cy, cz, dcy, dcz, delta, k, c_d)
    return min(k * (r - delta), f)


@njit
def penetration(cy, cz, delta):
    """|c| − δ, ft: the shoe's penetration beyond its free play (negative: in the play)."""
    return math.sqrt(cy * cy + cz * cz) - delta


@njit
def elastic_energy(cy, cz, delta, k):
    """Stored elastic energy ½ k (|c| − δ)² of a shoe beyond its play (0 within), ft lb."""
    pen = penetration(cy, cz, delta)
    return 0.5 * k * pen * pen if pen > 0.0 else 0.0


@njit
def critical_damping(k, m12):
    """2 √(k m12), lb s/ft: ζ = 1 for the reduced mass m12 on the stiffness k."""
    return 2.0 * math.sqrt(k * m12)
