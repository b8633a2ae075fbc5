"""Outputs by name and force elements written once (issue 21, items 3-4).

The layouts every index derives from (columns, event values, peak observables, kernel
parameters), the worked example of docs/architecture.md "Add an output" done on a scratch
copy, and the force elements applied in both frames (rails, free flight) agreeing on the
same physical forces at the rear-shoe release.
"""

from __future__ import annotations

import inspect
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from stagesep_core.inputs.layout import layout, pairs
from stagesep_core.inputs.outputs import COLUMNS, HEADLINE_KEYS, OUTPUTS
from stagesep_core.models import batch_exact, batch_reduced, headline, params, separation_forces

ROOT = Path(__file__).resolve().parents[1]


def test_layout_is_names_to_indices():
    L = layout("Demo", ("a", "b", "c"))
    assert (L.a, L.c, len(L), L._fields) == (0, 2, 3, ("a", "b", "c"))
    assert pairs(L, layout("Other", ("c", "x", "a"))) == ((0, 2), (2, 0))
    with pytest.raises(ValueError, match="duplicate slot names"):
        layout("Bad", ("a", "b", "a"))


def test_columns_and_event_values_derive_from_the_registry():
    assert COLUMNS._fields == HEADLINE_KEYS
    assert headline.EV._fields == headline.EVENT_VALUES
    direct = {o.key: o.event for o in OUTPUTS if o.event is not None}
    assert headline.DIRECT == tuple((HEADLINE_KEYS.index(k), headline.EVENT_VALUES.index(e))
                                    for k, e in direct.items())
    assert set(direct.values()) <= set(headline.EVENT_VALUES)


@pytest.mark.parametrize("plugin", [batch_exact, batch_reduced])
def test_peak_observables_are_named_event_values(plugin):
    """Each peak observable named like an event value is that event value (take_peaks);
    the others are combined by name in the plug-in's headline (the aft end's)."""
    for obs, slots in ((plugin.OBS1, plugin.PEAKS1), (plugin.OBS2, plugin.PEAKS2)):
        named = [n for n in obs._fields if n in headline.EVENT_VALUES]
        assert slots == tuple((obs._fields.index(n), headline.EVENT_VALUES.index(n))
                              for n in named)
    assert {"friction_peak1"} <= set(plugin.OBS1._fields)
    assert {"lateral_rate_peak", "friction_peak2", "tipoff_peak"} <= set(plugin.OBS2._fields)


def test_parameter_slots_derive_from_their_names():
    """No kernel index written by position: every scalar constant is its slot's index."""
    P = params.PRM
    assert P._fields == params.PARAM_NAMES
    for name in ("m1", "m2", "ixx1", "l1", "mu", "dx0", "ey1", "iyz2", "aft_end", "bore_radius",
                 "sep_on", "n_springs"):
        assert getattr(params, name.upper()) == getattr(P, name) == params.index(name)
    assert params.SPRING0 == P.spring0_station
    assert params.SPRING0 + params.SPRING_STRIDE + params.SPRING.stroke == P.spring1_stroke
    assert params.LOWER_THRUST0 + params.THRUST.time_shift == P.lower_thrust_time_shift
    assert params.UPPER_THRUST0 + params.THRUST_F + 3 == P.upper_thrust_f3


def test_force_elements_are_registered_once():
    """Each element is its module with one act(); act_all applies each, once, in ELEMENTS' order."""
    src = inspect.getsource(separation_forces.act_all)
    calls = [line.strip().split(".act(")[0] for line in src.splitlines() if ".act(" in line]
    assert calls == [m.__name__.rsplit(".", 1)[1] for m in separation_forces.ELEMENTS]
    for m in separation_forces.ELEMENTS:
        assert callable(m.act) and m in separation_forces.SOURCES
    # the frames' code is written once: neither frame applier holds a force law
    for fn in (separation_forces.rail_forces, separation_forces.free_forces):
        body = inspect.getsource(fn)
        assert "thrust_magnitude" not in body and "spring_force" not in body


def _vehicle_with_everything():
    from stagesep_core import load_vehicle
    from stagesep_core.inputs.vehicle import SeparationSystem, ThrustTable

    k = load_vehicle(ROOT / "examples" / "kestrel.toml")
    upper = ThrustTable(time=(0.0, 0.05, 1.0), force=(2.0, 20.0, 20.0), offset_y=0.01,
                        offset_z=-0.02, misalignment_y=0.004, misalignment_z=-0.003)
    lower = ThrustTable(time=(0.0, 0.1, 0.3), force=(9.0, 3.0, 0.0), offset_y=-0.01,
                        misalignment_z=0.002)
    return k.replace(separation=SeparationSystem(springs=k.separation.springs,
                                                 lower_thrust=lower, upper_thrust=upper),
                     upper_cg_offset_y=0.01, upper_cg_offset_z=-0.005, lower_cg_offset_y=0.004)


def test_both_frames_apply_the_same_forces():
    """At a phase-2 state and the free-flight state handed over from it, the two frames give
    each stage the same force (inertial axes), the same moment about its c.g. and each
    spring the same station: one law, two frames."""
    from stagesep_core.models import exact, exact_free

    P = params.params_from_vehicle(_vehicle_with_everything())
    rng = np.random.default_rng(3)
    worst = 0.0
    for t in (0.0, 0.02, 0.07, 0.2):
        y = np.zeros(exact.PHASE2_SIZE)
        y[0:4] = rng.normal(size=4)
        y[0:4] /= np.linalg.norm(y[0:4])
        y[4:10] = rng.normal(size=6)
        y[10], y[11] = 0.02 + 0.05 * t, 3.0                  # springs part-way out
        y[12:16] = 0.01 * rng.normal(size=4)                 # β, γ and their rates
        wk = np.zeros(exact.KANE_WORK)
        exact.kane(y, 2, P, wk, t)
        z = np.empty(exact_free.FREE_SIZE)
        exact.phase2_to_free_state(t, y, P, z)
        fo = np.zeros(20)
        separation_forces.free_forces(t, z, P, fo)
        c_rel = wk[exact.W_C:exact.W_C + 9].reshape(3, 3)     # upper axes -> lower axes
        out = wk[exact.W_SEP:]
        f_upper = c_rel.T @ out[9:12]                        # rails: lower axes
        m_upper = c_rel.T @ out[12:15]
        n = int(P[params.N_SPRINGS])
        pairs_ = [(f_upper, fo[0:3]), (m_upper, fo[3:6]), (out[15:15 + n], fo[12:12 + n])]
        for a, b in pairs_:
            scale = max(1.0, float(np.max(np.abs(b))))
            worst = max(worst, float(np.max(np.abs(a - b))) / scale)
    assert worst < 1e-12, worst


WORKED_EXAMPLE = (   # docs/architecture.md, "Add an output": (file, after this text, insert)
    ("inputs/outputs.py", '    Output("tipoff_moment_peak_ft_lb",',
     '    Output("rear_shoe_force_peak_phase2_lb", "rear-shoe force peak, phase 2",\n'
     '           "rear-shoe force peak, phase 2", "force", ".4g", event="rear_shoe_force_peak2"),\n',
     "before"),
    ("runs/result.py", "        ev[EV.tipoff_peak] = refined_peak(self.tipoff_moment[p2m], t2)\n",
     "        ev[EV.rear_shoe_force_peak2] = refined_peak(np.hypot(self.f1, self.g1)[p2m], t2)\n",
     "after"),
)


@pytest.mark.skipif(sys.platform == "win32", reason="subprocess with PYTHONPATH")
def test_worked_example_add_a_peak_output(tmp_path):
    """The phase-2 rear-shoe force peak added as documented (record + one-case measurement) on
    a scratch copy: summary() gives it, and it is the tip-off moment's peak over l1 (Eq. 61:
    M = l1 (f1² + g1²)^½), to round-off."""
    pkg = tmp_path / "stagesep_core"
    shutil.copytree(ROOT / "stagesep_core", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for rel, anchor, text, where in WORKED_EXAMPLE:
        path = pkg / rel
        src = path.read_text()
        assert src.count(anchor) == 1, (rel, anchor)
        path.write_text(src.replace(anchor, text + anchor if where == "before" else anchor + text))
    code = """
from stagesep_core import scanner, simulate
v = scanner(1)
for model in ("corrected", "exact"):
    s = simulate(v, model=model, free_flight_time=0.0).summary()
    k = s["rear_shoe_force_peak_phase2_lb"]
    ref = s["tipoff_moment_peak_ft_lb"] / v.guide.l1
    assert s["status"] == "ok" and abs(k - ref) <= 1e-12 * ref, (model, k, ref)
print("ok")
"""
    env = dict(os.environ, PYTHONPATH=str(tmp_path), STAGESEP_NO_NUMBA="1")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]
