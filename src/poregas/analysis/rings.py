"""Pendular rings and liquid bridges at grain contacts: volume and gas/water area.

Geometric model (toroidal approximation, zero contact angle)
------------------------------------------------------------
Two grains of radii ``R1, R2`` with surface gap ``h`` (``h <= 0`` touching or
overlapping, treated as touching) are replaced by two equal spheres of the
harmonic-mean radius ``R = 2 R1 R2 / (R1 + R2)`` (the Derjaguin radius of the
pair) a half-gap ``d = max(h, 0) / 2`` apart. The ring's meridian is a circle
of radius ``r1`` tangent to both spheres at the filling angle ``beta``
(measured at a sphere centre from the line of centres); the neck radius is
``r2``. With lengths in units of ``R``::

    r1 = (1 + d) / cos(beta) - 1
    rho_c = (1 + d) tan(beta)            # distance of the meridian centre from the axis
    r2 = rho_c - r1
    kappa R = 1 / r1 - 1 / r2            # twice the mean curvature (toroidal approximation)

The water volume is the solid of revolution under the meridian between the
two contact circles minus the two spherical caps inside it, and the
gas/water area is the area of the toroidal meridian arc revolved about the
axis::

    V = pi [2 z0 (rho_c^2 + r1^2) - 2 z0^3 / 3 - 2 rho_c (z0 r1 sin(beta) + r1^2 (pi/2 - beta))]
        - 2 pi h_c^2 (3 - h_c) / 3,      z0 = r1 cos(beta),  h_c = 1 - cos(beta)
    A = 4 pi r1 (rho_c phi - r1 sin(phi)),  phi = pi/2 - beta

At a given applied curvature the ring takes the larger-volume (stable) root
``beta`` of ``kappa(beta) = kappa``. A bridge across a gap has a largest
curvature it can sustain: above it the bridge has snapped (volume and area 0).
Below the curvature at ``beta = beta_max`` (default 30 degrees, where rings of
neighbouring contacts of a dense pack meet and the pendular picture ends) the
ring is held at ``beta_max``. A contact's ring is shared equally between the
pores around the contact edge; only the shares in drained pores are rings (in
a wet pore the same water is counted as pore water).
"""

from __future__ import annotations

import numpy as np

BETA_MAX = np.pi / 6


def ring_geometry(beta: np.ndarray, d: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Curvature, volume and gas/water area of a pendular ring between two unit spheres.

    Parameters
    ----------
    beta : array_like
        Filling angle (radians), in ``(0, pi/2)``.
    d : array_like or float
        Half-gap between the sphere surfaces (units of the radius), ``>= 0``.

    Returns
    -------
    kappa, volume, area : ndarray
        ``kappa * R``, ``V / R^3`` and ``A / R^2`` (toroidal model, module docstring).
    """
    beta = np.asarray(beta, dtype=float)
    d = np.asarray(d, dtype=float)
    cb, sb = np.cos(beta), np.sin(beta)
    r1 = (1.0 + d) / cb - 1.0
    rho_c = (1.0 + d) * sb / cb
    r2 = rho_c - r1
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = 1.0 / r1 - 1.0 / r2
    z0 = r1 * cb
    hc = 1.0 - cb
    vol = np.pi * (2 * z0 * (rho_c**2 + r1**2) - 2 * z0**3 / 3 - 2 * rho_c * (z0 * r1 * sb + r1**2 * (np.pi / 2 - beta)))
    vol -= 2 * np.pi * hc**2 * (3 - hc) / 3
    phi = np.pi / 2 - beta
    area = 4 * np.pi * r1 * (rho_c * phi - r1 * np.sin(phi))
    return kappa, vol, area


def ring_tables(x: np.ndarray, g: np.ndarray, beta_max: float = BETA_MAX, n_beta: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """Tabulate ring volume and area against dimensionless curvature and half-gap.

    Parameters
    ----------
    x : ndarray (X,)
        Curvature ``kappa * R`` (any positive values).
    g : ndarray (G,)
        Half-gaps ``d / R`` (``>= 0``).
    beta_max : float
        Largest filling angle (rings are held there at lower curvature).
    n_beta : int
        Filling angles sampled to invert ``kappa(beta)`` (log-spaced).

    Returns
    -------
    vol, area : ndarray (G, X)
        ``V / R^3`` and ``A / R^2``; zero where a bridge cannot exist.
    """
    x = np.asarray(x, dtype=float)
    g = np.asarray(g, dtype=float)
    beta = np.geomspace(1e-4, beta_max, n_beta)
    vol = np.zeros((g.size, x.size))
    area = np.zeros((g.size, x.size))
    for i, d in enumerate(g):
        kap, _, _ = ring_geometry(beta, d)
        neck = (1.0 + d) * np.tan(beta) - ((1.0 + d) / np.cos(beta) - 1.0)
        kap = np.where(np.isfinite(kap) & (neck > 0), kap, -np.inf)  # a bridge needs a neck
        top = int(np.argmax(kap))  # stable branch: beta >= beta at the largest curvature
        kb, bb = kap[top:], beta[top:]
        # kb decreases along bb; np.interp needs increasing abscissae
        b = np.interp(x, kb[::-1], bb[::-1])
        b = np.where(x <= kb[-1], beta_max, b)
        ok = x <= kb[0]
        _, v, a = ring_geometry(b, d)
        vol[i] = np.where(ok, v, 0.0)
        area[i] = np.where(ok, a, 0.0)
    return vol, area


def _stable_branch_start(d: float, beta_max: float) -> tuple[float, float]:
    """Filling angle and curvature at the top of ``kappa(beta)`` for half-gap ``d`` (the snap-off point).

    For touching grains (``d = 0``) the curvature rises without bound as
    ``beta -> 0``; the start is then ``1e-8`` rad (``kappa R ~ 2e16``). Across
    a gap a bridge needs a neck (``r2 > 0``): the top is bracketed on 4000
    log-spaced angles and refined by golden-section search to 1e-12 rad.
    """
    if d <= 0:
        b = 1e-8
        return b, float(ring_geometry(np.array(b), 0.0)[0])
    beta = np.geomspace(1e-4, beta_max, 4000)
    kap, _, _ = ring_geometry(beta, d)
    neck = (1.0 + d) * np.tan(beta) - ((1.0 + d) / np.cos(beta) - 1.0)
    kap = np.where(np.isfinite(kap) & (neck > 0), kap, -np.inf)
    top = int(np.argmax(kap))
    lo, hi = beta[max(top - 1, 0)], beta[min(top + 1, beta.size - 1)]
    g = (np.sqrt(5.0) - 1.0) / 2.0
    f = lambda b: float(ring_geometry(np.array(b), d)[0])
    while hi - lo > 1e-12:
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(m1) < f(m2):
            lo = m1
        else:
            hi = m2
    b = 0.5 * (lo + hi)
    return b, f(b)


def ring_at_curvature(x: np.ndarray, d: float = 0.0, beta_max: float = BETA_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Exact toroidal ring at dimensionless curvature ``x = kappa R``: volume and area by root-finding.

    Solves ``kappa(beta) = x`` on the stable branch (``beta`` at or above the
    top of ``kappa(beta)``) by 80 bisections (to the last bit of ``beta``);
    ``beta = beta_max`` for ``x <= kappa(beta_max)``, and volume and area 0
    above the largest curvature a bridge across the gap sustains. The
    reference against which the tables and ring sums are tested. Cost O(80 X).

    Parameters
    ----------
    x : array_like (X,)
        Curvature times the pair's harmonic-mean radius.
    d : float
        Half-gap in units of that radius (``>= 0``).
    beta_max : float
        Filling-angle cap.

    Returns
    -------
    volume, area : ndarray (X,)
        ``V / R^3`` and ``A / R^2``.
    """
    x = np.asarray(x, dtype=float)
    b0, k_top = _stable_branch_start(float(d), beta_max)
    k_cap = float(ring_geometry(np.array(beta_max), d)[0])
    lo = np.full(x.shape, b0)
    hi = np.full(x.shape, float(beta_max))
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        above = ring_geometry(mid, d)[0] > x  # the root lies at a larger angle
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    beta = np.where(x <= k_cap, beta_max, 0.5 * (lo + hi))
    _, v, a = ring_geometry(beta, d)
    ok = x <= k_top
    return np.where(ok, v, 0.0), np.where(ok, a, 0.0)


def pendular_ring(kappa: np.ndarray, r1: np.ndarray, r2: np.ndarray, gap: np.ndarray,
                  beta_max: float = BETA_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Volume and area of the rings at curvature ``kappa`` for grain pairs (exact inversion, :func:`ring_at_curvature`).

    Parameters
    ----------
    kappa : float or ndarray
        Applied curvature (1 / length), > 0.
    r1, r2 : ndarray
        Radii of the two grains of each contact.
    gap : ndarray
        Surface separation (<= 0 means touching).
    beta_max : float
        Filling-angle cap (module docstring).

    Returns
    -------
    volume, area : ndarray
        In the user's length units (cubed, squared).
    """
    r1, r2, gap = (np.asarray(a, dtype=float) for a in (r1, r2, gap))
    rh = 2 * r1 * r2 / (r1 + r2)
    d = np.maximum(gap, 0.0) / 2 / rh
    x = np.broadcast_to(np.asarray(kappa, float) * rh, rh.shape)
    vol = np.empty(rh.shape)
    area = np.empty(rh.shape)
    for i in np.ndindex(rh.shape):
        v, a = ring_at_curvature(np.array([x[i]]), float(d[i]), beta_max)
        vol[i], area[i] = v[0] * rh[i] ** 3, a[0] * rh[i] ** 2
    return vol, area
