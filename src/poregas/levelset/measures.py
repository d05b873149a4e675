"""Volumes, interfacial areas and connected components of the fluid phases on a grid.

Sign conventions: ``psi > 0`` in grains; ``phi < 0`` in the non-wetting phase.
The wetting region is pore space outside the non-wetting phase, whose level
set is ``max(-phi, psi)`` (negative inside it).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage


def volume_fraction(levelset: np.ndarray, dx: float) -> np.ndarray:
    """Per-cell volume fraction of the region ``{levelset < 0}`` (linear sub-cell estimate).

    ``clip(1/2 - levelset/dx, 0, 1)``: exact for a signed distance whose zero
    level set is a plane parallel to a cell face.
    """
    return np.clip(0.5 - np.asarray(levelset) / dx, 0.0, 1.0)


def region_volume(levelset: np.ndarray, dx: float) -> float:
    """Volume (area in 2-D) of ``{levelset < 0}``."""
    return float(volume_fraction(levelset, dx).sum() * dx**levelset.ndim)


def surface_area(levelset: np.ndarray, dx: float, *, epsilon: float = 1.5) -> float:
    """Area (length in 2-D) of the zero level set: ``∫ δ_ε(f) |∇f| dV``.

    A cosine-smeared delta of half-width ``epsilon * dx`` with central
    differences for ``|∇f|`` (one-sided at the box faces, so a surface cut by a
    face is counted only inside the box). Second-order accurate for a smooth
    signed distance; within about 1 % for a sphere of radius 10 cells.

    Parameters
    ----------
    levelset : ndarray, 2-D or 3-D
        Level set (a signed distance near its zero level set).
    dx : float
        Cell size.
    epsilon : float
        Delta half-width in cells.

    Examples
    --------
    >>> x = (np.arange(40) + 0.5) * 0.05
    >>> X, Y = np.meshgrid(x, x, indexing="ij")
    >>> round(surface_area(np.hypot(X - 1, Y - 1) - 0.5, 0.05), 3)   # 2 pi 0.5 = 3.142
    3.142
    """
    f = np.asarray(levelset, dtype=float)
    eps = epsilon * dx
    near = np.abs(f) < eps
    if not near.any():
        return 0.0
    grads = np.gradient(f, dx)
    if f.ndim == 1:
        grads = [grads]
    g = np.sqrt(sum(gi[near] ** 2 for gi in grads))
    delta = (1.0 + np.cos(np.pi * f[near] / eps)) / (2.0 * eps)
    return float((delta * g).sum() * dx**f.ndim)


def wetting_levelset(phi: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Level set of the wetting region (negative in pore space outside the non-wetting phase)."""
    return np.maximum(-phi, psi)


def phase_areas(phi: np.ndarray, psi: np.ndarray, dx: float) -> tuple[float, float]:
    """Fluid-fluid and non-wetting-fluid/solid areas.

    With ``A_n`` the boundary area of the non-wetting region, ``A_w`` that of
    the wetting region and ``A_s`` the grain surface area, the fluid-fluid area
    is ``(A_n + A_w - A_s) / 2`` and the non-wetting/solid area is
    ``A_n - A_ff`` (each boundary is shared by exactly two of the three regions).

    Returns
    -------
    area_fluid_fluid, area_fluid_solid : float
        ``area_fluid_solid`` is the grain surface wetted by the non-wetting phase.
    """
    a_n = surface_area(phi, dx)
    a_w = surface_area(wetting_levelset(phi, psi), dx)
    a_s = surface_area(-psi, dx)
    ff = max(0.0, 0.5 * (a_n + a_w - a_s))
    return ff, max(0.0, a_n - ff)


def _structure(ndim: int, full: bool) -> np.ndarray:
    return ndimage.generate_binary_structure(ndim, ndim if full else 1)


def label_phase(mask: np.ndarray, *, full_connectivity: bool) -> tuple[np.ndarray, int]:
    """Connected components of a boolean mask (face neighbours, or all neighbours)."""
    return ndimage.label(mask, structure=_structure(mask.ndim, full_connectivity))


def connected_to(labels: np.ndarray, n: int, source: np.ndarray) -> np.ndarray:
    """Boolean per label 0..n: True where the component touches ``source`` (label 0 -> False)."""
    hit = np.zeros(n + 1, dtype=bool)
    hit[np.unique(labels[source & (labels > 0)])] = True
    hit[0] = False
    return hit
