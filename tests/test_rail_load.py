"""The rail load of a lateral c.g. offset, derived and checked against the exact model.

A lower-stage c.g. offset e (z) gives the combined vehicle, about its c.g., the product
I_xz = m12 L e (L = l1 + l30, the axial distance of the two c.g.s at t = 0), so its
principal axis tilts by theta = m12 L e / (I_yyT - I_xxT) (Eqs. 5, 7). Spinning steadily
about that axis (r0 = -p theta, q0 = 0), the upper c.g. circles it at the radius
(m2/M) (e - theta L), and the rails carry its centripetal force

    F = m12 e p^2 (I_yy1 + I_yy2 - I_xxT) / (I_yyT - I_xxT),

not m12 e p^2: Scanner 49.7 lb per 0.01 ft, 2.43 times less than 120.9 lb.
"""

from __future__ import annotations

import dataclasses

import pytest

from stagesep_core import scanner, simulate


def test_offset_rail_load_is_the_tilted_axis_centripetal_force():
    v = scanner(1)
    u, lo, g, c = v.upper, v.lower, v.guide, v.conditions
    e = 0.01
    m12 = u.mass * lo.mass / (u.mass + lo.mass)
    L = g.l1 + g.l30
    iyyt = u.iyy + lo.iyy + m12 * L * L                     # Eq. (5) at s = 0
    ixxt = u.ixx + lo.ixx                                    # Eq. (7)
    theta = m12 * L * e / (iyyt - ixxt)
    w = v.replace(lower=dataclasses.replace(lo, ixz=0.0, cg_offset_z=e), mu=0.0, q0=0.0,
                  r0=-c.spin * theta)
    res = simulate(w, model="exact", free_flight_time=0.0)
    load = m12 * e * c.spin ** 2 * (u.iyy + lo.iyy - ixxt) / (iyyt - ixxt)
    assert res.f1[0] + res.f2[0] == pytest.approx(load, rel=1e-6)
    assert load == pytest.approx(49.67, abs=0.01)
    assert m12 * e * c.spin ** 2 / load == pytest.approx(2.43, abs=0.01)   # the old text's 120 lb
