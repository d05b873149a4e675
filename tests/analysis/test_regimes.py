"""Hydrate-growth regimes along a drainage curve (Fig. 10 criteria)."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.analysis import REGIMES, hydrate_regimes


def test_regimes_switch_at_the_threshold_and_at_half_connected_area():
    c = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    f = np.array([1.0, np.nan, 0.7, 0.5, 0.49])
    out = hydrate_regimes(c, f, threshold_curvature=3.0)
    assert out.tolist() == ["not_limited", "not_limited", "salinity_limited", "salinity_limited", "water_limited"]
    assert set(out) <= set(REGIMES)


def test_regime_fraction_must_be_inside_zero_one():
    with pytest.raises(ValueError, match="f_water"):
        hydrate_regimes(np.ones(2), np.ones(2), 1.0, f_water=1.5)
