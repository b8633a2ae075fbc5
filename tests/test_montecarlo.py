"""Monte Carlo: per-sample reproducibility, dispersions, the product-of-inertia
direction equivalence, statistics, executors, CLI."""

from __future__ import annotations

import csv
import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from stagesep_core import montecarlo as mc
from stagesep_core import scanner, simulate
from stagesep_core.cli import main
from stagesep_core.runs.result import HEADLINE_KEYS
from stagesep_core.inputs.vehicle import InputError

N_IN = len(mc.INPUT_COLUMNS)


@pytest.fixture(scope="module")
def run40():
    return mc.monte_carlo(40, seed=7, progress=False)


# --------------------------------------------------------------- seeding
def test_sample_k_is_the_same_whatever_n_or_chunking(run40):
    ref = run40.data
    for chunk in (1, 7, 40):
        np.testing.assert_array_equal(mc.monte_carlo(40, 7, chunk_size=chunk, progress=False).data, ref)
    np.testing.assert_array_equal(mc.monte_carlo(13, 7, progress=False).data, ref[:13])
    part = mc.monte_carlo(9, 7, first_sample=25, chunk_size=4, progress=False)
    np.testing.assert_array_equal(part.data, ref[25:34])
    assert part.column("sample").tolist() == list(range(25, 34))
    other = mc.monte_carlo(5, 8, progress=False)
    assert not np.allclose(other.data[:, 1:N_IN], ref[:5, 1:N_IN])


def test_variates_come_from_default_rng_seed_k():
    u = mc.uniforms(11, 3, 6)
    for i, k in enumerate(range(3, 6)):
        np.testing.assert_array_equal(u[i], np.random.default_rng([11, k]).random(len(mc.SLOTS)))


def test_switching_a_dispersion_off_keeps_the_other_draws():
    full = mc.default_dispersions()
    cols = list(mc.INPUT_COLUMNS)
    # the spin also sets each sample's steady-coning centre, hence its rates
    rates = [cols.index(c) for c in ("q0_rad_s", "r0_rad_s", "q0_model_rad_s", "r0_model_rad_s",
                                     "rate_center_q_rad_s", "rate_center_r_rad_s")]
    for slot, col in (("conditions.spin", "spin_rad_s"), ("conditions.dx0", "dx0_ft_s")):
        fewer = {k: v for k, v in full.items() if k != slot}
        a = mc.sample_inputs(3, 0, 10, full, scanner(1))
        b = mc.sample_inputs(3, 0, 10, fewer, scanner(1))
        js = cols.index(col)
        assert np.all(b[:, js] == getattr(scanner(1).conditions, slot.split(".")[1]))
        keep = [j for j in range(N_IN) if j != js and (slot == "conditions.dx0" or j not in rates)]
        np.testing.assert_array_equal(a[:, keep], b[:, keep])


# --------------------------------------------------------------- dispersions
def test_default_dispersions_statistics():
    X = mc.sample_inputs(0, 0, 4000, mc.default_dispersions(), scanner(1))
    c = {k: X[:, i] for i, k in enumerate(mc.INPUT_COLUMNS)}
    assert np.mean(c["upper_mass_slug"]) == pytest.approx(28.53, rel=2e-3)
    assert np.std(c["upper_mass_slug"]) == pytest.approx(0.2853, rel=0.06)
    assert c["mu"].min() >= 0.05 and c["mu"].max() <= 0.15
    assert c["lower_ixz_slug_ft2"].min() >= 0.0
    assert c["dx0_ft_s"].min() >= 1.0
    assert 0.0 <= c["lower_ixz_direction_deg"].min() and c["lower_ixz_direction_deg"].max() <= 360.0
    # the imbalance vector: Rayleigh magnitude with mean 3.4, uniform direction
    assert np.mean(c["lower_ixz_slug_ft2"]) == pytest.approx(3.4, rel=0.03)
    assert np.median(c["lower_ixz_slug_ft2"]) == pytest.approx(3.4 * math.sqrt(
        2 / math.pi) * math.sqrt(2 * math.log(2)), rel=0.04)             # Rayleigh median
    assert np.mean(c["lower_ixz_direction_deg"] < 90.0) == pytest.approx(0.25, abs=0.03)
    assert np.std(c["spin_rad_s"]) / 29.8 == pytest.approx(0.07, rel=0.06)
    # rates about each sample's own steady-coning centre, at the nominal amplitude 0.0495
    cq, cr = c["rate_center_q_rad_s"], c["rate_center_r_rad_s"]
    radius = np.hypot(c["q0_rad_s"] - cq, c["r0_rad_s"] - cr)
    assert np.median(radius) == pytest.approx(math.sqrt(24.5e-4), rel=0.01)
    assert 0.05 < np.std(radius) / math.sqrt(24.5e-4) < 0.15
    # the centre lies in the product's direction, |centre| ~ |I| (0.0285 at 3.4)
    psi = np.radians(c["lower_ixz_direction_deg"])
    np.testing.assert_allclose(np.arctan2(-cq, cr) % (2 * np.pi), psi % (2 * np.pi), atol=1e-9)
    assert np.median(np.hypot(cq, cr) / c["lower_ixz_slug_ft2"]) == pytest.approx(0.0285 / 3.4, rel=0.02)
    # model-frame rates: the body rates rotated by -psi (same magnitude)
    np.testing.assert_allclose(np.hypot(c["q0_model_rad_s"], c["r0_model_rad_s"]),
                               np.hypot(c["q0_rad_s"], c["r0_rad_s"]), rtol=1e-12)
    # the reduced models' default: the old magnitude form, psi at the nominal
    R = mc.sample_inputs(0, 0, 2000, mc.default_dispersions("corrected"), scanner(1))
    r = {k: R[:, i] for i, k in enumerate(mc.INPUT_COLUMNS)}
    assert np.all(r["lower_ixz_direction_deg"] == 0.0) and r["lower_ixz_slug_ft2"].min() >= 0.0
    assert np.std(r["lower_ixz_slug_ft2"]) == pytest.approx(1.02, rel=0.08)


def test_dispersion_file(tmp_path):
    f = tmp_path / "d.toml"
    f.write_text('[conditions]\nspin = { dist = "fixed", value = 25.0 }\n'
                 'mu = { dist = "normal", mean = 0.1, sigma = 0.01, low = 0.09, high = 0.11 }\n')
    res = mc.monte_carlo(30, 1, dispersions=f, progress=False)
    assert np.all(res.column("spin_rad_s") == 25.0)
    assert res.column("mu").min() >= 0.09 and res.column("mu").max() <= 0.11
    assert np.all(res.column("upper_mass_slug") == 28.53)            # not in the file
    assert np.all(res.column("q0_rad_s") == 0.0)                      # case 1 rates
    assert np.all(res.ok)


@pytest.mark.parametrize("text, words", [
    ('[conditions]\nspinn = { dist = "fixed" }\n', ["conditions.spinn", "unknown parameter"]),
    ('[nonesuch]\nx = 1\n', ["nonesuch", "unknown group"]),
    ('[conditions]\nspin = { dist = "gauss" }\n', ["conditions.spin.dist", "normal, uniform or fixed"]),
    ('[conditions]\nmu = { dist = "uniform", low = 0.2, high = 0.1 }\n', ["conditions.mu.high", ">= low"]),
    ('[conditions]\nmu = { dist = "normal", sigma = 1, sigma_pct = 2 }\n', ["exactly one of sigma"]),
    ('[conditions]\nmu = { dist = "uniform", low = 0.0, high = 0.1, sigma = 1 }\n', ["conditions.mu.sigma"]),
    ('[conditions\n', ["not valid TOML"]),
])
def test_bad_dispersion_files(tmp_path, text, words):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError) as info:
        mc.load_dispersions(f)
    for w in words:
        assert w in str(info.value), str(info.value)


def test_bad_arguments():
    with pytest.raises(InputError, match="--samples"):
        mc.monte_carlo(0, 1)
    with pytest.raises(InputError, match="--seed"):
        mc.monte_carlo(5, -1)
    with pytest.raises(InputError, match="--dispersions"):
        mc.monte_carlo(5, 1, dispersions="/nonexistent.toml")


# --------------------------------------------------------------- psi equivalence
def _euler_rhs(inertia):
    inv = np.linalg.inv(inertia)

    def rhs(t, w):
        return inv @ (-np.cross(w, inertia @ w))     # Eq. (2), no moment, constant I
    return rhs


def _inertia(ixx, iyy, ixy, ixz):
    # Eq. (2) convention: the products enter with a minus sign
    return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, 0.0], [-ixz, 0.0, iyy]])


@pytest.mark.parametrize("psi_deg", [0.0, 37.0, 90.0, 200.0, 315.0])
def test_product_direction_equals_rotated_rates(psi_deg):
    """A stage whose product of inertia lies at azimuth psi, in its own axes
    (I_xy, I_xz) = |I|(-sin psi, cos psi), spins exactly like the pitch-plane
    stage (I_xz = |I|) started with the rates rotated by -psi."""
    lo = scanner(1).lower
    mag, psi = 30.0 * lo.ixz, math.radians(psi_deg)   # a large product: a visible effect
    body = _inertia(lo.ixx, lo.iyy, -mag * math.sin(psi), mag * math.cos(psi))
    model = _inertia(lo.ixx, lo.iyy, 0.0, mag)
    # the frame rotation takes one tensor into the other
    c, s = math.cos(psi), math.sin(psi)
    R = np.array([[1, 0, 0], [0, c, s], [0, -s, c]])          # body -> model components
    np.testing.assert_allclose(R @ body @ R.T, model, atol=1e-12)
    X = mc.sample_inputs(0, 0, 1, {"lower.ixz_direction_deg": mc.Dispersion(
        "lower.ixz_direction_deg", "fixed", value=psi_deg)}, scanner(1).replace(q0=0.03))
    cols = list(mc.INPUT_COLUMNS)
    w_body = np.array([29.8, X[0, cols.index("q0_rad_s")], X[0, cols.index("r0_rad_s")]])
    w_model = R @ w_body
    # the sample at psi is the nominal turned by psi: its model-frame rates are the nominal's
    np.testing.assert_allclose(w_model[1:], [0.03, 0.078], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose([X[0, cols.index("q0_model_rad_s")], X[0, cols.index("r0_model_rad_s")]],
                               w_model[1:], rtol=1e-12, atol=1e-15)
    ts = np.linspace(0.0, 0.3, 7)
    a = solve_ivp(_euler_rhs(body), (0, 0.3), w_body, t_eval=ts, rtol=1e-10, atol=1e-12).y
    b = solve_ivp(_euler_rhs(model), (0, 0.3), w_model, t_eval=ts, rtol=1e-10, atol=1e-12).y
    np.testing.assert_allclose(R @ a, b, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("model", [
    "corrected",
    pytest.param("exact", marks=pytest.mark.slow),   # the exact model's first compile: ~40 s
])
def test_psi_180_on_the_one_case_path(model):
    """psi = 180 deg is I_xz2 -> -I_xz2; the one-case path gives the same
    headline numbers with the rates rotated by -180 deg, friction included."""
    v = scanner(1, phase1_travel=2.0, q0=0.02)
    flipped = v.replace(lower=dataclasses.replace(v.lower, ixz=-v.lower.ixz))
    rotated = v.replace(q0=-v.conditions.q0, r0=-v.conditions.r0)
    a = simulate(flipped, model=model, free_flight_time=0.0).summary()
    b = simulate(rotated, model=model, free_flight_time=0.0).summary()
    for key in HEADLINE_KEYS:
        assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12, nan_ok=True), key


def test_samples_agree_with_one_case_path(run40):
    template = scanner(1)
    for i in (0, 17, 39):
        row = run40.data[i]
        v = mc.sample_vehicle(row[:N_IN], template)
        ref = simulate(v, model="exact", free_flight_time=0.0).summary()
        for j, key in enumerate(HEADLINE_KEYS):
            assert row[N_IN + j] == pytest.approx(ref[key], rel=1e-3, nan_ok=True), (i, key)


# --------------------------------------------------------------- statistics
def test_binomial_intervals():
    lo, hi = mc.binomial_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** 0.1, rel=1e-9)
    lo, hi = mc.binomial_interval(10, 10)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** 0.1, rel=1e-9)
    lo, hi = mc.binomial_interval(5, 10, method="wilson")
    assert (lo, hi) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    lo, hi = mc.binomial_interval(5, 10)
    assert (lo, hi) == pytest.approx((0.1871, 0.8129), abs=1e-4)


def test_percentiles_and_exceedance(run40):
    key = "coning_angle_at_rear_release_deg"
    x = run40.column(key)
    limit = float(np.median(x))
    ex = run40.exceedance(limit)
    assert ex["n"] == 40 and ex["exceed"] == int(np.sum(x > limit))
    assert ex["ci_low"] <= ex["p"] <= ex["ci_high"]
    p = run40.percentiles((5, 50, 95))
    assert p[key][50.0] == pytest.approx(np.percentile(x, 50))
    summ = run40.summary(coning_limit_deg=limit)
    assert summ["completed"] == 40 and summ["coning_exceedance"]["limit"] == limit
    # failed samples count as exceedances, as in check
    failed = dataclasses.replace(run40, status=np.where(np.arange(40) < 3, 3, run40.status))
    fx = failed.exceedance(limit)
    assert fx["n"] == 40 and fx["n_failed"] == 3
    assert fx["exceed"] == 3 + int(np.sum(x[3:] > limit))


# --------------------------------------------------------------- executors, CLI
def test_executors_give_the_same_samples(run40):
    with ThreadPoolExecutor(2) as ex:
        np.testing.assert_array_equal(
            mc.monte_carlo(40, 7, executor=ex, chunk_size=6, progress=False).data, run40.data)
    with ProcessPoolExecutor(2) as ex:
        np.testing.assert_array_equal(
            mc.monte_carlo(40, 7, executor=ex, chunk_size=9, progress=False).data, run40.data)


def test_cli_montecarlo(tmp_path, capsys):
    out, summ = tmp_path / "mc.csv", tmp_path / "mc.json"
    rc = main(["montecarlo", "--samples", "30", "--seed", "2", "--out", str(out),
               "--coning-limit", "6", "--summary", str(summ), "--no-progress"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "P(coning angle at rear release > 6 deg)" in text and "clopper-pearson" in text
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 30 and rows[0]["model"] == "exact" and rows[0]["status"] == "ok"
    assert [int(r["sample"]) for r in rows] == list(range(30))
    api = mc.monte_carlo(30, 2, progress=False)
    assert float(rows[3]["coning_angle_at_rear_release_deg"]) == pytest.approx(
        api.column("coning_angle_at_rear_release_deg")[3], rel=1e-11)
    assert '"coning_exceedance"' in summ.read_text()


def test_cli_montecarlo_errors(tmp_path, capsys):
    assert main(["montecarlo", "--samples", "0", "--seed", "1", "--out", str(tmp_path / "x.csv"),
                 "--no-progress"]) == 2
    assert "--samples = 0" in capsys.readouterr().err


def test_samples_scatter_about_the_vehicles_own_rates():
    """A vehicle whose initial rates are off the Eq. (63) circle gets its own steady-coning
    centre and its own nutation amplitude about it; Scanner's cases keep the paper's circle."""
    own = scanner(1, q0=0.2, r0=-0.1)
    cq0, cr0 = mc.coning_centre(own)
    assert cq0 == 0.0 and cr0 == pytest.approx(0.02764, rel=1e-3)     # p0 I_xz2 / (I_T - I_xxT)
    amp = math.hypot(0.2 - cq0, -0.1 - cr0)
    X = mc.sample_inputs(5, 0, 400, mc.default_dispersions(), own)
    cols = list(mc.INPUT_COLUMNS)
    q, r = X[:, cols.index("q0_rad_s")], X[:, cols.index("r0_rad_s")]
    cq, cr = X[:, cols.index("rate_center_q_rad_s")], X[:, cols.index("rate_center_r_rad_s")]
    np.testing.assert_allclose(np.hypot(q - cq, r - cr).mean(), amp, rtol=0.02)
    none = mc.sample_inputs(5, 0, 1, {}, own)          # nothing dispersed: the nominal itself
    assert none[0, cols.index("q0_rad_s")] == pytest.approx(0.2, abs=1e-15)
    assert none[0, cols.index("r0_rad_s")] == pytest.approx(-0.1, abs=1e-15)
    for case in (1, 2, 3):                              # Scanner's cases sit on Eq. (63)
        nom = mc.sample_inputs(5, 0, 1, {}, scanner(case))[0]
        assert nom[cols.index("rate_center_r_rad_s")] == pytest.approx(0.0285, rel=1e-12)
        assert (nom[cols.index("q0_rad_s")], nom[cols.index("r0_rad_s")]) == pytest.approx(
            tuple(getattr(scanner(case).conditions, k) for k in ("q0", "r0")), abs=1e-15)
    X = mc.sample_inputs(5, 0, 400, mc.default_dispersions(), scanner(2))
    q, r = X[:, cols.index("q0_rad_s")], X[:, cols.index("r0_rad_s")]
    cq, cr = X[:, cols.index("rate_center_q_rad_s")], X[:, cols.index("rate_center_r_rad_s")]
    np.testing.assert_allclose(np.hypot(q - cq, r - cr).mean(), 0.0495, rtol=0.05)


def test_kestrel_amplitude_comes_from_kestrel():
    from stagesep_core.inputs.vehicle_io import load_vehicle
    from pathlib import Path

    k = load_vehicle(Path(__file__).resolve().parent.parent / "examples" / "kestrel.toml")
    cq, cr = mc.coning_centre(k)
    amp = math.hypot(k.conditions.q0 - cq, k.conditions.r0 - cr)
    X = mc.sample_inputs(1, 0, 2000, mc.default_dispersions("exact", k), k)
    cols = list(mc.INPUT_COLUMNS)
    a = X[:, cols.index("rate_radius_rad_s")]
    assert np.mean(a) == pytest.approx(amp, rel=0.01) and amp < 0.03      # not Scanner's 0.0495
    assert np.std(a) / amp == pytest.approx(0.10, rel=0.1)


def test_explicit_izz_gives_the_same_valid_samples(tmp_path):
    """iyy and izz are dispersed together: writing izz = iyy changes nothing."""
    v = scanner(1)
    w = v.replace(upper=dataclasses.replace(v.upper, izz=v.upper.iyy),
                  lower=dataclasses.replace(v.lower, izz=v.lower.iyy))
    d = mc.default_dispersions("exact", v)
    a = mc.sample_inputs(4, 0, 3000, d, v)
    b = mc.sample_inputs(4, 0, 3000, d, w)
    np.testing.assert_array_equal(a, b)
    sa, _ = mc.validity(a, v)
    sb, _ = mc.validity(b, w)
    assert np.sum(sa == 0) == np.sum(sb == 0) == 3000
    np.testing.assert_array_equal(mc.kernel_params(a, v), mc.kernel_params(b, w))
    # an explicit izz != iyy scales with the sampled iyy
    u = v.replace(upper=dataclasses.replace(v.upper, izz=1.03 * v.upper.iyy))
    c = mc.sample_inputs(4, 0, 50, d, u)
    cols = list(mc.INPUT_COLUMNS)
    np.testing.assert_allclose(c[:, cols.index("upper_izz_slug_ft2")],
                               1.03 * c[:, cols.index("upper_iyy_slug_ft2")], rtol=1e-14)


def test_reduced_models_refuse_a_dispersed_psi_with_friction():
    psi = {"lower.ixz_direction_deg": mc.Dispersion("lower.ixz_direction_deg", "uniform",
                                                    low=0.0, high=360.0)}
    with pytest.raises(InputError, match="lower.ixz_direction_deg.*friction.*84 lb"):
        mc.monte_carlo(5, 1, dispersions=psi, model="corrected", progress=False)
    at45 = {"lower.ixz_direction_deg": mc.Dispersion("lower.ixz_direction_deg", "fixed", value=45.0)}
    with pytest.raises(InputError, match="multiple of 90"):
        mc.monte_carlo(5, 1, dispersions=at45, model="corrected", progress=False)
    at180 = {"lower.ixz_direction_deg": mc.Dispersion("lower.ixz_direction_deg", "fixed", value=180.0)}
    assert mc.monte_carlo(3, 1, dispersions=at180, model="corrected", progress=False).ok.all()
    no_mu = dict(psi, **{"conditions.mu": mc.Dispersion("conditions.mu", "fixed", value=0.0)})
    assert mc.monte_carlo(3, 1, dispersions=no_mu, model="corrected", progress=False).ok.all()
    vec = {s: mc.Dispersion(s, "normal", mean=0.0, sigma=1.0) for s in ("lower.ixy_body", "lower.ixz_body")}
    with pytest.raises(InputError, match="lower.ixy_body.*--model exact"):
        mc.monte_carlo(3, 1, dispersions=vec, model="corrected", progress=False)


def test_help_dispersions_are_valid_toml_and_the_defaults():
    import tomllib

    doc = tomllib.loads(mc.DEFAULT_DISPERSIONS_TOML)      # raises on a repeated [upper]
    from stagesep_core.studies.sampling import parse_dispersions

    parsed = parse_dispersions(doc, "help")
    defaults = mc.default_dispersions("exact", scanner(1))
    assert set(parsed) == set(defaults)                   # the text shows Scanner's defaults
    for k, d in defaults.items():
        assert (parsed[k].dist, parsed[k].sigma_pct, parsed[k].low) == (d.dist, d.sigma_pct, d.low), k
        if d.sigma is not None:
            assert parsed[k].sigma == pytest.approx(d.sigma, rel=1e-5), k


@pytest.mark.parametrize("model, rel", [("corrected", 1e-12), ("exact", 5e-4)])
def test_psi_rotation_leaves_every_scalar_output_unchanged(model, rel):
    """With friction off, no c.g. offsets or upper-stage products, and zero nutation
    amplitude, a sample at azimuth psi is the same separation turned about the roll axis:
    every scalar output is the same whatever psi.  (Before the per-sample centre the rates
    stayed at (0, 0.078) in body axes whatever psi: the outputs moved by tens of %.)
    The exact model agrees to ~1e-4, not to round-off: phase 1 is invariant to 1e-10 (the
    rates at front release), the rest appears from phase 2 on, whose rear-shoe joint is a
    Cardan joint R_y(beta) R_z(gamma) fixed to the rails, not symmetric about the roll
    axis at second order in the hinge angles (~1e-2 rad)."""
    D = mc.Dispersion
    disp = {"lower.ixz_direction_deg": D("lower.ixz_direction_deg", "uniform", low=0.0, high=360.0),
            "rates.radius": D("rates.radius", "fixed", value=0.0),
            "conditions.mu": D("conditions.mu", "fixed", value=0.0)}
    res = mc.monte_carlo(12, 3, dispersions=disp, model=model, progress=False)
    assert res.ok.all() and np.ptp(res.column("lower_ixz_direction_deg")) > 180.0
    for key in HEADLINE_KEYS:
        x = res.column(key)
        if np.all(np.isnan(x)):
            continue
        assert np.ptp(x) <= rel * max(1.0, np.max(np.abs(x))), (key, x)
    front = res.column("upper_lateral_rate_at_front_release_deg_s")
    assert np.ptp(front) <= 1e-9 * np.max(front)
