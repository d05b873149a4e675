"""Volumes, interfacial areas and connected components of the fluid phases on a grid.

Sign conventions: ``psi > 0`` in grains; ``phi < 0`` in the non-wetting phase.
The wetting region is pore space outside the non-wetting phase, whose level
set is ``max(-phi, psi)`` (negative inside it).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from . import _kernels


def volume_fraction(levelset: np.ndarray, dx: float) -> np.ndarray:
    """Per-cell volume fraction of the region ``{levelset < 0}`` (linear sub-cell estimate).

    ``clip(1/2 - levelset/dx, 0, 1)``: exact for a signed distance whose zero
    level set is a plane parallel to a cell face.
    """
    return np.clip(0.5 - np.asarray(levelset) / dx, 0.0, 1.0)


def region_volume(levelset: np.ndarray, dx: float) -> float:
    """Volume (area in 2-D) of ``{levelset < 0}``: the sum of :func:`volume_fraction` (one pass, no temporaries)."""
    f = np.asarray(levelset, dtype=float)
    f3 = f.reshape(f.shape + (1,) * (3 - f.ndim)) if f.ndim < 3 else f
    return float(_kernels.region_cells(np.ascontiguousarray(f3), float(dx)) * dx**f.ndim)


def surface_area(levelset: np.ndarray, dx: float, *, epsilon: float = 1.5) -> float:
    """Area (length in 2-D) of the zero level set: ``∫ δ_ε(f) |∇f| dV``.

    A cosine-smeared delta of half-width ``epsilon * dx`` with central
    differences for ``|∇f|`` (one-sided at the box faces, so a surface cut by a
    face is counted only inside the box). For a signed distance the error is
    below 1 % at 10 cells per radius of curvature (0.2 % for a circle, 0.1 % for
    a sphere of 12 cells).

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
    >>> round(surface_area(np.hypot(X - 1, Y - 1) - 0.5, 0.05), 3)   # 2 pi 0.5 = 3.142 (R = 10 cells)
    3.135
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
    """Fluid-fluid and non-wetting-fluid/solid areas of a constrained fluid level set.

    Where the non-wetting phase touches a grain the constraint makes
    ``phi == psi``; under the wetting phase ``phi > psi``. The non-wetting/solid
    area is the grain surface ``{psi = 0}`` weighted by a contact indicator
    that is 1 for ``phi - psi < dx/4`` and 0 beyond ``3 dx/4`` (linear
    between); the fluid-fluid area is the rest of the boundary of the
    non-wetting region, ``A_ff = A_n - A_ns``.

    Returns
    -------
    area_fluid_fluid, area_fluid_solid : float
        ``area_fluid_solid`` is the grain surface covered by the non-wetting phase.

    Examples
    --------
    >>> x = (np.arange(40) + 0.5) * 0.05
    >>> X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    >>> psi = 0.5 - Y                               # grain slab y < 0.5
    >>> phi = np.maximum(X - 1.03, psi)             # non-wetting phase at x < 1.03
    >>> [round(a, 2) for a in phase_areas(phi, psi, 0.05)]   # exact: 3.0, 2.06
    [2.9, 2.12]
    """
    phi = np.asarray(phi, dtype=float)
    psi = np.asarray(psi, dtype=float)
    a_n = surface_area(phi, dx)
    contact = np.clip(1.5 - 2.0 * (phi - psi) / dx, 0.0, 1.0)
    a_ns = _weighted_area(psi, dx, contact)
    return max(0.0, a_n - a_ns), a_ns


def _weighted_area(f: np.ndarray, dx: float, weight: np.ndarray, epsilon: float = 1.5) -> float:
    eps = epsilon * dx
    near = np.abs(f) < eps
    if not near.any():
        return 0.0
    grads = np.gradient(f, dx)
    g = np.sqrt(sum(gi[near] ** 2 for gi in grads))
    delta = (1.0 + np.cos(np.pi * f[near] / eps)) / (2.0 * eps)
    return float((delta * g * weight[near]).sum() * dx**f.ndim)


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
