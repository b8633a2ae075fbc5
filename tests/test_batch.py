"""Batch engine: analytic two-phase problem, event location, agreement with
the one-case path (``simulate(vehicle, model="corrected")``)."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

from stagesep_core import engine as batch, scanner, simulate
from stagesep_core.runs.result import HEADLINE_KEYS
from stagesep_core.runs.simulate import SeparationStalled
from stagesep_core.inputs.vehicle import InputError

# --------------------------------------------------------------------------
# Analytic test problem (module-level functions: numba compiles them).
#   phase 1: x'' = -w1^2 x, s' = V; ends when s = L1         -> t1 = L1 / V
#   phase 2: x'' = -w2^2 x, s' = V, z' = -k z (z(t1) = 1); ends when z = zthr
#            -> t2 = t1 + ln(1 / zthr) / k
# P = [w1, w2, V, L1, k, zthr, x0]
# --------------------------------------------------------------------------
W1, W2, V, L1, KDEC, ZTHR, X0 = 10.0, 7.0, 2.0, 2.0, 0.5, 0.1, 0.3


def _t_init1(P, y):
    y[0] = P[6]
    y[1] = 0.0
    y[2] = 0.0


def _t_rhs1(t, y, P, dy):
    dy[0] = y[1]
    dy[1] = -P[0] * P[0] * y[0]
    dy[2] = P[2]


def _t_event1(t, y, P):
    return y[2] - P[3]


def _t_to2(t, y1, P, y2):
    y2[0] = y1[0]
    y2[1] = y1[1]
    y2[2] = y1[2]
    y2[3] = 1.0


def _t_rhs2(t, y, P, dy):
    dy[0] = y[1]
    dy[1] = -P[1] * P[1] * y[0]
    dy[2] = P[2]
    dy[3] = -P[4] * y[3]


def _t_event2(t, y, P):
    return P[5] - y[3]


def _t_obs1(t, y, P, out):
    out[0] = y[1]       # v: interior maximum x0 w1 at w1 t = 3 pi / 2
    out[1] = y[0]       # x: maximum x0 at t = 0 (phase start) and at w1 t = 2 pi


def _t_obs2(t, y, P, out):
    out[0] = y[0]       # x: amplitude of the phase-2 oscillation


def _t_headline(t1, y1e, y2s, t2, y2e, t3, y3e, pk1, pk2, pk3, P, out):
    out[0] = t1
    out[1] = t2
    out[2] = y2e[0]
    out[3] = y2e[1]
    out[4] = pk1[0]
    out[5] = pk1[1]
    out[6] = pk2[0]
    out[7] = y1e[2] - P[3]      # event residuals
    out[8] = P[5] - y2e[3]


COLUMNS = ("t1", "t2", "x2", "v2", "peak_v1", "peak_x1", "peak_x2", "res1", "res2")


def analytic_model():
    return batch.BatchModel(
        name="test_analytic", n_phase1=3, n_phase2=4, columns=COLUMNS,
        init1=_t_init1, rhs1=_t_rhs1, event1=_t_event1, to2=_t_to2, rhs2=_t_rhs2,
        event2=_t_event2, headline=_t_headline, obs1=_t_obs1, n_obs1=2, obs2=_t_obs2,
        n_obs2=1, sources=(__file__,), param_names=("w1", "w2", "V", "L1", "k", "zthr", "x0"))


def analytic_solution(w1, w2, v, l1, k, zthr, x0):
    t1 = l1 / v
    t2 = t1 + math.log(1.0 / zthr) / k
    x1, v1 = x0 * math.cos(w1 * t1), -x0 * w1 * math.sin(w1 * t1)
    tau = t2 - t1
    x2 = x1 * math.cos(w2 * tau) + v1 / w2 * math.sin(w2 * tau)
    v2 = -x1 * w2 * math.sin(w2 * tau) + v1 * math.cos(w2 * tau)
    return dict(t1=t1, t2=t2, x2=x2, v2=v2, peak_v1=x0 * w1, peak_x1=x0,
                peak_x2=math.hypot(x1, v1 / w2))


@pytest.fixture(scope="module", params=[
    "interpreted",
    # compiling the engine for the test model takes 10-20 s
    pytest.param("compiled", marks=pytest.mark.slow),
])
def analytic_engine(request):
    """The engine on the analytic model.  By default the engine functions run
    as plain Python (the same source numba compiles; the compiled engine is
    checked against the one-case path below)."""
    return batch.BatchEngine(analytic_model(), compiled=request.param == "compiled")


def test_analytic_two_phase_problem(analytic_engine):
    rng = np.random.default_rng(0)
    n = 8
    P = np.array([rng.uniform(8, 12, n), rng.uniform(5, 9, n), rng.uniform(1.5, 2.5, n),
                  np.full(n, L1), rng.uniform(0.4, 0.6, n), np.full(n, ZTHR),
                  rng.uniform(0.1, 1.0, n)])
    out = analytic_engine.solve(P, rtol=1e-11, atol=1e-13)
    assert np.all(out.status == 0)
    for c in range(n):
        ref = analytic_solution(*P[:, c])
        for key, val in ref.items():
            got = out.column(key)[c]
            assert got == pytest.approx(val, rel=1e-8, abs=1e-9), (c, key)
        # the event states lie on the event surfaces: event(t_e, y_e) ~ 0
        assert abs(out.column("res1")[c]) < 1e-11
        assert abs(out.column("res2")[c]) < 1e-11


def test_analytic_default_tolerance(analytic_engine):
    P = np.array([[W1], [W2], [V], [L1], [KDEC], [ZTHR], [X0]])
    out = analytic_engine.solve(P)           # default rtol (1e-7), ~5 periods of phase 2
    ref = analytic_solution(W1, W2, V, L1, KDEC, ZTHR, X0)
    for key, val in ref.items():
        assert out.column(key)[0] == pytest.approx(val, rel=1e-5, abs=1e-5 * X0), key


def test_peaks_are_of_the_continuous_solution(analytic_engine):
    """Without refinement the peaks are step samples (visibly low); with it
    they are the true maxima."""
    P = np.array([[W1], [W2], [V], [L1], [KDEC], [ZTHR], [X0]])
    ref = analytic_solution(W1, W2, V, L1, KDEC, ZTHR, X0)
    rough = analytic_engine.solve(P, refine_peaks=False)
    fine = analytic_engine.solve(P, refine_peaks=True)
    for key in ("peak_v1", "peak_x2"):
        assert rough.column(key)[0] <= ref[key] + 1e-9
        assert fine.column(key)[0] == pytest.approx(ref[key], rel=1e-6)   # rtol 1e-7
        assert abs(fine.column(key)[0] - ref[key]) < abs(rough.column(key)[0] - ref[key])


def test_immediate_event_and_t_max(analytic_engine):
    # L1 = 0: the phase-1 event holds at t = 0, phase 1 is empty
    P = np.array([[W1], [W2], [V], [0.0], [KDEC], [ZTHR], [X0]])
    out = analytic_engine.solve(P)
    assert out.status[0] == 0 and out.column("t1")[0] == 0.0
    assert out.column("peak_x1")[0] == X0
    # an event that cannot happen before t_max: flagged, row NaN
    P = np.array([[W1], [W2], [V], [1e6], [KDEC], [ZTHR], [X0]])
    out = analytic_engine.solve(P, t_max=1.0)
    assert out.status[0] == 1 and np.isnan(out.data[0]).all()


def test_solve_validates_input(analytic_engine):
    with pytest.raises(InputError, match="rtol"):
        analytic_engine.solve(np.ones((7, 1)), rtol=0.0)
    with pytest.raises(InputError, match="7 rows"):
        analytic_engine.solve(np.ones((6, 2)))
    with pytest.raises(InputError, match="model"):
        batch.get_engine("nonesuch")


# --------------------------------------------------------------------------
# The corrected model against the one-case path
# --------------------------------------------------------------------------
AGREEMENT_CASES = [
    dict(case=1), dict(case=2), dict(case=3),
    dict(case=1, spin=20.0), dict(case=2, spin=45.0, shoe_spacing=5.082),
    dict(case=3, phase1_travel=2.0, mu=0.25), dict(case=1, mu=0.0, dx0=12.0),
    dict(case=2, phase1_travel=0.0),
]


def _rel(a, b, floor=1e-9):
    if math.isnan(a) or math.isnan(b):          # outputs a model does not compute
        return 0.0 if math.isnan(a) and math.isnan(b) else math.inf
    return abs(a - b) / max(abs(b), floor)


def test_corrected_agrees_with_one_case_path():
    vehicles = [scanner(**kw) for kw in AGREEMENT_CASES]
    out = batch.simulate_batch(vehicles, model="corrected")
    assert out.columns == tuple(HEADLINE_KEYS)
    assert np.all(out.status == 0)
    worst = 0.0
    for i, v in enumerate(vehicles):
        ref = simulate(v, model="corrected").summary()
        for j, key in enumerate(HEADLINE_KEYS):
            worst = max(worst, _rel(out.data[i, j], ref[key]))
            assert _rel(out.data[i, j], ref[key]) <= 1e-3, (AGREEMENT_CASES[i], key)
    assert worst < 1e-4   # in practice ~1e-6 (simulate's 1 ms sampling of peaks)


def test_corrected_stall_matches_one_case_path():
    v = scanner(case=1, mu=2.0)
    with pytest.raises(SeparationStalled):
        simulate(v, model="corrected")
    out = batch.simulate_batch([v], model="corrected")
    assert out.status[0] == 3 and np.isnan(out.data[0]).all()
    assert "stalled" in batch.STATUS_TEXT[3]


def test_cases_are_independent_of_their_batch():
    """A case gives the same bits alone or inside any batch (per-case steps)."""
    vehicles = [scanner(case=c, spin=s) for c in (1, 2, 3) for s in (22.0, 31.0)]
    P = batch.params_for(vehicles)
    together = batch.simulate_batch(P).data
    for i in range(P.shape[1]):
        alone = batch.simulate_batch(P[:, i:i + 1]).data
        np.testing.assert_array_equal(alone[0], together[i])
    rev = batch.simulate_batch(np.ascontiguousarray(P[:, ::-1])).data
    np.testing.assert_array_equal(rev[::-1], together)


def test_u1_and_upper_ixz_are_what_the_kernels_see():
    """params_for follows models.params.PARAM_NAMES (u1 does not matter to `corrected`)."""
    a = batch.simulate_batch([scanner(case=1, u1=0.0), scanner(case=1)], model="corrected").data
    np.testing.assert_allclose(a[0], a[1], rtol=0, atol=0)
    lo = scanner(case=1).lower
    b = batch.simulate_batch([scanner(case=1).replace(lower=dataclasses.replace(lo, ixz=0.0))],
                             model="corrected")
    assert not np.allclose(b.data[0], a[0])


# --------------------------------------------------------------------------
# The exact model on the batch engine
# --------------------------------------------------------------------------
def _exact_agreement_cases():
    """Corners and random points of spacing 0.5-3x Scanner's, spin 15-45 rad/s,
    rail travel 0.5-8 ft, mu 0-0.3, cases 1-3."""
    import itertools

    base = scanner(1).guide.shoe_spacing
    out = [dict(case=c, shoe_spacing=base * k, spin=w, phase1_travel=tr, mu=mu)
           for c in (1, 2, 3)
           for k, w, tr, mu in itertools.product((0.5, 3.0), (15.0, 45.0), (0.5, 8.0), (0.0, 0.3))]
    rng = np.random.default_rng(3)
    for _ in range(12):
        out.append(dict(case=int(rng.integers(1, 4)), shoe_spacing=base * rng.uniform(0.5, 3.0),
                        spin=rng.uniform(15, 45), phase1_travel=rng.uniform(0.5, 8.0),
                        mu=rng.uniform(0.0, 0.3)))
    return out


def test_exact_agrees_with_one_case_path():
    """Batch engine (default rtol) against solve_ivp at rtol 1e-10, every headline
    number: <= 1e-4 relative (floor 1e-6 in the key's unit, for numbers near zero)."""
    cases = _exact_agreement_cases()
    vehicles = [scanner(c["case"], **{k: v for k, v in c.items() if k != "case"}) for c in cases]
    out = batch.simulate_batch(vehicles)
    n_ok = 0
    for i, v in enumerate(vehicles):
        try:
            ref = simulate(v, model="exact", free_flight_time=0.0).summary()
        except SeparationStalled as exc:
            assert out.status[i] == (3 if exc.args[0].find("phase 1") >= 0 else 13), cases[i]
            continue
        assert out.status[i] == 0, (cases[i], batch.STATUS_TEXT[int(out.status[i])])
        n_ok += 1
        for j, key in enumerate(HEADLINE_KEYS):
            err = _rel(out.data[i, j], ref[key], floor=1e-6)
            assert err <= 1e-4, (f"{key}: batch {out.data[i, j]!r} vs one-case {ref[key]!r} "
                                 f"({err:.1e} relative) for {cases[i]}")
    assert n_ok >= 50, "most agreement cases must separate"


def test_exact_is_the_default_and_ignores_forward_speed():
    # u1 sits in the state (v2), so it moves the error norm and the steps: at the
    # default tolerance the numbers differ at the 1e-7 level, at 1e-11 at round-off.
    a = batch.simulate_batch([scanner(1, u1=0.0), scanner(1, u1=20000.0), scanner(1)], rtol=1e-11)
    assert np.all(a.status == 0)
    np.testing.assert_allclose(a.data[0], a.data[2], rtol=1e-9)
    np.testing.assert_allclose(a.data[1], a.data[2], rtol=1e-9)
    c = batch.simulate_batch([scanner(1)], model="corrected")
    assert not np.allclose(a.data[2], c.data[0], rtol=1e-6), "default must be exact, not corrected"


def test_exact_stall_matches_one_case_path():
    v = scanner(case=1, mu=2.0)
    with pytest.raises(SeparationStalled):
        simulate(v, model="exact")
    out = batch.simulate_batch([v])
    assert out.status[0] == 3 and np.isnan(out.data[0]).all()


def _corrected_reference_mismatches(tol):
    """(inputs, key, got, stored) of the stored corrected-engine outputs (made before the
    engine became a package) that this process's engine does not reproduce within ``tol``
    (relative; 0: bit for bit)."""
    import json
    from pathlib import Path

    ref = json.loads((Path(__file__).parent / "data" / "corrected_batch_reference.json").read_text())
    rows = ref["rows"]
    vehicles = [scanner(r["inputs"]["case"], **{k: v for k, v in r["inputs"].items() if k != "case"})
                for r in rows]
    out = batch.simulate_batch(vehicles, model="corrected", rtol=ref["rtol"])
    # the stored columns come first; columns added since (issue 10) follow them
    assert out.columns[:len(ref["columns"])] == tuple(ref["columns"])
    bad = []
    for i, r in enumerate(rows):
        assert out.status[i] == r["status"], r["inputs"]
        for j, key in enumerate(ref["columns"]):
            got, want = out.data[i, j], r["values"][key]
            if abs(got - want) > tol * abs(want):
                bad.append((r["inputs"], key, got, want))
    return bad


def test_corrected_batch_outputs_unchanged_to_round_off():
    """In any process: the stored outputs to 1e-8 relative.  The last bits of a kernel
    depend on whether numba compiles it fresh into the engine (where LLVM may contract
    its arithmetic into FMAs) or links it from its cache, and the adaptive steps carry
    such a bit to ~6e-10 in the headline numbers (measured); the strict test below
    compiles from an empty cache, as the stored outputs were made, and wants every bit."""
    assert _corrected_reference_mismatches(1e-8) == []


@pytest.mark.slow          # compiles the corrected engine from an empty numba cache (~20 s)
def test_corrected_batch_outputs_unchanged_bit_for_bit(tmp_path):
    """In a fresh process with an empty numba cache (as the stored outputs were made):
    bit for bit."""
    import subprocess
    import sys

    code = ("import sys; sys.path.insert(0, {tests!r}); import test_batch as t; "
            "bad = t._corrected_reference_mismatches(0.0); print(len(bad), bad[:3])")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    proc = subprocess.run([sys.executable, "-c", code.format(tests=os.path.dirname(__file__))],
                          capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith("0 "), proc.stdout
