"""Hydrate-growth limiting regimes along a drainage curve (the paper's Fig. 10).

Hydrate grows at gas/water interfaces. What limits it depends on where that
interface sits relative to the percolating (connected) water:

``"not_limited"``
    Early drainage, before the gas percolates (``C`` below the threshold
    curvature): nearly all water is connected and the gas/water area is still
    growing; neither CH4 nor H2O supply limits growth (heat removal might).
``"salinity_limited"``
    Past the threshold, most of the gas/water interface is still on the
    connected water (``interface_area_connected_fraction >= f_water``), but the
    connected cluster is ramified, so chloride excluded by growing hydrate must
    diffuse along long, tortuous paths: growth is limited by salinity
    diffusion; gas, water and hydrate can coexist.
``"water_limited"``
    Most of the interface is on disconnected water
    (``interface_area_connected_fraction < f_water``): growth stops when the
    isolated water is used up or too saline; gas coexists with hydrate.

The criteria are the two measurable switches of Fig. 10: the percolation
threshold of the gas and the point where connected water no longer carries
most of the interface (``f_water = 0.5`` by default).
"""

from __future__ import annotations

import numpy as np

REGIMES = ("not_limited", "salinity_limited", "water_limited")


def hydrate_regimes(curvature: np.ndarray, connected_fraction: np.ndarray, threshold_curvature: float,
                    *, f_water: float = 0.5) -> np.ndarray:
    """Label each step of a drainage curve with its hydrate-growth limiting regime.

    Parameters
    ----------
    curvature : ndarray (S,)
        Applied dimensionless curvature.
    connected_fraction : ndarray (S,)
        Fraction of the gas/water area on connected water (NaN where there is
        no interface is treated as fully connected).
    threshold_curvature : float
        Curvature at which Sw falls most steeply (gas percolation).
    f_water : float
        Connected-area fraction below which growth is water limited.

    Returns
    -------
    ndarray of str (S,)
        One of :data:`REGIMES` per step (criteria in the module docstring).

    Examples
    --------
    >>> hydrate_regimes(np.array([1.0, 3.0, 5.0]), np.array([1.0, 0.8, 0.2]), 2.0).tolist()
    ['not_limited', 'salinity_limited', 'water_limited']
    """
    if not 0.0 < f_water < 1.0:
        raise ValueError(f"hydrate_regimes: f_water must be in (0, 1), got {f_water}")
    c = np.asarray(curvature, float)
    f = np.nan_to_num(np.asarray(connected_fraction, float), nan=1.0)
    out = np.where(c < threshold_curvature, REGIMES[0], REGIMES[1]).astype(object)
    out[f < f_water] = REGIMES[2]
    return out.astype(str)
