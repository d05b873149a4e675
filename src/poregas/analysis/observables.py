"""Observables of a drainage curve: saturations, interfacial areas, connected fractions, menisci.

Everything is computed from two integers per pore, so the cost is
O(N + events x nodes + steps), never steps x N:

- ``drain_step[p]``: first step at which pore ``p`` holds gas (-1 for sources,
  ``n_steps`` if it is still wet at the last step);
- ``connected_until[p]``: pore ``p`` is wet and part of an escaping wetting
  cluster (wrapping the periodic cell, or holding an outlet pore) at step
  ``s`` exactly when ``s < connected_until[p]``.

Geometric model of the gas/water interface
------------------------------------------
*Throat menisci.* A throat with one drained and one wet pore holds a
meniscus; its area is the open area of the throat (``throat_area``, a flat
meniscus: the cap of a sphere of radius ``2 R_avg / C`` over a throat of
radius ``r`` adds at most a few percent for ``C r / R_avg < 1``). It is on
connected water when its wet pore is connected. A throat whose two pores hold
gas is invaded once the applied curvature exceeds its critical curvature (the
water left in narrower throats belongs to the pendular rings).

*Ring menisci.* Each contact (touching or near-touching grain pair) carries
a pendular ring (or liquid bridge across a gap), shared equally by the pores
around the contact; the share in each drained pore is ring water, with the
toroidal volume and meniscus area of :mod:`poregas.analysis.rings` at the
current curvature. A contact's ring water and area are on connected water
while any of its pores is wet and connected (the partial ring is part of that
pore's water); a fully formed ring (all pores drained) is disconnected.
In 2D networks the rings are the exact liquid bridges between two disks
(:mod:`poregas.analysis.rings2d`): each drained triangle holds the half of
the bridge on its side of the contact's edge; "volumes" are areas and
"areas" meniscus lengths.
The ``rings`` switch of ``drain`` only changes which pores are connected (partial rings joining the
wet pores around a contact into one cluster, or not).

``Sw`` = (volume of wet pores + ring water in drained pores) / total pore volume,
in [0, 1]; it never rises from step to step (pore water only leaves, a
drained pore holds at most its volume of ring water, rings only shrink).
``menisci_connected`` counts the throat menisci whose wet pore is connected
(rings are not counted as menisci; their area is in ``interface_area``).
"""

from __future__ import annotations

import numpy as np

from ..network.network import PoreNetwork
from ._kernels import first_at_least, ring_events, ring_sums, throat_sums
from .rings import BETA_MAX, ring_geometry, ring_tables

#: columns of ``drainage.csv`` (DESIGN.md), in order
CURVE_COLUMNS = (
    "curvature",
    "sw",
    "sw_connected",
    "throats_invaded_fraction",
    "interface_area",
    "interface_area_connected_fraction",
    "menisci_connected",
)

_LOG_STEP = 0.04  # spacing (natural log) of the curvature nodes of the ring sums
_C_FLOOR = 0.1  # rings are evaluated at max(C, _C_FLOOR) (they are held at beta_max there anyway)
_VOLUME_POWER = 2.0  # a small ring's volume falls as C^-2: the weights between grain sizes are exact for it


def step_index(curvature: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Index of the first step whose curvature is >= each value (``len(curvature)`` if none).

    Same as ``numpy.searchsorted(curvature, values, side="left")`` for an
    increasing schedule, in O(1) per value when the schedule is uniform.
    """
    return first_at_least(np.ascontiguousarray(curvature, dtype=float), np.ascontiguousarray(values, dtype=float))


def throat_invasion_step(net: PoreNetwork, curvature: np.ndarray, drain_step: np.ndarray) -> np.ndarray:
    """First step at which each throat holds gas: both its pores drained and ``C >= C_crit`` (S if never).

    Parameters
    ----------
    net : PoreNetwork
    curvature : ndarray (S,)
        Applied curvature of each step, increasing.
    drain_step : ndarray of int (Np,)
        First step at which each pore holds gas (-1 sources, S never).

    Returns
    -------
    ndarray of int64 (Nt,)
        In ``0..S``; ``throats_invaded_fraction`` at step s counts the throats with a value <= s. O(Nt).
    """
    ds = np.asarray(drain_step, np.int64)
    conns = np.asarray(net.throat_conns)
    hi = np.maximum(ds[conns[:, 0]], ds[conns[:, 1]])
    return np.maximum(np.maximum(hi, 0), step_index(curvature, np.asarray(net.throat_c_crit, float)))


def _throat_curves(net: PoreNetwork, curvature: np.ndarray, drain_step: np.ndarray,
                   connected_until: np.ndarray) -> tuple[np.ndarray, ...]:
    """Throat meniscus area and count (total, on connected water) and the invaded and open fractions per step.

    One pass over the throats (:func:`poregas.analysis._kernels.throat_sums`),
    then a cumulative sum over the steps; O(Nt + S) time, O(S) memory beyond
    the inputs.
    """
    n = curvature.size
    open_step = step_index(curvature, np.asarray(net.throat_c_crit, float))
    start, end, inv, opened = throat_sums(_index_array(net.throat_conns), drain_step, connected_until,
                                          np.ascontiguousarray(net.throat_area, dtype=float), open_step, n)
    men_area, men_area_c, men, men_c = np.cumsum((start - end)[:, :-1], axis=1)
    nt = max(net.n_throats, 1)
    return men_area, men_area_c, men, men_c, np.cumsum(inv) / nt, np.cumsum(opened) / nt


def _index_array(a: np.ndarray) -> np.ndarray:
    """A network index array as the kernels take it: int32 or int64, C-contiguous, without a copy where it is."""
    a = np.asarray(a)
    return np.ascontiguousarray(a if a.dtype in (np.int32, np.int64) else a.astype(np.int64))


def _power_weight(f: np.ndarray, step: float, power: float) -> np.ndarray:
    """Weight of the upper of two log-spaced nodes at fraction ``f`` of the way, exact for ``x^-power`` and constants.

    ``(1 - e^(-p h f)) / (1 - e^(-p h))`` for node spacing ``h`` in log x: in
    ``[0, 1]`` and increasing in ``f``, so interpolating a falling table with it
    keeps the result falling.
    """
    return np.expm1(-power * step * f) / np.expm1(-power * step)


def _share_factors(net: PoreNetwork, ptr: np.ndarray, pores: np.ndarray, vmax: np.ndarray,
                   m: np.ndarray) -> np.ndarray:
    """Volume factor of each contact-pore share: at most the pore's own volume of ring water.

    The equal split of a ring among the pores around its contact can give a
    small pore between large grains more ring water at ``beta_max`` than the
    pore holds (about 3 % of the pores of an S0 = 1.45 pack, a few in 10^4
    of an equal-sphere pack); the shares of such a pore are scaled by
    ``V_pore / (sum of its shares at beta_max)``, every other share by 1. Rings
    are largest at ``beta_max``, so a drained pore never holds more water than
    its volume and draining a pore never raises Sw.
    """
    per_inc = np.repeat(vmax / m, np.diff(ptr))
    full = np.bincount(pores, per_inc, minlength=net.n_pores)
    vp = np.asarray(net.pore_volume, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(full > vp, np.maximum(vp, 0.0) / full, 1.0)
    return np.ascontiguousarray(f[pores])


def _still_sum(until: np.ndarray, weight: np.ndarray, n_steps: int) -> np.ndarray:
    """Sum of ``weight`` over the items with ``s < until[i]`` at each step ``s``.

    A suffix sum of non-negative per-step totals: it never rises from step to
    step and is exactly 0 once no item is left (no round-off residue).
    """
    per = np.bincount(np.clip(until, 0, n_steps), weight, minlength=n_steps + 1)
    return np.cumsum(per[::-1])[::-1][1:]


def ring_water(net: PoreNetwork, curvature: np.ndarray, drain_step: np.ndarray, connected_until: np.ndarray,
               *, beta_max: float = BETA_MAX) -> dict[str, np.ndarray]:
    """Ring water volume and ring meniscus area at each step, total and on connected water.

    The volume at a fixed set of rings never rises with the curvature (exactly,
    in floating point), and is within 2e-4 (relative) of the exact toroidal
    ring of each contact (:func:`poregas.analysis.rings.ring_at_curvature`)
    for touching grains; a pore's ring water is at most its volume
    (:func:`_share_factors`). The area is interpolated quadratically in log C
    (within 0.3 % of the exact ring).

    Parameters
    ----------
    net : PoreNetwork
    curvature : ndarray (S,)
        Dimensionless applied curvature at each step.
    drain_step, connected_until : ndarray of int (Np,)
        Per-pore state (module docstring).
    beta_max : float
        Filling-angle cap of the ring model.

    Returns
    -------
    dict with ``volume, area, volume_connected, area_connected`` (each (S,)).
    Memory: O(contact-pore incidences + table), no (contacts x steps) array.
    A 2D network (``net.dim == 2``) takes the exact disk bridges of
    :func:`poregas.analysis.rings2d.bridge_water` instead (areas and meniscus
    lengths).
    """
    if net.dim == 2:
        from .rings2d import bridge_water

        return bridge_water(net, np.asarray(curvature, float), drain_step, connected_until, beta_max=beta_max)
    n_steps = curvature.size
    nc = net.n_contacts
    zero = np.zeros(n_steps)
    if nc == 0:
        return {"volume": zero, "area": zero.copy(), "volume_connected": zero.copy(), "area_connected": zero.copy()}
    ptr = np.asarray(net.contact_pore_ptr, dtype=np.int64)
    pores = np.asarray(net.contact_pores, dtype=np.int64)
    m = np.maximum(np.diff(ptr), 1)
    r = np.asarray(net.grain_radii, float)[np.asarray(net.contact_grains)]
    rh = 2 * r[:, 0] * r[:, 1] / (r[:, 0] + r[:, 1])
    d = np.maximum(np.asarray(net.contact_gap, float), 0.0) / 2 / rh
    rho = rh / net.r_avg
    ceff = np.maximum(np.asarray(curvature, float), _C_FLOOR)
    lc0, lc1 = np.log(ceff.min()), np.log(ceff.max())
    nj = int(np.ceil((lc1 - lc0) / _LOG_STEP)) + 2
    node_c = np.exp(lc0 + _LOG_STEP * np.arange(nj))
    pos = np.maximum.accumulate((np.log(ceff) - lc0) / _LOG_STEP)  # the curvature rises: so does pos
    lr = np.log(rho)
    lr0 = lr.min()
    q = (lr - lr0) / _LOG_STEP
    i0 = np.floor(q).astype(np.int64)
    frac = q - i0
    n_x = int(i0.max()) + nj + 3
    x = np.exp(lc0 + lr0 + _LOG_STEP * np.arange(n_x))
    gmax = float(d.max())
    g = np.linspace(0.0, gmax, 9) if gmax > 0 else np.array([0.0, 1.0])
    gq = d / (g[1] - g[0])
    ig = np.minimum(np.floor(gq).astype(np.int64), g.size - 2)
    wg = gq - ig
    tab_v, tab_a = ring_tables(x, g, beta_max)
    scale_v = rh**3 / m  # each pore holds 1/m of the ring
    scale_a = rh**2 / m
    _, vmax, _ = ring_geometry(np.array(beta_max), d)
    share = _share_factors(net, ptr, pores, np.nan_to_num(np.maximum(vmax, 0.0)) * rh**3, m)
    ev_ptr, ev_k, ev_w, ev_wc, ev_wv, ev_wvc = ring_events(
        ptr, pores, np.ascontiguousarray(drain_step, dtype=np.int64),
        np.ascontiguousarray(connected_until, dtype=np.int64), n_steps, share)
    fv = _power_weight(frac, _LOG_STEP, _VOLUME_POWER)
    vol, area, volc, areac = ring_sums(pos, ceff, ev_ptr, ev_k, ev_w, ev_wc, ev_wv, ev_wvc, i0, frac, fv, ig, wg,
                                       scale_v, scale_a, tab_v, tab_a, node_c)
    return {"volume": vol, "area": area, "volume_connected": volc, "area_connected": areac}


def drainage_curve(net: PoreNetwork, curvature: np.ndarray, drain_step: np.ndarray,
                   connected_until: np.ndarray) -> dict[str, np.ndarray]:
    """The columns of ``drainage.csv`` (and a few more) at every step.

    Parameters
    ----------
    net : PoreNetwork
    curvature : ndarray (S,)
        Dimensionless applied curvature of each step, increasing.
    drain_step, connected_until : ndarray of int (Np,)
        Per-pore state (module docstring); ring connectivity acts through
        ``connected_until``.

    Returns
    -------
    dict of ndarray (S,)
        :data:`CURVE_COLUMNS` plus ``sw_rings`` (ring water / pore volume),
        ``interface_area_throats``, ``interface_area_rings``, ``menisci`` (throat
        menisci), ``throats_open_fraction`` (throats with ``C_crit <= C``).
    """
    curvature = np.asarray(curvature, float)
    n = curvature.size
    ds = np.asarray(drain_step, np.int64)
    until = np.asarray(connected_until, np.int64)
    vp = np.asarray(net.pore_volume, float)
    total = vp.sum()
    # wet pore volume: pore wet at s iff ds > s  (ds in -1..n)
    wet_vol = _still_sum(ds, vp, n)
    conn_vol = _still_sum(until, vp, n)
    men_area, men_area_c, men, men_c, invaded, open_frac = _throat_curves(net, curvature, ds, until)
    ring = ring_water(net, curvature, ds, until)
    area = men_area + ring["area"]
    area_c = men_area_c + ring["area_connected"]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac_c = np.where(area > 0, area_c / np.where(area > 0, area, 1.0), np.nan)
    return {
        "curvature": curvature,
        "sw": np.clip((wet_vol + ring["volume"]) / total, 0.0, 1.0),
        "sw_connected": np.clip((conn_vol + ring["volume_connected"]) / total, 0.0, 1.0),
        "throats_invaded_fraction": invaded,
        "interface_area": area,
        "interface_area_connected_fraction": frac_c,
        "menisci_connected": np.rint(men_c).astype(np.int64),
        "sw_rings": ring["volume"] / total,
        "interface_area_throats": men_area,
        "interface_area_rings": ring["area"],
        "menisci": np.rint(men).astype(np.int64),
        "throats_open_fraction": open_frac,
    }
