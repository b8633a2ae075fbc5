"""The separation system's dispersions in the slot table (issue 16 item 4)."""

from pathlib import Path

import numpy as np
import pytest

from stagesep_core import dispersions as disp
from stagesep_core import montecarlo as mc
from stagesep_core.models.params import params_from_vehicle
from stagesep_core.inputs.vehicle import InputError, scanner
from stagesep_core.inputs.vehicle_io import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
N_FROZEN = 29          # variates before the separation slots (tests/test_dispersion_slots.py)


@pytest.fixture(scope="module")
def springs():
    return load_vehicle(EXAMPLES / "kestrel.toml")


def test_existing_draws_do_not_change():
    """Appending slots keeps every earlier variate: row k's first 29 are still
    default_rng([seed, k]).random(29)."""
    u = mc.uniforms(11, 3, 9)
    assert u.shape == (6, len(disp.SLOTS)) and len(disp.SLOTS) == N_FROZEN + 36
    for i, k in enumerate(range(3, 9)):
        first = np.random.default_rng([11, k]).random(N_FROZEN)
        np.testing.assert_array_equal(u[i, :N_FROZEN], first)
    assert disp.SEPARATION_SLOTS == disp.SLOTS[N_FROZEN:]


def test_vehicle_without_a_separation_system_is_untouched():
    v = scanner(1)
    d = mc.default_dispersions("exact", v)
    assert not any(s in d for s in disp.SEPARATION_SLOTS)
    X = mc.sample_inputs(2, 0, 20, d, v)
    for r in disp.SLOT_TABLE:
        if r.slot in disp.SEPARATION_SLOTS:
            assert not X[:, mc.INPUT_COLUMNS.index(r.column)].any()      # the kernel's 0
    P = mc.kernel_params(X, v)
    for i in range(3):
        np.testing.assert_array_equal(params_from_vehicle(mc.sample_vehicle(X[i], v)), P[:, i])
        assert mc.sample_vehicle(X[i], v).separation is None


def test_sampled_thrust_table_and_nominals(springs):
    d = mc.default_dispersions("exact", springs)
    X = mc.sample_inputs(4, 0, 50, d, springs)
    col = {c: X[:, mc.INPUT_COLUMNS.index(c)] for c in mc.INPUT_COLUMNS}
    level = col["lower_thrust_level"]
    assert level.std() > 0.03 and abs(level.mean() - 1.0) < 0.05        # 10 % about 1
    assert not col["upper_thrust_level"].any()                         # no upper table: 0
    assert not col["spring4_force_lb"].any()                           # 4 springs only
    v = mc.sample_vehicle(X[7], springs)
    t = v.separation.lower_thrust
    assert (t.level, t.time_shift) == (level[7], col["lower_thrust_time_shift_s"][7])
    assert v.separation.springs[1].azimuth == col["spring1_azimuth_rad"][7]
    assert v.separation.springs[1].rate == springs.separation.springs[1].rate   # not dispersed
    np.testing.assert_array_equal(params_from_vehicle(v), mc.kernel_params(X[7:8], springs)[:, 0])
    # fixed = nominal: the vehicle's own values
    fixed = {s: disp.Dispersion(s, "fixed") for s in d if s.startswith("separation.")}
    Y = mc.sample_inputs(4, 0, 3, fixed, springs)
    assert mc.sample_vehicle(Y[0], springs).separation == springs.separation


def test_dispersing_what_the_vehicle_lacks_is_refused(springs):
    bad = {"separation.spring5_force": disp.Dispersion("separation.spring5_force", "normal",
                                                        sigma_pct=3.0)}
    with pytest.raises(InputError, match="spring5_force.*no such spring"):
        mc.monte_carlo(2, 0, dispersions=bad, vehicle=springs)
    with pytest.raises(InputError, match="no such spring"):
        mc.monte_carlo(2, 0, dispersions={"separation.lower_thrust_level": disp.Dispersion(
            "separation.lower_thrust_level", "fixed", value=1.0)}, vehicle=scanner(1))


def test_out_of_range_samples_are_rejected_with_the_reason(springs):
    d = {"separation.lower_thrust_misalignment_y": disp.Dispersion(
        "separation.lower_thrust_misalignment_y", "uniform", low=0.4, high=0.6)}
    X = mc.sample_inputs(1, 0, 40, d, springs)
    status, reasons = mc.validity(X, springs)
    x = X[:, mc.INPUT_COLUMNS.index("lower_thrust_misalignment_y_rad")]
    np.testing.assert_array_equal(status == 90, x > 0.5)
    i = int(np.flatnonzero(x > 0.5)[0])
    assert "separation.lower_thrust_misalignment_y" in reasons[i]


def test_a_dispersions_file_may_name_them(tmp_path, springs):
    f = tmp_path / "d.toml"
    f.write_text('[separation]\nspring0_force = { dist = "normal", sigma_pct = 5.0 }\n',
                 encoding="utf-8")
    d = disp.load_dispersions(f)
    assert list(d) == ["separation.spring0_force"]
    X = mc.sample_inputs(0, 0, 200, d, springs)
    force = X[:, mc.INPUT_COLUMNS.index("spring0_force_lb")]
    assert np.std(force) == pytest.approx(0.05 * springs.separation.springs[0].force, rel=0.15)
    assert not np.ptp(X[:, mc.INPUT_COLUMNS.index("spring1_force_lb")])


def test_an_si_vehicle_file_gives_them_in_its_units(tmp_path):
    """A [dispersions.separation] table of an SI vehicle file is in N, m, rad."""
    text = (EXAMPLES / "kestrel.toml").read_text(encoding="utf-8")
    path = tmp_path / "ks.toml"
    path.write_text(text + '\n[dispersions.separation]\n'
                    'spring0_force = { dist = "normal", sigma = 18.0 }\n'
                    'spring0_radius = { dist = "normal", sigma = 0.003 }\n'
                    'spring0_azimuth = { dist = "normal", sigma = 0.01 }\n', encoding="utf-8")
    d = disp.vehicle_dispersions(None, path)
    assert d["separation.spring0_force"].sigma == pytest.approx(18.0 / 4.4482216152605)   # lb
    assert d["separation.spring0_radius"].sigma == pytest.approx(0.003 / 0.3048)          # ft
    assert d["separation.spring0_azimuth"].sigma == 0.01                                  # rad
