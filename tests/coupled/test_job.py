"""The couple job's config: round trip, one-line refusals naming the option, the paper packs' exact numbers."""

import pickle
from dataclasses import asdict

import numpy as np
import pytest

from poregas.coupled import CoupleConfig, triangular_offset
from poregas.coupled.job import plan_couple


def test_config_round_trips_through_a_dict_and_pickles():
    c = CoupleConfig(geometry="triangular-offset", c_move=0.1, sub_box=None, kappa_max=12.0)
    assert CoupleConfig.from_options(asdict(c)) == c
    assert pickle.loads(pickle.dumps(c)) == c
    assert CoupleConfig.from_options({"geometry": "finney-section", "c-move": 0.3}).c_move == 0.3


@pytest.mark.parametrize("options, words", [
    ({"geometry": "triangular-offset", "c_move": -0.1}, "--c-move"),
    ({"geometry": "hexagonal"}, "--geometry"),
    ({"geometry": "triangular-offset", "ny": 2}, "--ny"),
    ({"geometry": "triangular-offset", "colour": 1}, "colour"),
])
def test_config_refuses_bad_values_naming_the_option(options, words):
    with pytest.raises((TypeError, ValueError), match=words):
        CoupleConfig.from_options(options)


def test_plan_refuses_two_inputs_and_a_ladder_that_ends_before_it_starts():
    with pytest.raises(ValueError, match="one of --geometry or --packing"):
        plan_couple({"geometry": "triangular-offset", "packing": "p.xyr"})
    with pytest.raises(ValueError, match="--kappa-max"):
        plan_couple({"geometry": "triangular-offset", "nx": 3, "ny": 3, "curvature_start": 5.0, "kappa_max": 4.0,
                     "dx": 0.08})


def test_triangular_offset_gaps_are_the_lattice_gap_and_the_exact_widened_gap():
    geo = triangular_offset(8, 7, dx=0.04)
    p = geo.params
    assert p["c_lattice"] == pytest.approx(2 / 0.18)
    a, h = 2.18, 2.18 * np.sqrt(3) / 2
    assert p["gap_widened"] == pytest.approx(np.hypot(a / 2, h + 0.1) - 2.0, abs=1e-12)
    # the offset disk's surface gaps to its neighbours: the widened one below, a narrowed one above
    x = geo.packing.centers
    k = int(np.argmin(np.linalg.norm(x - [a / 2, 3 * h + 0.1], axis=1)))
    d = np.linalg.norm(x - x[k], axis=1) - 2.0
    d[k] = np.inf
    assert d.min() == pytest.approx(np.hypot(a / 2, h - 0.1) - 2.0, abs=1e-9)
    assert np.isclose(d, p["gap_widened"], rtol=0, atol=1e-9).sum() == 2  # to the two disks of the row below
    # the grid's y extent runs from the first to the last row of centres: mirror planes through them
    assert geo.grid.origin[1] == pytest.approx(0.0, abs=1e-12)
    assert geo.grid.origin[1] + geo.grid.shape[1] * geo.grid.dx == pytest.approx(6 * h, abs=1e-9)
