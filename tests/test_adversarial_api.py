"""Adversarial calls of the Python API: the CLI's InputError naming the parameter, not a
TypeError or numpy's ValueError deep inside."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from stagesep_core import montecarlo as mc
from stagesep_core import scanner, simulate
from stagesep_core.studies.sweeps import sweep
from stagesep_core.inputs.vehicle import InputError, Stage, Vehicle
from stagesep_core.inputs.vehicle_io import load_vehicle, vehicle_from_dict

from adversarial_common import GEOM, V


API_CASES = [
    (lambda: V.replace(upper=5), "upper = 5: must be a Stage"),
    (lambda: V.replace(guide="x"), "guide = 'x': must be a GuideGeometry"),
    (lambda: V.replace(name=3), "name = 3: must be a string"),
    (lambda: vehicle_from_dict(None), "vehicle = None: must be a dict"),
    (lambda: vehicle_from_dict({"units": "US", "guide": 5}), "guide = 5: must be a table"),
    (lambda: scanner(1, spin=True), "spin = True: must be a number, not a boolean"),
    (lambda: scanner(True), "case = True: must be 1, 2 or 3"),
    (lambda: scanner(1, spin="29.8"), "spin = '29.8': must be a real number"),
    (lambda: scanner(1, mu=np.bool_(True)), "mu = True: must be a number, not a boolean"),
    (lambda: scanner(1, shoe_spacing=np.array([2.0, 3.0])), "shoe_spacing = [2.0, 3.0]: must be a real"),
    (lambda: scanner(1, q0=1e300), "q0 = 1e+300: must be <= 10 rad/s"),
    (lambda: scanner(1, upper_mass=-1.0), "upper.mass = -1.0: must be > 0 slug"),
    (lambda: Stage(mass=1.0, ixx=1.0, iyy=1.0, ixz=float("nan")), "stage.ixz = nan: must be a finite"),
    (lambda: simulate(V, rtol="1e-8"), "rtol = '1e-8': must be a real number"),
    (lambda: simulate(V, atol=float("nan")), "atol = nan: must be a finite number in (0, 0.001]"),
    (lambda: simulate(V, rtol=10.0), "rtol = 10.0: must be a finite number in [1e-14, 0.001]"),
    (lambda: simulate(V, atol=0.0), "atol = 0.0"),
    (lambda: simulate(V, rtol=True), "rtol = True: must be a number, not a boolean"),
    (lambda: simulate(V, t_max=1e300), "t_max = 1e+300: must be a finite number in"),
    (lambda: simulate(V, max_output_step=1e-6, t_max=1e3), "max_output_step = 1e-06: must be >="),
    (lambda: simulate(V, model=None), "model = None: must be one of"),
    (lambda: simulate("scanner"), "vehicle = 'str': must be a stagesep_core.Vehicle"),
    (lambda: sweep(spin=[20.0, -1.0]), "--spin = -1.0: must be > 0 rad/s"),
    (lambda: sweep(spin="20,30", rtol=float("inf")), "rtol = inf"),
    (lambda: sweep(case=[2], phase_deg=90.0), "--case = [2]: cannot be combined with --phase-deg"),
    (lambda: sweep(V, phase_deg=9.0), "--phase-deg = 9.0: cannot be combined with --vehicle"),
    (lambda: sweep(spin="20,30", chunk_size=True), "chunk_size = True: must be a number, not a boolean"),
    (lambda: sweep(spin="20,30", model=["corrected"]), "--model = ['corrected']: must be one of"),
    (lambda: mc.monte_carlo(True, 1), "--samples = True: must be a number, not a boolean"),
    (lambda: mc.monte_carlo("5", 1), "--samples = '5': must be a real number"),
    (lambda: mc.monte_carlo(5, 1.5), "--seed = 1.5: must be a whole number >= 0"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.wobble": None}),
     "dispersions = 'conditions.wobble': unknown slot"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.mu": mc.Dispersion(
        "conditions.mu", "fixed", value=5.0)}), "conditions.mu.value = 5.0: must be <= 2"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.spin": mc.Dispersion(
        "conditions.mu", "fixed")}), "is the Dispersion of another slot"),
    (lambda: mc.binomial_interval(1, 10, confidence=1.5), "confidence = 1.5: must be in (0, 1)"),
    (lambda: mc.binomial_interval(1, 10, method="bayes"), "method = 'bayes'"),
    (lambda: mc.check_limit(float("nan")), "--coning-limit = nan: must be a finite number"),
    (lambda: mc.check_limit(95.0), "--coning-limit = 95.0: must be in (0, 90) deg"),
]


@pytest.mark.parametrize("call, fragment", API_CASES, ids=[f for _, f in API_CASES])
def test_api_raises_input_error_naming_the_parameter(call, fragment):
    with pytest.raises(InputError) as info:
        call()
    assert fragment in str(info.value), str(info.value)
    assert "array(" not in str(info.value) and "np." not in str(info.value)


def test_exceedance_of_nan_is_refused():
    res = mc.monte_carlo(4, 1, progress=False)
    with pytest.raises(InputError, match="limit_deg = nan"):
        res.exceedance(float("nan"))
    with pytest.raises(InputError, match="confidence"):
        res.exceedance(10.0, confidence=0.0)


def test_numpy_scalars_are_accepted():
    v = scanner(1, spin=np.float32(25.0), mu=np.int64(0), shoe_spacing=np.float64(3.0))
    assert (v.conditions.spin, v.conditions.mu, v.guide.shoe_spacing) == (25.0, 0.0, 3.0)
    assert type(v.conditions.spin) is float


def test_api_dispersions_dict_with_valid_entries_runs():
    d = {"conditions.spin": mc.Dispersion("conditions.spin", "fixed", value=25.0)}
    res = mc.monte_carlo(3, 1, dispersions=d, progress=False)
    assert np.all(res.column("spin_rad_s") == 25.0) and np.all(res.ok)


def test_upper_stage_product_of_inertia_refused_by_the_reduced_models():
    # issue "design": the exact model takes full inertia tensors; Longren's reduced
    # equations assume none on the upper stage (assumption 2) and say so, naming it
    from stagesep_core import simulate

    v = Vehicle(dataclasses.replace(V.upper, ixz=1.0), V.lower, V.guide, V.conditions)
    for model in ("corrected", "longren"):
        with pytest.raises(InputError, match="upper.ixz"):
            simulate(v, model=model)


def test_geometry_aft_radius_must_be_inside_the_bore():
    assert V.replace(**GEOM).has_clearance_geometry
    with pytest.raises(InputError, match=r"upper.aft_radius = 0.6: must be < lower.bore_radius = 0.6 ft"):
        V.replace(**{**GEOM, "upper_aft_radius": 0.6})
    with pytest.raises(InputError, match="upper.aft_radius = 0.9: must be < lower.bore_radius"):
        V.replace(**{**GEOM, "upper_aft_radius": 0.9})


def test_geometry_aft_end_inside_the_bore_and_forward_end_beyond_it():
    # the aft end 1 ft behind the upper c.g.: at t = 0 it is 11.6 ft ahead of the lower
    # c.g., at rear release 19.4 ft; a forward end at 12 ft is beyond it only at t = 0
    with pytest.raises(InputError, match=r"lower.forward_end = 12.0: must be >= rail end"):
        V.replace(**{**GEOM, "upper_aft_end": 1.0, "lower_forward_end": 12.0})
    with pytest.raises(InputError, match=r"lower.forward_end = 5.0: must be >= rail end"):
        V.replace(**{**GEOM, "lower_forward_end": 5.0})


@pytest.mark.parametrize("kw, fragment", [
    (dict(izz=1.0), "upper.izz = 1.0: breaks the triangle inequality of the moments: iyy <= ixx + izz"),
    (dict(izz=500.0), "upper.izz = 500.0: breaks the triangle inequality of the moments: izz <= ixx + iyy"),
    (dict(ixx=500.0), "upper.ixx = 500.0: breaks the triangle inequality of the moments: ixx <= 2*iyy"),
    (dict(ixy=60.0), "upper.ixy = 60.0: must keep the inertia tensor positive-definite"),
    (dict(iyz=200.0), "upper.iyz = 200.0: must keep the inertia tensor positive-definite"),
    (dict(ixz=50.0), "upper.ixz = 50.0: must keep the inertia tensor positive-definite"),
], ids=lambda x: str(x)[:30])
def test_inertia_errors_blame_the_key_that_breaks_the_rule(kw, fragment):
    with pytest.raises(InputError) as info:
        Stage(name="upper", **{**dict(mass=28.53, ixx=9.22, iyy=193.8), **kw})
    assert fragment in str(info.value), str(info.value)


def test_monte_carlo_rejection_names_the_key_too():
    from stagesep_core.inputs.parameters import check_arrays

    ok, why = check_arrays({"upper.ixx": np.array([9.22, 9.22]), "upper.iyy": np.array([193.8] * 2),
                            "upper.izz": np.array([np.nan, 1.0])})
    assert list(ok) == [True, False] and why[1].startswith("upper.izz = 1: breaks the triangle")


def test_tail_drivers_refuse_a_probability_outside_0_1():
    res = mc.monte_carlo(30, 1, model="corrected", progress=False)
    from stagesep_core.studies.contributions import tail_drivers

    with pytest.raises(InputError, match=r"probability = nan: must be in \(0, 1\)"):
        tail_drivers(res, "coning_angle_at_rear_release_deg", probability=float("nan"))


def test_models_and_scans_say_what_a_vehicle_admits():
    from stagesep_core.runs.model_scope import admitted_values, model_refusal

    exact_only = V.replace(upper_ixz=1.0)
    assert model_refusal([V], "longren") == "" and model_refusal([exact_only], "exact") == ""
    assert "upper.ixz" in model_refusal([exact_only], "longren")
    kept, why = admitted_values(V.replace(**GEOM), "shoe_spacing", [1.0, 2.541, 5.0])
    assert kept == [1.0, 2.541] and why.startswith("shoe_spacing = 5: lower.forward_end")


# --- the Python API: the CLI's InputError, not AttributeError/TypeError deep inside
def _req():
    from stagesep_core.studies.requirements import parse_requirements

    return parse_requirements({"limits": {"coning_angle_at_rear_release_deg": {"max": 10.0}}})


def _api2():
    from stagesep_core import engine
    from stagesep_core.studies.requirements import Limit, Requirements, parse_requirements
    from stagesep_core.studies.verdict import evaluate

    return [
        (lambda: parse_requirements([]), "requirements = 'list': must be a dict"),
        (lambda: evaluate(_req(), [1, 2]), "nominal = 'list': must be a dict"),
        (lambda: evaluate(_req(), {}, samples=[1]), "samples = 'list': must be a MonteCarloResult"),
        (lambda: engine.simulate_batch("x"), "vehicles_or_params = 'x': must be a sequence of Vehicle"),
        (lambda: engine.simulate_batch(np.zeros((3, 2))), "P = (3, 2): must have"),
        (lambda: mc.binomial_interval(10, 5), "k = 10: must be <= n = 5"),
        (lambda: mc.binomial_interval(1.5, 5), "k = 1.5: must be a whole number"),
        (lambda: Limit("coning_angle_at_rear_release_deg"), "needs max, min or both"),
        (lambda: Limit("x", max=1.0, min=2.0), "limits.x.max = 1.0: must be > min = 2"),
        (lambda: Limit("x", max="1"), "limits.x.max = '1': must be a number"),
        (lambda: Requirements(()), "Requirements.limits = []: must be a non-empty tuple of Limit"),
        (lambda: Requirements((Limit("x", max=1.0),), probability=1.5), "statistics.probability = 1.5"),
    ]


@pytest.mark.parametrize("i", range(12))
def test_api_edges_raise_input_error(i):
    call, fragment = _api2()[i]
    with pytest.raises(InputError) as info:
        call()
    assert fragment in str(info.value), str(info.value)


def _api3():
    from stagesep_core.studies.contributions import tail_drivers

    res = mc.monte_carlo(30, 1, model="corrected", progress=False)
    return [      # each was a TypeError, KeyError or numpy's ValueError before (the probe re-run)
        (lambda: mc.monte_carlo(3, 1, dispersions=5, progress=False),
         "dispersions = 'int': must be a dict {slot: Dispersion}, a TOML file name or None"),
        (lambda: load_vehicle(5), "vehicle = 5: must be a file name"),
        (lambda: tail_drivers(res, "nosuch"), "key = 'nosuch': is not an output of the samples"),
        (lambda: res.percentiles(q=(101,)), "q = 101: each percentile must be in [0, 100]"),
        (lambda: res.percentiles(q=(float("nan"),)), "q = nan: each percentile must be in [0, 100]"),
    ]


def test_api_edges_of_the_probe_rerun_raise_input_error():
    for call, fragment in _api3():
        with pytest.raises(InputError) as info:
            call()
        assert fragment in str(info.value), str(info.value)


def test_a_scan_without_any_number_says_why():
    """Notebook 03 at spin 1e-3 died with "no finite point in the scan"; it now says why."""
    from stagesep_core.studies.study import best_in_scan

    t = sweep(V.replace(spin=1e-3), shoe_spacing=[2.0, 3.0], model="corrected", progress=False)
    with pytest.raises(ValueError, match="no finite point in the scan: no result: spin at rear "
                                         "release not positive"):
        best_in_scan(t["shoe_spacing_ft"], t["upper_lateral_rate_at_rear_release_deg_s"], table=t)


def test_robust_tuning_with_too_few_samples_is_refused():
    from stagesep_core.studies.design import robust_spacing

    t = robust_spacing(V, [2.0, 3.0], samples=5, model="corrected", progress=False)
    with pytest.raises(InputError, match=r"samples = 5: gives no bound at any spacing: must be "
                                         r">= 1705 for 99.865 % at 90 % confidence"):
        t.best_spacing
