"""Steps 1-4 of the coupled PQS: the gas-wetted boundary of each grain, its force direction, the move, the overlap rule.

After a converged PQS step the gas (``phi < 0``) touches some grains. For each
grain i the gas-wetted part Gamma_Gi of its surface Gamma_i is sampled at
quadrature points on the surface (uniform angles in 2-D, a Fibonacci lattice in
3-D, equal weights), each tested just outside the surface: gas where the
interpolated ``phi`` is negative ``offset`` out from the surface. F_i is the
integral over Gamma_Gi of the gas phase's outward normal (which points into the
grain: minus the grain's normal), f_i = F_i / |F_i|, r = |Gamma_Gi| / |Gamma_i|
and the proposed move is ``s_i = 4 r (1 - r) C f_i`` (paper, steps 1-3). Step 4
moves the grains in index order, each only if no centre distance to another
grain (at its current, possibly already moved, position; minimum image on
periodic axes) falls below ``min_ratio`` (0.8) of the sum of their radii.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..levelset.grid import Grid
from ..packing.box import Box

__all__ = ["GrainForces", "apply_moves", "gas_forces", "surface_normals"]


@dataclass
class GrainForces:
    """Steps 1-3 for every grain.

    Attributes
    ----------
    wetted_fraction : ndarray, shape (n,)
        r = |Gamma_Gi| / |Gamma_i| (0: no gas contact, 1: wholly in gas).
    force : ndarray, shape (n, d)
        F_i, the integral of the gas phase's outward normal over Gamma_Gi (length in 2-D, area in 3-D).
    direction : ndarray, shape (n, d)
        f_i = F_i / |F_i| (zero where F_i vanishes).
    displacement : ndarray, shape (n, d)
        The proposed move s_i = 4 r (1 - r) C f_i.
    """

    wetted_fraction: np.ndarray
    force: np.ndarray
    direction: np.ndarray
    displacement: np.ndarray


def surface_normals(dim: int, n_points: int) -> np.ndarray:
    """``n_points`` unit normals spread evenly over the unit circle (2-D) or sphere (3-D), each of equal weight.

    2-D: angles ``2 pi (k + 1/2) / n``; 3-D: the Fibonacci lattice (equal-area
    to about 1/n). Cost O(n).
    """
    if dim not in (2, 3):
        raise ValueError(f"surface_normals: dim must be 2 or 3, got {dim}")
    if n_points < 4:
        raise ValueError(f"surface_normals: n_points must be >= 4, got {n_points}")
    k = np.arange(n_points) + 0.5
    if dim == 2:
        t = 2.0 * np.pi * k / n_points
        return np.column_stack([np.cos(t), np.sin(t)])
    z = 1.0 - 2.0 * k / n_points
    rho = np.sqrt(np.maximum(1.0 - z * z, 0.0))
    t = np.pi * (1.0 + np.sqrt(5.0)) * k
    return np.column_stack([rho * np.cos(t), rho * np.sin(t), z])


def _points_for(radius: float, dx: float, dim: int) -> int:
    """Quadrature points of a grain: about 4 per cell length of perimeter (2-D) or per cell area (3-D), >= 64."""
    if dim == 2:
        return max(64, 2 * int(np.ceil(2.0 * np.pi * radius / dx * 2.0)))
    return max(256, int(np.ceil(4.0 * np.pi * (radius / dx) ** 2 * 4.0)))


def gas_forces(phi: np.ndarray, grid: Grid, centers: np.ndarray, radii: np.ndarray, c_move: float, *,
               offset: float | None = None, n_points: int | None = None) -> GrainForces:
    """Steps 1-3: the gas-wetted fraction, force F_i, direction f_i and proposed move s_i of every grain.

    Parameters
    ----------
    phi : ndarray
        Fluid level set on ``grid`` (``phi < 0`` in the gas).
    grid : Grid
    centers : ndarray, shape (n, d)
    radii : ndarray, shape (n,)
    c_move : float
        C of s = 4 r (1 - r) C f, a length (>= 0).
    offset : float, optional
        Distance outside the surface at which the phase is read (default one cell, ``grid.dx``).
    n_points : int, optional
        Quadrature points per grain (default :func:`_points_for`: about 4 per cell of surface).

    Returns
    -------
    GrainForces

    Notes
    -----
    Cost: n_points multilinear interpolations of ``phi`` per grain (points off
    the grid read the mirror image, as the PQS faces are mirror planes). With equal weights, r is the
    fraction of the grain's points in gas, exact to 1/n_points.
    """
    centers = np.asarray(centers, float)
    radii = np.asarray(radii, float)
    dim = grid.dim
    if centers.ndim != 2 or centers.shape[1] != dim or radii.shape != (centers.shape[0],):
        raise ValueError(f"gas_forces: centers must be (n, {dim}) and radii (n,), got {centers.shape} and {radii.shape}")
    if not np.isfinite(c_move) or c_move < 0:
        raise ValueError(f"gas_forces: c_move must be a finite number >= 0, got {c_move}")
    if tuple(phi.shape) != tuple(grid.shape):
        raise ValueError(f"gas_forces: phi has shape {phi.shape} but the grid is {grid.shape}")
    delta = grid.dx if offset is None else float(offset)
    n = centers.shape[0]
    r = np.zeros(n)
    force = np.zeros((n, dim))
    origin = np.asarray(grid.origin, float)
    cache: dict[int, np.ndarray] = {}
    for i in range(n):
        m = n_points or _points_for(radii[i], grid.dx, dim)
        normals = cache.setdefault(m, surface_normals(dim, m))
        pts = centers[i] + (radii[i] + delta) * normals
        idx = ((pts - origin) / grid.dx - 0.5).T
        val = ndimage.map_coordinates(phi, idx, order=1, mode="reflect")
        gas = val < 0
        if not gas.any():
            continue
        weight = (2.0 * np.pi * radii[i] if dim == 2 else 4.0 * np.pi * radii[i] ** 2) / m
        r[i] = gas.sum() / m
        force[i] = -weight * normals[gas].sum(axis=0)
    norm = np.linalg.norm(force, axis=1)
    direction = np.where(norm[:, None] > 0, force / np.where(norm > 0, norm, 1.0)[:, None], 0.0)
    displacement = (4.0 * r * (1.0 - r) * c_move)[:, None] * direction
    return GrainForces(r, force, direction, displacement)


def apply_moves(centers: np.ndarray, radii: np.ndarray, displacement: np.ndarray, box: Box, *,
                min_ratio: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """Step 4: move each grain by its displacement unless it would come too close to another grain.

    Grains are taken in index order; grain i moves to ``x_i + s_i`` only if every
    other grain j (at its current position, already moved when j < i) keeps a
    centre distance (minimum image on ``box``'s periodic axes) of at least
    ``min_ratio * (r_i + r_j)``. Zero displacements are not moves.

    Returns
    -------
    new_centers : ndarray, shape (n, d)
        Wrapped into ``box`` on its periodic axes.
    moved : ndarray of bool, shape (n,)

    Notes
    -----
    Cost O(m n) for m grains with a nonzero displacement (vectorised per grain).
    """
    x = np.array(centers, dtype=float, copy=True)
    radii = np.asarray(radii, float)
    s = np.asarray(displacement, float)
    if s.shape != x.shape:
        raise ValueError(f"apply_moves: displacement has shape {s.shape}, expected {x.shape}")
    if not 0 <= min_ratio < 2:
        raise ValueError(f"apply_moves: min_ratio must be in [0, 2), got {min_ratio}")
    moved = np.zeros(x.shape[0], bool)
    for i in np.flatnonzero(np.any(s != 0, axis=1)):
        new = x[i] + s[i]
        d = np.linalg.norm(box.minimum_image(x - new), axis=1)
        close = d < min_ratio * (radii + radii[i])
        close[i] = False
        if not close.any():
            x[i] = new
            moved[i] = True
    if box.periodic.any():
        x = box.wrap(x)
    return x, moved
