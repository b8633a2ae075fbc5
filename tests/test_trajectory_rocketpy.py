"""Issue 26 with RocketPy flights (the extra ``stagesep[trajectory]``; skipped without it, run
in CI, which installs it): the state a flight gives equals what staging_state reads, the frames
agree with RocketPy's, the upper stage's continued flight starts from the handed-over state."""

from __future__ import annotations

import numpy as np
import pytest

rocketpy = pytest.importorskip(
    "rocketpy", reason="RocketPy is not installed: the extra stagesep[trajectory] "
                       "(pip install -r requirements-trajectory.lock; .ci/run installs it)")

from stagesep_core import InputError, load_vehicle, simulate  # noqa: E402
from stagesep_core import trajectory as T  # noqa: E402
from stagesep_core.trajectory.example import example_rockets  # noqa: E402

ROW = ["t", "x", "y", "z", "vx", "vy", "vz", "e0", "e1", "e2", "e3", "w1", "w2", "w3"]


@pytest.fixture(scope="module")
def kestrel():
    return load_vehicle("examples/kestrel.toml")


@pytest.fixture(scope="module")
def rockets(kestrel):
    return example_rockets(kestrel, fin_cant_deg=2.0)


def _fly(rockets, max_time):
    return rocketpy.Flight(rocket=rockets.combined, environment=rockets.environment,
                           rail_length=8.0, inclination=84.0, heading=0.0, max_time=max_time,
                           terminate_on_apogee=False)


@pytest.fixture(scope="module")
def flight(rockets):
    return _fly(rockets, rockets.burn_time + 1.0)


def test_state_during_the_burn_is_at_the_cg(flight):
    """During the burn the c.g. lies com_to_cdm behind RocketPy's centre of dry mass, along
    the body axis."""
    t = 1.0
    s = T.staging_state(flight, t)
    cdm = np.array([flight.x(t), flight.y(t), flight.z(t)])
    offset = flight.rocket.com_to_cdm_function(t)
    assert offset > 0.05
    axis = T.quat_to_matrix(s.quaternion) @ [0, 0, 1]
    assert np.allclose(np.asarray(s.position_m) - cdm, -offset * axis, atol=1e-12)
    cm = flight.rocket.center_of_mass(t)
    assert flight.rocket.center_of_dry_mass_position - cm == pytest.approx(offset)


def _flat(state):
    return np.array([state.time_s, *state.position_m, *state.velocity_m_s, *state.quaternion,
                     *state.body_rates_rad_s])


def test_state_at_a_solution_row_is_that_row(flight):
    """After burnout (the c.g. is RocketPy's centre of dry mass, its state's point)."""
    rows = np.array(flight.solution)
    k = int(np.flatnonzero(rows[:, 0] > 4.0)[len(rows[rows[:, 0] > 4.0]) // 2])
    s = T.staging_state(flight, rows[k, 0])
    q = rows[k, 7:11] / np.linalg.norm(rows[k, 7:11])
    assert np.allclose(_flat(s)[:7], rows[k, :7], rtol=1e-12, atol=1e-9)
    assert np.allclose(s.quaternion, q, atol=1e-12)
    assert np.allclose(s.body_rates_rad_s, rows[k, 11:], rtol=1e-12, atol=1e-12)


def test_state_between_rows_is_the_flight_integrated_to_that_time(rockets, flight):
    """A second flight stopped at t (its last row integrated there) against staging_state's
    reading of the longer one (cubic splines through its rows): equal to the interpolation."""
    t = 4.37                     # after burnout: the c.g. is the centre of dry mass
    direct = np.array(_fly(rockets, t).solution[-1])
    assert direct[0] == pytest.approx(t)
    s = _flat(T.staging_state(flight, t))
    scale = np.maximum(np.abs(direct), 1.0)
    # measured 1.1e-5 (RocketPy's rtol 1e-6 and the splines through rows ~0.1 s apart)
    assert np.max(np.abs(s - direct)[1:] / scale[1:]) < 5e-5, dict(zip(ROW, s - direct))


def test_frames_agree_with_rocketpy(flight):
    """The quaternion's matrix is RocketPy's body-to-inertial matrix; at burnout the body z
    axis (the project's x) lies along the velocity; w3 is the roll."""
    from rocketpy.mathutils.vector_matrix import Matrix

    t = 4.0
    s = T.staging_state(flight, t)
    k = np.array(Matrix.transformation(list(s.quaternion)), dtype=float)
    assert np.allclose(T.quat_to_matrix(s.quaternion), k, atol=1e-14)
    axis = k @ T.project_to_rocketpy(0.0) @ [1, 0, 0]
    v = np.asarray(s.velocity_m_s)
    assert np.degrees(np.arccos(axis @ v / np.linalg.norm(v))) < 0.5
    assert s.body_rates_project[0] == pytest.approx(flight.w3(t)) and flight.w3(t) > 5.0


@pytest.fixture(scope="module")
def handed_over(kestrel, flight):
    s = T.staging_state(flight, 4.0)
    r = simulate(T.at_staging(kestrel, s), model="exact")
    return s, r, T.upper_stage_initial_solution(r, s)


def test_continued_flight_starts_from_the_handed_over_state(rockets, handed_over):
    s, r, ini = handed_over
    up = rocketpy.Flight(rocket=rockets.upper, environment=rockets.environment, rail_length=1.0,
                         initial_solution=ini, max_time=ini[0] + 2.0, max_time_step=0.1,
                         terminate_on_apogee=False)
    first = np.array(up.solution[0], dtype=float)
    assert np.allclose(first, ini, rtol=1e-14, atol=1e-14)
    assert up.out_of_rail_time == pytest.approx(ini[0])
    # the flight's own functions read the same state back at its start
    assert np.allclose(_flat(T.staging_state(up, ini[0])), ini, rtol=1e-9, atol=1e-9)
    # and it flies on: higher after 2 s, its attitude continuous with the hand-over
    assert up.z(ini[0] + 2.0) > ini[3]
    assert ini[0] == pytest.approx(s.time_s + r.t[-1])


def test_handover_carries_the_tipoff_rates(handed_over):
    s, r, ini = handed_over
    rates = T.to_project_body(ini[11:], s.roll_offset_deg)
    assert np.allclose(rates, [r.p1[-1], r.q1[-1], r.r1[-1]], atol=1e-12)
    ideal = T.upper_stage_initial_solution(r, s, tipoff=False)
    assert ideal[:7] == ini[:7]
    assert np.allclose(ideal[11:], s.body_rates_rad_s)


def test_end_state_from_the_continued_combined_flight(flight, handed_over):
    s, r, ini = handed_over
    end = T.staging_state(flight, s.time_s + T.separation_end_time(r))
    with_drag = T.upper_stage_initial_solution(r, s, end_state=end)
    # drag and gravity over the separation: the ballistic fall differs by a little, not a lot
    dv = np.linalg.norm(np.subtract(with_drag[4:7], ini[4:7]))
    assert 0.0 < dv < 0.05 * np.linalg.norm(ini[4:7])
    with pytest.raises(InputError, match="end_state.time_s"):
        T.upper_stage_initial_solution(r, s, end_state=s)


def test_states_of_a_set_of_flights(flight, tmp_path):
    states = T.staging_states([flight, flight], [4.0, 4.2])
    assert states == [T.staging_state(flight, 4.0), T.staging_state(flight, 4.2)]
    T.write_staging_states(states, tmp_path / "set.json")
    assert T.read_staging_states(tmp_path / "set.json") == states
