"""Robust tuning of the shoe spacing (stagesep_core.studies.design)."""

import numpy as np
import pytest

from stagesep_core import montecarlo as mc
from stagesep_core import orderstats, scanner
from stagesep_core.studies.design import RATE_KEY, robust_spacing
from stagesep_core.inputs.vehicle import InputError


@pytest.fixture(scope="module")
def tuning():
    return robust_spacing(scanner(1), [2.0, 3.5, 5.0], samples=60, probability=0.9,
                          confidence=0.9, model="corrected", progress=False)


def test_bound_is_the_order_statistic_of_the_same_samples(tuning):
    # The bound at each spacing is the rank-r sample of a Monte Carlo with only spin and
    # dx0 dispersed, on the same seeds (common random numbers).
    disp = {k: v for k, v in mc.default_dispersions().items() if k in tuning.scatter}
    for i, s in enumerate(tuning.spacing):
        res = mc.monte_carlo(60, 1, dispersions=disp, vehicle=scanner(1, shoe_spacing=s),
                             model="corrected", progress=False)
        x = np.sort(res.column(RATE_KEY))
        r = orderstats.upper_bound_rank(60, 0.9, 0.9)
        assert tuning.rate_bound[i] == x[r - 1]
        assert tuning.rate_median[i] == pytest.approx(np.median(x))
        assert tuning.rate_bound[i] >= tuning.rate_median[i]
        # only spin and dx0 vary
        assert np.ptp(res.column("mu")) == 0 and np.ptp(res.column("spin_rad_s")) > 0


def test_best_and_boundary_flag(tuning):
    assert tuning.best == int(np.argmin(tuning.rate_bound))
    assert tuning.at_boundary == (tuning.best in (0, 2))


def test_too_few_samples_gives_no_bound():
    t = robust_spacing(scanner(1), [2.0, 3.0], samples=5, model="corrected", progress=False)
    assert np.isnan(t.rate_bound).all()      # 5 < min_samples(0.99865, 0.9) = 1705


def test_bad_input():
    with pytest.raises(InputError, match="spacings"):
        robust_spacing(scanner(1), [2.0], samples=10, model="corrected")
    with pytest.raises(InputError, match="scatter"):
        robust_spacing(scanner(1), [2.0, 3.0], scatter=("conditions.nonesuch",), samples=10,
                       model="corrected")
