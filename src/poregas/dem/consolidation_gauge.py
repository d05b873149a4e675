"""The consolidation test's interior strain gauge: the strain between two grain layers away from the walls.

A laboratory measures a sample's strain between two points inside it (an internal gauge) to avoid the bedding
error of the platens. In the 3-D walled samples the grains packed against each flat wall form a compliant zone
2-3 grains deep (:mod:`poregas.dem.consolidation`), so the whole sample is not Terzaghi's homogeneous layer; the
interior is. The gauge (``ConsolidationConfig(gauge=g)``): the grains whose centres lie within one mean radius of
the heights ``g L`` and ``(1 - g) L`` above the lower wall (``L`` the wall spacing at the start of the step), its
length ``l`` the difference of their mean heights and its strain ``(l_0 - l) / l_0``. The gauge's own

* constrained modulus ``M_g = load / strain`` of the dry load step (the same step as the sample's ``M``),
* permeability ``k_g = mu Q / (A |dp/dz|)`` from the same steady solves as the sample's ``k`` (``dp/dz`` the
  volume-weighted least-squares slope of the domains' pressures against their centroids' heights between the
  gauge's layers; geometric mean of before and after the step),
* porosity ``n_g``, the pore volume of the domains whose centroids lie between the layers over ``A l_0``,

give ``c_v = k_g / (mu (1/M_g + n_g/K_f))``. Terzaghi's layer is the whole ``H_dr`` (the drained layer to the
impermeable wall) with that ``c_v``; the gauge spans depths ``z_1 < z_2`` (drainage lengths below the drained
layer) and its average strain follows

    U_g(T_v) = 1 - sum_m 2 (cos(M_m z_1) - cos(M_m z_2)) / (M_m^2 (z_2 - z_1)) exp(-M_m^2 T_v),

the depth average of Terzaghi's isochrone over the gauge (``z_1 = 0, z_2 = 1`` gives ``U``), with
``U_g = (e - e_0) / (e_inf - e_0)``, ``e_0 = load / (M_g + K_f / n_g)``, ``e_inf = load / M_g``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .consolidation import ConsolidationConfig

__all__ = [
    "gauge_fields",
    "gauge_layers",
    "gauge_length",
    "gauge_properties",
    "terzaghi_gauge_degree",
]


def terzaghi_gauge_degree(tv: np.ndarray, z1: float, z2: float, terms: int = 400) -> np.ndarray:
    """Terzaghi's degree of consolidation of the sub-layer between depths ``z1 < z2`` (fractions of the drainage
    length below the drained face, in [0, 1]): one minus the isochrone's average over it (module docstring).
    ``z1 = 0, z2 = 1`` gives :func:`~poregas.dem.consolidation.terzaghi_degree`. O(terms len(tv))."""
    if not 0.0 <= z1 < z2 <= 1.0:
        raise ValueError(f"terzaghi_gauge_degree: need 0 <= z1 < z2 <= 1, got {z1!r}, {z2!r}")
    tv = np.atleast_1d(np.asarray(tv, dtype=float))
    m = (2 * np.arange(terms) + 1) * math.pi / 2
    w = 2.0 * (np.cos(m * z1) - np.cos(m * z2)) / (m**2 * (z2 - z1))
    return 1.0 - (w * np.exp(-np.outer(tv, m**2))).sum(axis=1)


def gauge_layers(x: np.ndarray, r: np.ndarray, box, gauge: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the grains of the gauge's lower and upper layers: centres within one mean radius of the heights
    ``gauge L`` and ``(1 - gauge) L`` above the lower wall (``box`` a Box or DEM state, ``L`` its wall spacing).
    ValueError naming ``--gauge`` for an empty layer. O(N)."""
    ax = x.shape[1] - 1
    z = x[:, ax] - box.origin[ax]
    length = float(box.lengths[ax])
    rm = float(r.mean())
    layers = tuple(np.flatnonzero(np.abs(z - h * length) < rm) for h in (gauge, 1.0 - gauge))
    if not all(len(ids) for ids in layers):
        raise ValueError(f"--gauge: {gauge:g} puts a gauge layer where no grain centre lies within a mean radius")
    return layers


def gauge_length(x: np.ndarray, layers: tuple[np.ndarray, np.ndarray], axis: int) -> float:
    """The gauge's length: the upper layer's mean height minus the lower one's. O(len(layers))."""
    return float(x[layers[1], axis].mean() - x[layers[0], axis].mean())


def gauge_properties(
    solve: dict, centroid: np.ndarray, volume: np.ndarray, bounds: tuple[float, float], viscosity: float
) -> tuple[float, float]:
    """``(k_g, n_g)`` of the domains whose centroid heights ``centroid`` (T,) lie within ``bounds`` (heights of the
    gauge's layers), from a steady solve's result ``solve`` (:func:`~poregas.dem.fluid_network.permeability`'s,
    with ``viscosity``): ``k_g = mu Q / (A |dp/dz|)``, the slope volume-weighted least squares; ``n_g`` their
    pore volume over the slab's. O(T)."""
    lo, hi = bounds
    sel = (centroid > lo) & (centroid < hi)
    if sel.sum() < 2:
        raise ValueError("--gauge: fewer than two fluid domains between the gauge's layers")
    w, z, p = volume[sel], centroid[sel], solve["pressure"][sel]
    zm, pm = np.average(z, weights=w), np.average(p, weights=w)
    slope = float(np.sum(w * (z - zm) * (p - pm)) / np.sum(w * (z - zm) ** 2))
    k = viscosity * solve["flow"] / (solve["area"] * abs(slope))
    return k, float(w.sum() / (solve["area"] * (hi - lo)))


def gauge_fields(
    table: dict,
    info: dict,
    gauge: dict,
    lengths: np.ndarray,
    config: ConsolidationConfig,
    viscosity: float,
    h_dr: float,
) -> None:
    """Add the interior gauge's columns (``gauge_strain, gauge_degree, gauge_time_factor, gauge_terzaghi``) and
    summary fields (``gauge_*``) to ``table`` and ``info`` in place (:mod:`~poregas.dem.consolidation_gauge`).
    ``lengths``: the gauge's length at the step's start and at every record after it; the depths from the layers'
    heights at the dry rest (the coupled run's start repeats it). O(records terms)."""
    strain = 1.0 - lengths[1:] / lengths[0]
    m_g, n_g = gauge["modulus"], gauge["porosity"]
    e0 = config.load / (m_g + config.bulk_modulus / n_g)
    e_inf = config.load / m_g
    u = (strain - e0) / (e_inf - e0)
    cv = gauge["permeability"] / (viscosity * gauge["storage"])
    tv = cv * table["time"] / h_dr**2
    lo, hi = gauge["before"]
    z1, z2 = (float(np.clip((h_dr - h) / h_dr, 0.0, 1.0)) for h in (hi, lo))
    u_t = terzaghi_gauge_degree(tv, z1, z2)
    window = (tv > 0.005) & (tv < 1.5)
    table.update(gauge_strain=strain, gauge_degree=u, gauge_time_factor=tv, gauge_terzaghi=u_t)
    info.update(
        {
            "gauge": config.gauge,
            "gauge_grains": [len(ids) for ids in gauge["layers"]],
            "gauge_length": float(lengths[0]),
            "gauge_depth": [z1, z2],
            "gauge_modulus": m_g,
            "gauge_permeability": gauge["permeability"],
            "gauge_porosity": n_g,
            "gauge_cv": cv,
            "gauge_strain_undrained": e0,
            "gauge_strain_final": e_inf,
            "gauge_max_u_error": float(np.max(np.abs(u - u_t)[window])) if window.any() else None,
        }
    )
