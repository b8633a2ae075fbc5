"""Issue 26 without RocketPy: the axis mapping, the staging-state file and the CLI's
--staging-state, the attitude from the body rates, the hand-over of the upper stage.

(The tests with RocketPy flights are in tests/test_trajectory_rocketpy.py.)
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stagesep_core import InputError, load_vehicle, simulate
from stagesep_core.inputs.parameters import FT_M
from stagesep_core.inputs.vehicle import SeparationSystem
from stagesep_core.trajectory import (StagingState, at_staging, attitude_history,
                                      matrix_to_quat, project_to_rocketpy, quat_multiply,
                                      quat_to_matrix, read_staging_state, to_project_body,
                                      to_rocketpy_body, upper_stage_initial_solution)

RNG = np.random.default_rng(26)


def _random_quat():
    q = RNG.normal(size=4)
    return q / np.linalg.norm(q)


def _rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _along(velocity, roll):
    """A quaternion whose body z lies along ``velocity``, turned by ``roll`` about it."""
    z = np.asarray(velocity, dtype=float) / np.linalg.norm(velocity)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    x, y = (math.cos(roll) * x + math.sin(roll) * np.cross(z, x),
            -math.sin(roll) * x + math.cos(roll) * np.cross(z, x))
    return matrix_to_quat(np.column_stack([x, y, z]))


def _state(**changes):
    base = dict(time_s=3.0, position_m=(10.0, 500.0, 2000.0), velocity_m_s=(1.0, 40.0, 300.0),
                quaternion=tuple(_along((1.0, 40.0, 300.0), 0.7)), body_rates_rad_s=(0.01, -0.02, 25.0),
                roll_offset_deg=0.0, dynamic_pressure_pa=5.0e4, mach=1.1, source="test")
    base.update(changes)
    return StagingState(**base)


# ------------------------------------------------------------------ the axis mapping
@pytest.mark.parametrize("phi", [0.0, 30.0, -135.0, 90.0])
def test_mapping_is_a_right_handed_rotation_project_x_is_rocketpy_z(phi):
    b = project_to_rocketpy(phi)
    assert np.allclose(b.T @ b, np.eye(3), atol=1e-15)
    assert np.linalg.det(b) == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(b @ [1, 0, 0], [0, 0, 1])                   # x_project = z_rocketpy
    # y_project is RocketPy's body x turned by phi toward body y, about body z
    assert np.allclose(b @ [0, 1, 0], [math.cos(math.radians(phi)), math.sin(math.radians(phi)), 0])
    assert np.allclose(np.cross(b @ [0, 1, 0], b @ [0, 0, 1]), b @ [1, 0, 0])


@pytest.mark.parametrize("phi", [0.0, 30.0, -135.0])
def test_a_body_fixed_direction_is_the_same_inertial_direction_through_both_frames(phi):
    """A spring's azimuth (from the project's y toward z) is azimuth + phi from RocketPy's body
    x toward y; through the flight's attitude both name one inertial direction.  The imbalance
    direction (the lower stage's principal axis, tilted in the project's x-z plane) likewise."""
    k = quat_to_matrix(_random_quat())
    b = project_to_rocketpy(phi)
    for azimuth in np.radians([0.0, 45.0, 135.0, 250.0]):
        in_project = np.array([0.0, math.cos(azimuth), math.sin(azimuth)])
        a = azimuth + math.radians(phi)
        in_rocketpy = np.array([math.cos(a), math.sin(a), 0.0])      # built in RocketPy's terms
        assert np.allclose(k @ b @ in_project, k @ in_rocketpy, atol=1e-14)
    tilt = 0.003                                                      # rad, toward +z_project
    principal = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    rp = np.array([-math.sin(tilt) * math.sin(math.radians(phi)),
                   math.sin(tilt) * math.cos(math.radians(phi)), math.cos(tilt)])
    assert np.allclose(k @ b @ principal, k @ rp, atol=1e-14)


@pytest.mark.parametrize("phi", [0.0, 30.0, -135.0])
def test_rates_map_both_ways_and_give_one_inertial_angular_velocity(phi):
    k = quat_to_matrix(_random_quat())
    for _ in range(5):
        pqr = RNG.normal(size=3)
        w = to_rocketpy_body(pqr, phi)
        assert w[2] == pytest.approx(pqr[0])                           # w3 = p, the roll
        assert np.allclose(to_project_body(w, phi), pqr, atol=1e-15)
        assert np.allclose(to_rocketpy_body(to_project_body(w, phi), phi), w, atol=1e-15)
        assert np.allclose(k @ w, k @ project_to_rocketpy(phi) @ pqr, atol=1e-15)


def test_quaternion_algebra_matches_the_matrices():
    for _ in range(5):
        a, b = _random_quat(), _random_quat()
        assert np.allclose(quat_to_matrix(quat_multiply(a, b)), quat_to_matrix(a) @ quat_to_matrix(b))
        q = matrix_to_quat(quat_to_matrix(a), near=a)
        assert np.allclose(q, a, atol=1e-14)
    # a turn about body z by 90 deg takes body x to inertial y
    q = np.array([math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)])
    assert np.allclose(quat_to_matrix(q) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_attitude_from_constant_rates_is_the_rigid_rotation():
    """Independent closed form: constant body rates ω turn the body by exp([ω×] t) (Rodrigues)."""
    t = np.linspace(0.0, 0.5, 501)
    w = np.array([25.0, 0.3, -0.2])
    quats = attitude_history(t, *[np.full_like(t, x) for x in w])
    axis, angle = w / np.linalg.norm(w), np.linalg.norm(w) * t[-1]
    ax = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    expected = np.eye(3) + math.sin(angle) * ax + (1 - math.cos(angle)) * ax @ ax
    assert np.allclose(quat_to_matrix(quats[-1]), expected, atol=1e-9)


def test_attitude_history_carries_the_upper_stages_angular_momentum():
    """The separation's own inertial output: C(t) I1 ω1(t) from the integrated attitude equals
    the upper stage's angular momentum the exact model gives in the frame of t = 0 (through the
    rails, the release and free flight)."""
    r = simulate(load_vehicle("examples/kestrel.toml"), model="exact")
    quats = attitude_history(r.t, r.p1, r.q1, r.r1)
    t, first = np.unique(r.t, return_index=True)
    last = len(r.t) - 1 - np.unique(r.t[::-1], return_index=True)[1]
    inertia = r.vehicle.upper.inertia_tensor()
    for j in range(0, len(t), max(1, len(t) // 40)):
        i = last[j]
        w = np.array([r.p1[i], r.q1[i], r.r1[i]])
        h = quat_to_matrix(quats[j]) @ inertia @ w
        assert np.allclose(h, r.upper_angular_momentum[i], rtol=0, atol=1e-7 * np.linalg.norm(h))


# ------------------------------------------------------------------ the state file
def test_state_round_trips_through_json(tmp_path):
    s = _state(roll_offset_deg=20.0)
    path = tmp_path / "s.json"
    s.to_json(path)
    back = read_staging_state(path)
    assert back == s
    assert np.allclose(back.body_rates_project, to_project_body(s.body_rates_rad_s, 20.0))


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.pop("mach"), r"s\.json: mach = None: missing"),
    (lambda d: d.pop("quaternion"), r"s\.json: quaternion = None: missing"),
    (lambda d: d.update(body_rates_rad_s=[1, 2]), r"body_rates_rad_s = .*list of 3 numbers"),
    (lambda d: d.update(time_s="3"), r"time_s = '3': must be a number"),
    (lambda d: d.update(quaternion=[0, 0, 0, 0]), r"quaternion = .*not all 0"),
    (lambda d: d.update(format="x"), r"format = 'x': must be 'stagesep-staging-state'"),
    (lambda d: d.update(mach=-1), r"mach = -1: must be >= 0"),
    (lambda d: d.update(spin=3), r"spin = 3: unknown key"),
])
def test_a_bad_or_incomplete_state_file_names_the_key(tmp_path, edit, match):
    d = _state().to_dict()
    edit(d)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(d))
    with pytest.raises(InputError, match=match):
        read_staging_state(path)


def test_at_staging_sets_spin_rates_and_forward_speed():
    v = load_vehicle("examples/kestrel.toml")
    s = _state(roll_offset_deg=90.0)
    staged = at_staging(v, s)
    p, q, r = to_project_body(s.body_rates_rad_s, 90.0)
    assert (staged.conditions.spin, staged.conditions.q0, staged.conditions.r0) == (p, q, r)
    assert (q, r) == pytest.approx((-0.02, -0.01))                  # turned by 90 deg
    axial = (quat_to_matrix(s.quaternion).T @ s.velocity_m_s)[2] / FT_M
    assert staged.conditions.u1 == pytest.approx(axial)             # dx0 = 0: released from rest
    assert staged.upper == v.upper and staged.guide == v.guide
    with pytest.raises(InputError, match=r"w3, the spin\) = -25.0: must be > 0"):
        at_staging(v, _state(body_rates_rad_s=(0.0, 0.0, -25.0)))


# ------------------------------------------------------------------ the CLI
def test_cli_run_takes_a_staging_state(tmp_path, capsys):
    from stagesep_core.cli import main

    s = _state(body_rates_rad_s=(0.01, 0.02, 20.0))
    path = tmp_path / "state.json"
    s.to_json(path)
    assert main(["run", "--vehicle", "examples/kestrel.toml", "--staging-state", str(path),
                 "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    want = simulate(at_staging(load_vehicle("examples/kestrel.toml"), s)).summary()
    assert got["upper_lateral_rate_at_rear_release_deg_s"] == pytest.approx(
        want["upper_lateral_rate_at_rear_release_deg_s"], rel=1e-12)


@pytest.mark.parametrize("content, extra, match", [
    (None, [], "--staging-state = .*file not found"),
    ("{", [], "--staging-state = .*not JSON"),
    ('{"format": "stagesep-staging-state", "version": 1}', [], "time_s = None: missing"),
    ("ok", ["--spin", "3"], "--spin = '3': cannot be combined with --staging-state"),
])
@pytest.mark.parametrize("command", ["run", "check"])
def test_cli_bad_state_file_is_one_line_input_error(tmp_path, capsys, content, extra, match, command):
    from stagesep_core.cli import main

    path = tmp_path / "state.json"
    if content == "ok":
        _state().to_json(path)
    elif content is not None:
        path.write_text(content)
    args = [command, "--staging-state", str(path), *extra]
    if command == "check":
        args += ["--requirements", "examples/scanner-requirements.toml", "--samples", "0"]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and __import__("re").search(match, err), err


# ------------------------------------------------------------------ the hand-over
def _symmetric_kestrel():
    """Kestrel without its imbalance and tail-off: the separation adds no tip-off."""
    v = load_vehicle("examples/kestrel.toml")
    return v.replace(lower_ixz=0.0, separation=SeparationSystem(springs=v.separation.springs))


def test_zero_tipoff_hands_over_the_combined_vehicles_attitude_and_rates():
    s = _state(body_rates_rad_s=(0.0, 0.0, 25.0), roll_offset_deg=30.0)
    v = at_staging(_symmetric_kestrel(), s)
    r = simulate(v, model="exact")
    assert np.max(np.hypot(r.q1, r.r1)) < 1e-9                    # no tip-off
    ini = upper_stage_initial_solution(r, s)
    dt = ini[0] - s.time_s
    assert np.allclose(ini[11:], s.body_rates_rad_s, atol=1e-9)
    # the combined vehicle's attitude, turned about its roll axis (body z) by the spin
    expected = quat_to_matrix(s.quaternion) @ _rot_z(25.0 * dt)
    assert np.allclose(quat_to_matrix(ini[7:11]), expected, atol=1e-9)
    assert np.allclose(ini, upper_stage_initial_solution(r, s, tipoff=False), atol=1e-9)
    with pytest.raises(InputError, match="must be the state the separation started from"):
        upper_stage_initial_solution(r, _state(body_rates_rad_s=(0.0, 0.0, 20.0)))


def test_handover_translation_momentum_share():
    """The upper stage's c.g. moves off the system c.g. at m2/m_t of the relative velocity,
    along the axis; with no thrust the springs' work is the relative motion's energy
    (mu = 0: friction does none), ½ m12 Δẋ² = W (independent of the share)."""
    s = _state(body_rates_rad_s=(0.0, 0.0, 25.0))
    v = at_staging(_symmetric_kestrel().replace(mu=0.0), s)
    r = simulate(v, model="exact")
    ini = upper_stage_initial_solution(r, s, gravity=0.0)
    dt = ini[0] - s.time_s
    axis = quat_to_matrix(s.quaternion) @ [0, 0, 1]
    rel = np.asarray(ini[4:7]) - np.asarray(s.velocity_m_s)
    share = v.lower.mass / (v.upper.mass + v.lower.mass)
    assert np.allclose(rel, axis * share * r.dx[-1] * FT_M, atol=1e-12)
    assert 0.5 * v.reduced_mass * r.dx[-1] ** 2 == pytest.approx(v.separation.spring_work(), rel=1e-6)
    moved = np.asarray(ini[1:4]) - np.asarray(s.position_m) - np.asarray(s.velocity_m_s) * dt
    assert np.allclose(moved, axis * share * (v.guide.l1 + r.l3[-1]) * FT_M, atol=1e-12)


# ------------------------------------------------------------------ a set of states (item 6)
def test_a_set_of_states_round_trips_and_names_a_bad_one(tmp_path):
    from stagesep_core.trajectory import read_staging_states, write_staging_states

    states = [_state(body_rates_rad_s=(0.0, 0.01 * k, 20.0 + k)) for k in range(4)]
    path = tmp_path / "set.json"
    write_staging_states(states, path)
    assert read_staging_states(path) == states
    data = json.loads(path.read_text())
    del data["states"][2]["mach"]
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"set\.json: states\[2\]\.mach = None: missing"):
        read_staging_states(path)
    with pytest.raises(InputError, match="at least one"):
        write_staging_states([])


# ------------------------------------------------------------------ the extra
def test_the_core_and_the_cli_never_import_rocketpy():
    import subprocess
    import sys

    code = ("import sys, stagesep_core.trajectory, stagesep_core.trajectory.plots, "
            "stagesep_core.trajectory.example, stagesep_core.cli.run, stagesep_core.cli.check; "
            "assert 'rocketpy' not in sys.modules, 'rocketpy imported'")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr


def test_what_needs_rocketpy_says_so_in_one_line_naming_the_extra(monkeypatch):
    import sys

    from stagesep_core import trajectory
    from stagesep_core.trajectory.example import example_rockets

    monkeypatch.setitem(sys.modules, "rocketpy", None)          # as if not installed
    for call in (trajectory.require_rocketpy,
                 lambda: example_rockets(load_vehicle("examples/kestrel.toml"))):
        with pytest.raises(ImportError) as info:
            call()
        text = str(info.value)
        assert "\n" not in text and "pip install 'stagesep[trajectory]'" in text


def test_cli_check_takes_a_staging_state(tmp_path, capsys):
    """check's nominal is the vehicle at the state's conditions (Scanner here)."""
    from stagesep_core import scanner
    from stagesep_core.cli import main

    s = _state(body_rates_rad_s=(0.0, 0.01, 2.0))
    path = tmp_path / "state.json"
    s.to_json(path)
    code = main(["check", "--staging-state", str(path), "--requirements",
                 "examples/scanner-requirements.toml", "--samples", "0", "--json"])
    assert code in (0, 4)
    rows = {r["key"]: r for r in json.loads(capsys.readouterr().out)["rows"]}
    key = "upper_lateral_rate_at_rear_release_deg_s"
    want = simulate(at_staging(scanner(1), s)).summary()[key]
    assert rows[key]["nominal"] == pytest.approx(want, rel=1e-6)
    assert want != pytest.approx(simulate(scanner(1)).summary()[key], rel=1e-2)   # it moved
