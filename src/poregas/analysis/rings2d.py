"""Liquid bridges between two disks (the 2D pendular rings): exact area and meniscus length.

Geometry (exact, contact angle 0)
---------------------------------
Two disks of radii ``r1, r2`` with centres ``C1, C2`` a distance ``d`` apart
hold water between them bounded by two circular meniscus arcs of radius
``rho = 1 / kappa``, each tangent to both disks, one on either side of the
line of centres. The centre ``M`` of the upper arc is at ``r1 + rho`` from
``C1`` and ``r2 + rho`` from ``C2``; the triangle ``C1 M C2`` has angles
``a1, a2`` at the disk centres (the filling angles: from the line of centres
to the tangent points) and ``b = pi - a1 - a2`` at ``M``, and height
``h = (r1 + rho) sin(a1)`` above the line of centres. The water on that side
of the line is the triangle minus the disk sectors of angles ``a1, a2`` and
the meniscus-disk sector of angle ``b``::

    A_half = d h / 2 - (a1 r1^2 + a2 r2^2 + b rho^2) / 2 + lens / 2
    L_half = b rho                       (meniscus length on that side)

``lens`` is the overlap of the two disks (:func:`poregas.packing.packing.lens_volume`;
0 unless ``d < r1 + r2``; exact
while ``d^2 > r1^2 + r2^2``, far beyond the 5 % overlap the readers accept).
The whole bridge is ``2 A_half`` with meniscus length ``2 L_half``. The
formula needs the meniscus disk to stay clear of the line of centres,
``h >= rho``; at higher curvature the two arcs would cross: a bridge across a
gap has snapped (area and length 0). Touching disks hold a bridge at every
curvature. As in 3D (:mod:`poregas.analysis.rings`) the bridge is held at
the curvature where the larger filling angle reaches ``beta_max`` (30
degrees: in a dense pack the bridges of neighbouring contacts meet there);
``a_i(rho)`` increases with ``rho``, and ``a_i = beta`` is solved in closed
form (:func:`cap_radius`).

In a 2D pore network each half lies in the triangle on its side of the
contact's edge, so a drained pore holds exactly its half of each bridge of
its edges (:func:`bridge_water`).
"""

from __future__ import annotations

import numpy as np

from ..packing.packing import lens_volume
from ._kernels import bridge_sums, ring_events
from .rings import BETA_MAX


def bridge_geometry(rho: np.ndarray, r1: np.ndarray, r2: np.ndarray, d: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half-bridge area, half meniscus length and existence of the bridge at meniscus radius ``rho``.

    Parameters
    ----------
    rho : array_like
        Meniscus radius ``1 / kappa`` (> 0).
    r1, r2 : array_like
        Disk radii.
    d : array_like
        Centre distance (``d - r1 - r2`` is the gap; <= 0 touching or overlapping).

    Returns
    -------
    area_half, length_half : ndarray
        Water area on one side of the line of centres and the meniscus arc
        length there (module docstring); 0 where the bridge does not exist.
    exists : ndarray of bool
        ``h >= rho``: the meniscus disks clear the line of centres.
    """
    rho, r1, r2, d = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (rho, r1, r2, d)))
    s1, s2 = r1 + rho, r2 + rho
    a1 = np.arccos(np.clip((d**2 + s1**2 - s2**2) / (2 * d * s1), -1, 1))
    a2 = np.arccos(np.clip((d**2 + s2**2 - s1**2) / (2 * d * s2), -1, 1))
    b = np.pi - a1 - a2
    h = s1 * np.sin(a1)
    exists = h >= rho
    area = 0.5 * d * h - 0.5 * (a1 * r1**2 + a2 * r2**2 + b * rho**2) + 0.5 * lens_volume(r1, r2, d, dim=2)
    return np.where(exists, area, 0.0), np.where(exists, b * rho, 0.0), exists


def cap_radius(r1: np.ndarray, r2: np.ndarray, d: np.ndarray, beta_max: float = BETA_MAX) -> np.ndarray:
    """Meniscus radius at which the larger filling angle of the pair reaches ``beta_max`` (``inf`` if never).

    ``cos a1 = (d^2 + (r1 + rho)^2 - (r2 + rho)^2) / (2 d (r1 + rho))`` falls
    monotonically in ``rho`` (its derivative has the sign of
    ``(r1 - r2)^2 - d^2 < 0``); ``a1 = beta`` is linear in ``rho``:
    ``rho = (2 d c r1 - d^2 - r1^2 + r2^2) / (2 (r1 - r2) - 2 d c)``, ``c = cos(beta)``.
    0 if an angle already exceeds ``beta_max`` at ``rho = 0``.
    """
    r1, r2, d = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (r1, r2, d)))
    c = np.cos(beta_max)
    out = np.full(r1.shape, np.inf)
    for p, q in ((r1, r2), (r2, r1)):
        f0 = (d**2 + p**2 - q**2) / (2 * d * p) - c  # cos a(0) - cos(beta): > 0 while a(0) < beta
        finf = (p - q) / d - c  # limit as rho -> inf
        num = 2 * d * c * p - d**2 - p**2 + q**2
        den = 2 * (p - q) - 2 * d * c
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.where(f0 <= 0, 0.0, np.where(finf < 0, num / den, np.inf))
        out = np.minimum(out, root)
    return out


def bridge_at_curvature(kappa: np.ndarray, r1: np.ndarray, r2: np.ndarray, gap: np.ndarray,
                        beta_max: float = BETA_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Whole bridge area and meniscus length at curvature ``kappa`` (1 / length) for disk pairs.

    ``rho = min(1 / kappa, cap_radius)`` (held at ``beta_max`` below the cap
    curvature); 0 where the bridge has snapped. Lengths in the user's units.
    """
    r1, r2, gap = (np.asarray(a, dtype=float) for a in (r1, r2, gap))
    d = r1 + r2 + gap
    rho = np.minimum(1.0 / np.asarray(kappa, dtype=float), cap_radius(r1, r2, d, beta_max))
    area, length, _ = bridge_geometry(rho, r1, r2, d)
    return 2.0 * area, 2.0 * length


def _share_factors(n_pores: int, pores: np.ndarray, half_cap: np.ndarray, pore_area: np.ndarray) -> np.ndarray:
    """Per contact-pore incidence: 1, or ``A_pore / (its half-bridges at the cap)`` where those exceed the pore.

    Bridges are largest at the cap, so a drained pore never holds more bridge
    water than its area and draining a pore never raises Sw.
    """
    full = np.bincount(pores, half_cap, minlength=n_pores)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(full > pore_area, np.maximum(pore_area, 0.0) / full, 1.0)
    return np.ascontiguousarray(f[pores])


def bridge_water(net, curvature: np.ndarray, drain_step: np.ndarray, connected_until: np.ndarray,
                 *, beta_max: float = BETA_MAX) -> dict[str, np.ndarray]:
    """2D ring water: bridge area and meniscus length in drained pores at each step, total and connected.

    Each drained triangle around a contact holds the half of the contact's
    bridge on its side of the edge (exact, module docstring), scaled down
    only where a pore's half-bridges at the cap would exceed its area; the
    connectivity rules are those of the 3D rings
    (:func:`poregas.analysis.observables.ring_water`). Exact at every step
    (no tabulation). Cost O(steps x contacts with a drained pore) closed-form
    evaluations, memory O(contacts + steps).

    Parameters
    ----------
    net : PoreNetwork
        A 2D network (``net.dim == 2``).
    curvature : ndarray (S,)
        Dimensionless applied curvature ``C = kappa R_avg`` of each step.
    drain_step, connected_until : ndarray of int (Np,)
        Per-pore state (:mod:`poregas.analysis.observables`).
    beta_max : float
        Filling-angle cap.

    Returns
    -------
    dict with ``volume, area, volume_connected, area_connected`` (each (S,)):
    areas of water and lengths of meniscus, in the network's length units.
    """
    n_steps = curvature.size
    zero = np.zeros(n_steps)
    if net.n_contacts == 0:
        return {"volume": zero, "area": zero.copy(), "volume_connected": zero.copy(), "area_connected": zero.copy()}
    ptr = np.asarray(net.contact_pore_ptr, dtype=np.int64)
    pores = np.asarray(net.contact_pores, dtype=np.int64)
    r = np.asarray(net.grain_radii, float)[np.asarray(net.contact_grains)]
    r1, r2 = np.ascontiguousarray(r[:, 0]), np.ascontiguousarray(r[:, 1])
    d = r1 + r2 + np.asarray(net.contact_gap, float)
    rho_cap = cap_radius(r1, r2, d, beta_max)
    # a cap that is never reached (size ratio beyond ~14): the largest bridge is bounded by the pore (share)
    rho_cap = np.where(np.isfinite(rho_cap), rho_cap, 1e3 * float(r.max()))
    half_cap, _, _ = bridge_geometry(rho_cap, r1, r2, d)
    lens_half = 0.5 * lens_volume(r1, r2, d, dim=2)
    share = _share_factors(net.n_pores, pores, np.repeat(half_cap, np.diff(ptr)), np.asarray(net.pore_volume, float))
    ev_ptr, ev_k, ev_w, ev_wc, ev_wv, ev_wvc = ring_events(
        ptr, pores, np.ascontiguousarray(drain_step, dtype=np.int64),
        np.ascontiguousarray(connected_until, dtype=np.int64), n_steps, share)
    rho = net.r_avg / np.maximum(np.asarray(curvature, float), 1e-300)
    vol, area, volc, areac = bridge_sums(np.ascontiguousarray(rho), ev_ptr, ev_k, ev_w, ev_wc, ev_wv, ev_wvc,
                                         r1, r2, np.ascontiguousarray(d), np.ascontiguousarray(rho_cap), lens_half)
    return {"volume": vol, "area": area, "volume_connected": volc, "area_connected": areac}
