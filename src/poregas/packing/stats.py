"""Grain-size statistics: Trask sorting and quantiles on a number basis."""

from __future__ import annotations

import numpy as np


def quantile_diameter(radii: np.ndarray, percent: float) -> float:
    """Grain diameter at ``percent`` of the cumulative number distribution (percent finer).

    Parameters
    ----------
    radii : ndarray
        Grain radii.
    percent : float
        Position in the cumulative distribution, 0-100.
    """
    return float(2.0 * np.percentile(np.asarray(radii, float), percent))


def trask_sorting(radii: np.ndarray) -> float:
    """Trask sorting coefficient ``S0 = sqrt(d75 / d25)`` (number-fraction basis).

    ``d75`` and ``d25`` are the diameters at 75 % and 25 % of the cumulative
    number distribution, so ``S0 >= 1`` and ``S0 = 1`` for equal grains.

    Examples
    --------
    >>> trask_sorting([1.0, 1.0, 1.0])
    1.0
    """
    d75 = quantile_diameter(radii, 75.0)
    d25 = quantile_diameter(radii, 25.0)
    return float(np.sqrt(d75 / d25))
