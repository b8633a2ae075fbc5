"""The registries: outputs, statuses, models -- one definition each, every list derived."""

from __future__ import annotations

import pytest

from stagesep_core import outputs, plots, plots_margins, requirements, units, verdict
from stagesep_core.models import headline
from stagesep_core.inputs.parameters import InputError


def test_every_output_list_derives_from_the_registry():
    keys = tuple(o.key for o in outputs.OUTPUTS)
    assert headline.HEADLINE_KEYS == keys and requirements.KNOWN_OUTPUT_KEYS == keys
    assert set(headline.HEADLINE_UNITS) == set(units.HEADLINE_QUANTITY) == set(keys)
    assert set(plots.HEADLINE_LABELS) == set(plots.HEADLINE_FORMATS) == set(keys)
    assert set(plots_margins.SHORT) == set(keys)
    for o in outputs.OUTPUTS:
        assert o.quantity in units.QUANTITIES, o.key
        # the key's name ends in the unit of its quantity (CSV columns are renamed by it)
        suffix_quantity = units.unit_suffix(o.key)[1]
        assert (suffix_quantity in (o.quantity, None) or o.quantity == "percent"
                or units.unit(suffix_quantity, "US") == units.unit(o.quantity, "US")), o.key
        assert verdict.label_and_unit(o.key) == (o.label, units.unit(o.quantity, "US"))


def test_exact_only_keys_are_those_needing_attitudes():
    assert headline.EXACT_ONLY_KEYS == tuple(o.key for o in outputs.OUTPUTS
                                             if outputs.ATTITUDES in o.requires)
    assert "clearance_min_ft" in headline.EXACT_ONLY_KEYS


def test_headline_row_fills_every_column_by_key():
    """headline_row writes each registry column once (no positional gap or overlap)."""
    import numpy as np

    from stagesep_core import scanner
    from stagesep_core.models.params import params_from_vehicle

    ev = headline.event_values()
    ev[:] = 1.0
    out = np.full(len(headline.HEADLINE_KEYS), -12345.0)
    headline.headline_row(ev, params_from_vehicle(scanner(1)), out)
    assert not np.any(out == -12345.0)
    # the columns' layout is the registry's keys (issue 21: no index written by position)
    assert headline.H._fields == headline.HEADLINE_KEYS
    assert sorted(headline.H) == list(range(len(headline.HEADLINE_KEYS)))


def test_label_of_a_name_outside_the_registry_comes_from_its_suffix():
    assert verdict.label_and_unit("gap_at_rear_release_ft") == ("gap at rear release", "ft")
    assert verdict.label_and_unit("closing_speed_ft_s") == ("closing speed", "ft/s")
    assert verdict.label_and_unit("nothing") == ("nothing", "")


def test_availability_rule_names_the_key_and_why():
    assert outputs.unavailable("coning_angle_at_rear_release_deg", (), False) == ""
    assert "exact" in outputs.unavailable("upper_momentum_pointing_deg", (), True)
    why = outputs.unavailable("clearance_min_ft", {outputs.ATTITUDES}, False)
    assert "clearance geometry" in why and "exact" not in why
    assert outputs.unavailable("clearance_min_ft", {outputs.ATTITUDES}, True) == ""
    with pytest.raises(InputError, match="output = 'nonesuch': must be a headline key"):
        outputs.unavailable("nonesuch", (), True)
    with pytest.raises(InputError, match="clearance_min_ft.*model 'corrected'"):
        outputs.check_available(["t_rear_release_s", "clearance_min_ft"], "corrected", (), True)


# --------------------------------------------------------------------------- statuses
def test_status_codes_are_disjoint_and_each_has_one_text():
    from stagesep_core import engine, statuses
    from stagesep_core.runs import runner as runs

    assert engine.STATUS_TEXT is statuses.TEXT
    runner = {statuses.INVALID, statuses.SPIN_REVERSED, statuses.NONFINITE,
              statuses.INTEGRATION, statuses.FAILED}
    assert all(90 <= c <= 99 for c in runner)
    engine_codes = set(statuses.TEXT) - runner - {statuses.OK}
    assert all(1 <= c <= 29 for c in engine_codes)
    # the defect: 21 meant both "phase 3: no event" and "non-finite output"
    assert statuses.text(21).startswith("phase 3") and "not finite" in statuses.text(statuses.NONFINITE)
    import numpy as np

    t = runs.Table(columns=("x",), data=np.zeros((2, 1)), status=np.array([21, statuses.NONFINITE]))
    assert t.status_text(0) != t.status_text(1)


def test_trust_rule_at_the_source_one_case_and_batch():
    """Spin reversed before rear release: summary() and simulate_batch say so (were status 0)."""
    import math

    from stagesep_core import engine, scanner, simulate, statuses

    v = scanner(1, spin=1e-3)
    r = simulate(v, model="corrected")
    code, why = r.trust()
    assert code == statuses.SPIN_REVERSED and "spin at rear release not positive" in why
    s = r.summary()
    assert s["status"] == why and math.isnan(s["coning_angle_at_rear_release_deg"])
    assert r.summary(trusted_only=False)["coning_angle_at_rear_release_deg"] < 0.0
    out = engine.simulate_batch([v, scanner(1)], model="corrected")
    assert list(out.status) == [statuses.SPIN_REVERSED, 0]
    assert math.isnan(out.data[0, 12]) and out.data[1, 12] > 0.0
    assert simulate(scanner(1), model="corrected").summary()["status"] == "ok"


def test_simulate_batch_refuses_a_non_sequence():
    from stagesep_core import engine

    with pytest.raises(InputError, match="vehicles_or_params = 'x'"):
        engine.simulate_batch("x")


# --------------------------------------------------------------------------- model table
def test_model_table_is_the_one_list_of_models():
    from stagesep_core import MODELS, engine, simulate
    from stagesep_core.models import table

    assert MODELS == table.MODELS == ("exact", "longren", "corrected")
    assert set(engine.batch_models()) == set(table.BATCH_MODELS) == {"exact", "corrected"}
    assert engine.default_model() == table.DEFAULT_MODEL == "exact"
    from stagesep_core import scanner

    with pytest.raises(InputError, match="model = 'nonesuch': must be one of exact, longren"):
        simulate(scanner(1), model="nonesuch")


def test_available_outputs_known_before_a_run():
    from stagesep_core import scanner
    from stagesep_core.models.table import available_outputs, check_outputs, unavailable_outputs

    v = scanner(1)
    assert "upper_momentum_pointing_deg" in available_outputs("exact", v)
    assert "clearance_min_ft" not in available_outputs("exact", v)          # no geometry
    assert set(unavailable_outputs("corrected", v)) == set(outputs.EXACT_ONLY_KEYS)
    with pytest.raises(InputError, match="requirement = 'upper_momentum_pointing_deg'.*'longren'"):
        check_outputs(["upper_momentum_pointing_deg"], "longren", v, what="requirement")


# --------------------------------------------------------------------------- layers
def _import_graph():
    """{module: {(imported module, name or None)}} from the code, function-local imports included."""
    import ast
    import pathlib

    root = pathlib.Path(__file__).resolve().parents[1] / "stagesep_core"
    mods = {}
    for p in root.rglob("*.py"):
        parts = list(p.relative_to(root.parent).with_suffix("").parts)
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    graph = {}
    for m, p in mods.items():
        pkg = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        edges = set()
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(base + ([node.module] if node.module else []))
                elif (node.module or "").startswith("stagesep_core"):
                    base = node.module
                else:
                    continue
                for a in node.names:
                    full = f"{base}.{a.name}"
                    edges.add((full, None) if full in mods else (base, a.name))
            elif isinstance(node, ast.Import):
                edges |= {(a.name, None) for a in node.names if a.name.startswith("stagesep_core")}
        graph[m] = {e for e in edges if e[0] in mods and e[0] != m}
    return graph, {m for m, p in mods.items() if p.name == "__init__.py"}


def test_engine_imports_no_model_and_there_are_no_import_circles():
    graph, packages = _import_graph()
    assert not [(m, t) for m, es in graph.items() for t, _ in es
                if m.startswith("stagesep_core.engine") and t.startswith("stagesep_core.models")]
    # circles among modules (package __init__ files only re-export)
    g = {m: {t for t, _ in es if t not in packages} for m, es in graph.items() if m not in packages}
    seen, stack, cycles = {}, [], []

    def visit(v):
        seen[v] = "open"
        stack.append(v)
        for w in g.get(v, ()):
            if seen.get(w) == "open":
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in seen:
                visit(w)
        stack.pop()
        seen[v] = "done"

    for v in sorted(g):
        if v not in seen:
            visit(v)
    assert cycles == []


#: The layers, in the order data flows (docs/architecture.md): a module imports only its own
#: layer and those before it.  The package-top infrastructure (atomicio, signals, exitcodes,
#: _jit) sits just above inputs/; the package's __init__ and __main__ only re-export.
LAYERS = ("inputs", "_top", "engine", "models", "runs", "trajectory", "studies", "figures", "cli")


def _layer(module: str):
    parts = module.split(".")
    if len(parts) == 1 or parts[1] == "__main__":
        return None                                 # stagesep_core itself: re-exports only
    if len(parts) == 2 and parts[1] not in LAYERS:
        return LAYERS.index("_top")
    return LAYERS.index(parts[1])


def test_imports_follow_the_layer_order():
    """inputs -> engine -> models -> runs -> studies -> figures -> cli, function-local imports
    included; figures import neither engine nor runs; statistics nothing of runs, engine,
    models."""
    graph, _ = _import_graph()
    against = []
    for m, es in graph.items():
        for t, _ in es:
            lm, lt = _layer(m), _layer(t)
            if lm is not None and lt is not None and lt > lm:
                against.append((m, t))
            if m.startswith("stagesep_core.figures") and t.split(".")[1] in ("engine", "runs"):
                against.append((m, t))
            if m.startswith("stagesep_core.studies.statistics") and t.split(".")[1] in (
                    "runs", "engine", "models"):
                against.append((m, t))
    assert against == []
    # the test sees what it should: a figure's engine import would be caught
    assert _layer("stagesep_core.figures.plots") > _layer("stagesep_core.engine.build")


def test_no_private_name_is_reached_through_a_module_alias():
    """``_mc._params`` (a module imported, then its private name read) is a private import."""
    import ast
    import pathlib

    root = pathlib.Path(__file__).resolve().parents[1] / "stagesep_core"
    graph, _ = _import_graph()
    reached = []
    for p in root.rglob("*.py"):
        parts = list(p.relative_to(root.parent).with_suffix("").parts)
        m = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        tree = ast.parse(p.read_text())
        aliases = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                for a in node.names:
                    if any(t.endswith("." + a.name) and n is None for t, n in graph.get(m, ())):
                        aliases.add(a.asname or a.name)
            elif isinstance(node, ast.Import):
                aliases |= {a.asname for a in node.names
                            if a.asname and a.name.startswith("stagesep_core")}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_")
                    and not node.attr.startswith("__")):
                reached.append(f"{m}: {node.value.id}.{node.attr}")
    assert reached == []


def test_no_model_named_outside_the_model_table():
    """What a model can do is read from models/table.py (attitudes, separation system, which
    dispersion slots apply), never decided by its name: outside models/ no code compares a
    model name or writes a list of them (docstrings and comments are prose; the default
    model is models.table.DEFAULT_MODEL)."""
    import ast
    import pathlib

    from stagesep_core.models.table import MODELS

    root = pathlib.Path(__file__).resolve().parents[1] / "stagesep_core"
    found = []
    for p in sorted(root.rglob("*.py")):
        if p.relative_to(root).parts[0] == "models":
            continue
        tree = ast.parse(p.read_text())
        docs = {id(n.body[0].value) for n in ast.walk(tree)
                if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and n.body and isinstance(n.body[0], ast.Expr)
                and isinstance(n.body[0].value, ast.Constant)}
        found += [f"{p.relative_to(root)}:{n.lineno}: {n.value!r}" for n in ast.walk(tree)
                  if isinstance(n, ast.Constant) and n.value in MODELS and id(n) not in docs]
    assert found == []


#: Private imports left in files other helpers own (helper B splits models/exact.py); the
#: integrator empties this after the merge.
PENDING_PRIVATE = set()


def test_no_module_imports_another_modules_private_names():
    graph, _ = _import_graph()
    private = {(m, n) for m, es in graph.items() for _, n in es
               if n and n.startswith("_") and not n.startswith("__")}
    assert private <= PENDING_PRIVATE, private - PENDING_PRIVATE


# --------------------------------------------------------------------------- one-X helpers
def test_a_binary_requirements_file_is_bad_input(tmp_path):
    """Was "internal error", exit 1 (its own TOML reader let UnicodeDecodeError through)."""
    from stagesep_core.cli import main
    from stagesep_core.studies.requirements import load_requirements

    path = tmp_path / "req.toml"
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(InputError, match="--requirements = .*not UTF-8 text"):
        load_requirements(path)
    assert main(["check", "--requirements", str(path)]) == 2


def test_one_toml_reader_one_json_rule_one_version():
    import importlib.metadata

    import numpy as np

    import stagesep_core
    from stagesep_core import atomicio, tomlio, vehicle_io

    assert vehicle_io.read_toml is tomlio.read_toml
    assert stagesep_core.__version__ == importlib.metadata.version("stagesep")
    assert atomicio.json_safe({"a": [np.float64("nan"), 1.0, np.inf], "b": np.float64(2.0)}) \
        == {"a": [None, 1.0, None], "b": 2.0}


def test_worked_example_add_an_output_is_one_record(tmp_path):
    """docs/architecture.md, "Add an output": on a scratch copy of the package, one record
    appended to OUTPUTS reaches summary(), the trust rule, the units, the labels and the
    requirement keys (until the code that measures it is written, the trust rule refuses
    every result, naming the key: no silent NaN column)."""
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    pkg = tmp_path / "stagesep_core"
    shutil.copytree(root / "stagesep_core", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    src = (pkg / "inputs" / "outputs.py").read_text()
    record = '    Output("gap_at_rear_release_ft", "gap at rear release", "gap at rear release", "length", ".4f"),\n)'
    (pkg / "inputs" / "outputs.py").write_text(src.replace("\n)\n\n#: ``{key: Output}``.",
                                                "\n" + record + "\n\n#: ``{key: Output}``.", 1))
    code = """
import math
from stagesep_core import scanner, simulate, units, plots, plots_margins, requirements
from stagesep_core.models.headline import HEADLINE_UNITS
k = "gap_at_rear_release_ft"
s = simulate(scanner(1), model="corrected", free_flight_time=0.0).summary()
assert math.isnan(s[k]) and s["status"] == f"no result: {k} not finite", s
assert units.column(k, "SI") == ("gap_at_rear_release_m", units.factor("length", "SI"))
assert HEADLINE_UNITS[k] == ("gap at rear release", "ft") and k in plots.HEADLINE_LABELS
assert k in plots_margins.SHORT and k in requirements.KNOWN_OUTPUT_KEYS
print("ok")
"""
    env = dict(os.environ, PYTHONPATH=str(tmp_path), STAGESEP_NO_NUMBA="1")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]


def test_an_untrusted_nominal_is_never_a_pass(capsys):
    """check --spin 1e-3: spin reversed before rear release; was PASS, exit 0 (coning -89.8)."""
    from pathlib import Path

    from stagesep_core.cli import main

    req = Path(__file__).resolve().parents[1] / "examples" / "scanner-requirements.toml"
    rc = main(["check", "--requirements", str(req), "--spin", "1e-3", "--model", "corrected"])
    assert rc == 4 and "PASS" not in capsys.readouterr().out


def test_one_numba_switch_runs_the_batch_engine_as_plain_python():
    """STAGESEP_NO_NUMBA=1 is the one switch: the kernels (_jit) and the batch engine
    (BatchEngine's default) both stay plain Python; was a numba TypingError (compiled engine
    functions calling plain kernels).  Same numbers as the compiled engine to round-off
    (measured: 3e-14 relative for corrected; exact 3.3e-11 on separation_velocity_decrease_pct,
    a difference of two velocities, others <= 6e-12)."""
    import json
    import os
    import subprocess
    import sys

    import numpy as np

    from stagesep_core import engine, scanner
    import stagesep_core.models.table  # noqa: F401 - registers the batch plug-ins

    code = """
import json
from stagesep_core import engine, scanner, _jit
import stagesep_core.models.table
assert not _jit.HAVE_NUMBA and not engine.get_engine("exact").compiled
out = {}
for m in ("corrected", "exact"):
    r = engine.simulate_batch([scanner(1), scanner(2, spin=14.0)], model=m)
    out[m] = [r.data.tolist(), r.status.tolist()]
print(json.dumps(out))
"""
    env = dict(os.environ, STAGESEP_NO_NUMBA="1")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    plain = json.loads(proc.stdout)
    for m in ("corrected", "exact"):
        r = engine.simulate_batch([scanner(1), scanner(2, spin=14.0)], model=m)
        assert engine.get_engine(m).compiled
        assert plain[m][1] == r.status.tolist() == [0, 0]
        np.testing.assert_allclose(np.array(plain[m][0], dtype=float), r.data, rtol=1e-10,
                                   atol=0.0, equal_nan=True)
