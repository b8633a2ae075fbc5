"""Vehicle data, the Scanner preset, validation and TOML input."""

import math

import pytest

from stagesep_core import InputError, Stage, eq63_rates, load_vehicle, scanner
from stagesep_core.inputs.vehicle_io import FT_M, SLUG_KG, vehicle_from_dict

DATA = __import__("pathlib").Path(__file__).parent / "data"


def test_scanner_table1_values():
    v = scanner(1)
    assert (v.upper.mass, v.upper.ixx, v.upper.iyy, v.upper.ixz) == (28.53, 9.22, 193.8, 0.0)
    assert (v.lower.mass, v.lower.ixx, v.lower.iyy, v.lower.ixz) == (26.05, 22.73, 1344.0, 3.4)
    assert v.guide.l1 == 2.966 and math.isclose(v.guide.l2, 0.425)
    # Table 1 prints l40 = 12.17, the rounded l30 + spacing.
    assert round(v.guide.l40, 2) == 12.17
    c = v.conditions
    assert (c.spin, c.u1, c.dx0, c.mu, c.q0, c.r0) == (29.8, 7433.0, 20.0, 0.1, 0.0, 0.078)


@pytest.mark.parametrize("case, rates", [(1, (0.0, 0.078)), (2, (-0.0495, 0.0285)), (3, (0.0, -0.021))])
def test_cases_lie_on_eq63_circle(case, rates):
    v = scanner(case)
    assert (v.conditions.q0, v.conditions.r0) == rates
    # Eq. (63): q0² + (r0 − 0.0285)² = 24.5e-4 (to the paper's three digits).
    assert math.isclose(rates[0] ** 2 + (rates[1] - 0.0285) ** 2, 24.5e-4, rel_tol=2e-3)


@pytest.mark.parametrize("phase", [0.0, 37.0, 180.0, 270.0])
def test_eq63_phase_points(phase):
    q0, r0 = eq63_rates(phase)
    assert math.isclose(q0 ** 2 + (r0 - 0.0285) ** 2, 24.5e-4, rel_tol=1e-12)
    assert scanner(phase_deg=phase).conditions.q0 == q0


def test_geometry_follows_spacing():
    v = scanner(1, shoe_spacing=5.082, phase1_travel=3.0)
    assert math.isclose(v.guide.l2, 2.966 - 5.082)          # front shoe ahead of the c.g.
    assert math.isclose(v.guide.rail_end, 9.63 + 5.082 + 3.0)
    assert v.guide.rear_release_travel == 3.0 + 5.082


@pytest.mark.parametrize("changes, name", [
    (dict(spin=0.0), "spin"), (dict(spin=-3.0), "spin"), (dict(dx0=0.0), "dx0"),
    (dict(mu=-0.1), "mu"), (dict(mu=float("nan")), "mu"), (dict(shoe_spacing=0.0), "shoe_spacing"),
    (dict(phase1_travel=-1.0), "phase1_travel"), (dict(q0=float("inf")), "q0"),
    (dict(u1=-5.0), "u1"), (dict(l1=0.0), "l1"), (dict(wobble=1.0), "wobble"),
])
def test_bad_conditions_name_parameter_value_and_range(changes, name):
    with pytest.raises(InputError) as err:
        scanner(1, **changes)
    msg = str(err.value)
    assert msg.startswith(name + " = "), msg
    assert repr(list(changes.values())[0]) in msg
    assert "must" in msg or "allowed" in msg


@pytest.mark.parametrize("kw, fragment", [
    (dict(mass=0.0, ixx=1.0, iyy=1.0), "x.mass = 0.0: must be > 0 slug"),
    (dict(mass=1.0, ixx=-1.0, iyy=1.0), "x.ixx = -1.0"),
    (dict(mass=1.0, ixx=5.0, iyy=2.0), "triangle inequality"),
    (dict(mass=1.0, ixx=1.0, iyy=1.0, ixz=1.5), "positive-definite"),
])
def test_impossible_inertia_rejected(kw, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        Stage(name="x", **kw)


def test_upper_stage_product_of_inertia_only_for_the_exact_model():
    """Longren's assumption 2 binds the reduced models, not the vehicle: the exact model
    takes an upper-stage product of inertia, the reduced ones refuse it by name."""
    import dataclasses

    from stagesep_core import simulate
    v = scanner(1)
    w = v.replace(upper=dataclasses.replace(v.upper, ixz=1.0))
    assert w.upper.ixz == 1.0
    for model in ("longren", "corrected"):
        with pytest.raises(InputError, match=f"upper.ixz.*{model}"):
            simulate(w, model=model)


def test_toml_us_matches_preset():
    v = load_vehicle(DATA / "scanner_us.toml")
    ref = scanner(1)
    assert (v.upper, v.lower, v.guide, v.conditions) == (ref.upper, ref.lower, ref.guide, ref.conditions)


def test_toml_si_converts_to_core_units():
    v = load_vehicle(DATA / "scanner_si.toml")
    ref = scanner(1)
    for a, b in [(v.upper.mass, ref.upper.mass), (v.lower.iyy, ref.lower.iyy), (v.lower.ixz, ref.lower.ixz),
                 (v.guide.l30, ref.guide.l30), (v.conditions.dx0, ref.conditions.dx0),
                 (v.conditions.u1, ref.conditions.u1)]:
        assert math.isclose(a, b, rel_tol=1e-12), (a, b)


def test_toml_errors_name_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(open(DATA / "scanner_us.toml").read().replace("mass = 26.05", "mass = -26.05"))
    with pytest.raises(InputError, match=r"lower.mass = -26.05: must be > 0 slug"):
        load_vehicle(bad)
    with pytest.raises(InputError, match="units"):
        vehicle_from_dict({"units": "cgs"})
    with pytest.raises(InputError, match="file not found"):
        load_vehicle(tmp_path / "missing.toml")


def test_unit_constants():
    assert FT_M == 0.3048 and math.isclose(SLUG_KG, 14.5939029, rel_tol=1e-8)
