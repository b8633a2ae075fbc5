"""The registries: outputs, statuses, models -- one definition each, every list derived."""

from __future__ import annotations

import pytest

from stagesep_core import outputs, plots, plots_margins, requirements, units, verdict
from stagesep_core.models import headline
from stagesep_core.parameters import InputError


def test_every_output_list_derives_from_the_registry():
    keys = tuple(o.key for o in outputs.OUTPUTS)
    assert headline.HEADLINE_KEYS == keys and requirements.KNOWN_OUTPUT_KEYS == keys
    assert set(headline.HEADLINE_UNITS) == set(units.HEADLINE_QUANTITY) == set(keys)
    assert set(plots.HEADLINE_LABELS) == set(plots.HEADLINE_FORMATS) == set(keys)
    assert set(plots_margins.SHORT) == set(keys)
    for o in outputs.OUTPUTS:
        assert o.quantity in units.QUANTITIES, o.key
        # the key's name ends in the unit of its quantity (CSV columns are renamed by it)
        assert units.unit_suffix(o.key)[1] in (o.quantity, None) or o.quantity == "percent", o.key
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
    cols = [getattr(headline, n) for n in dir(headline) if n.startswith("H_")]
    assert sorted(cols) == list(range(len(headline.HEADLINE_KEYS)))


def test_label_of_a_name_outside_the_registry_comes_from_its_suffix():
    assert verdict.label_and_unit("spring_energy_ft_lb") == ("spring energy", "ft lb")
    assert verdict.label_and_unit("separation_velocity_ft_s") == ("separation velocity", "ft/s")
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
