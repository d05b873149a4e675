"""The grain level set psi: signed distance, positive inside grains, negative in pore space."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from poregas.packing.packing import Packing

from . import _kernels
from .grid import Grid


def grain_levelset(packing: Packing, grid: Grid) -> np.ndarray:
    """Signed distance to the union of a packing's grains on a grid (psi > 0 inside).

    Outside the grains the value is exact: ``max_i (r_i - |x - c_i|)``, the
    (negative) distance to the nearest grain surface. Inside a grain it is the
    depth below that grain's own surface, which is exact for grains that do not
    overlap (touching included); inside the lens of two overlapping grains it is
    a lower bound of the true depth. The zero level set is exact in all cases.
    Periodic axes of ``packing.box`` contribute the grains' periodic copies
    (:meth:`~poregas.packing.box.Box.images`); wall axes contribute none.

    Parameters
    ----------
    packing : Packing
        Disks (2-D) or spheres (3-D); periodic or finite.
    grid : Grid
        Grid of the same dimension as the packing.

    Returns
    -------
    ndarray of float64, shape ``grid.shape``

    Notes
    -----
    Cost: each grain visits the cells of its bounding box grown by ``2 * max
    radius``; cells farther than that from every grain surface are finished by
    a scan over all grains (on periodic axes, their copies within a period of
    the grid). Memory: the output (float64 of the grid's size).

    Examples
    --------
    >>> from poregas.packing.packing import Packing
    >>> p = Packing.finite([[1.0, 1.0]], [0.5])
    >>> psi = grain_levelset(p, Grid(shape=(4, 4), dx=0.5))
    >>> round(float(psi[1, 1]), 4), round(float(psi[3, 3]), 4)   # centres (0.75,0.75), (1.75,1.75)
    (0.1464, -0.5607)
    """
    if packing.dim != grid.dim:
        raise ValueError(f"grain_levelset: packing is {packing.dim}-D but grid is {grid.dim}-D")
    c, r, _ = _near_copies(packing, grid)
    shape3 = tuple(grid.shape) + (1,) * (3 - grid.dim)
    out = np.full(shape3, -np.inf)
    origin3 = np.zeros(3)
    origin3[: grid.dim] = grid.origin
    if r.size == 0:  # no grain near the grid: exact values from every grain
        c3, r = _every_grain(packing, grid)
    else:
        c3 = np.zeros((c.shape[0], 3))
        c3[:, : grid.dim] = c
    reach = 2.0 * float(r.max())
    _kernels.spheres_sdf(out, origin3, grid.dx, c3, r, reach)
    rest = np.flatnonzero(out.ravel() < -reach)  # the nearest grain may be one that was not passed
    if rest.size:
        c3, r = _every_grain(packing, grid)
        _kernels.spheres_sdf_brute(out, rest.astype(np.int64), origin3, grid.dx, c3, r)
    return out.reshape(grid.shape)


def _near_copies(packing: Packing, grid: Grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres (m, d), radii and grain indices of the grains and periodic copies
    (:meth:`~poregas.packing.box.Box.images`) whose bounding box reaches within ``2 r_max`` of the grid."""
    centers = np.asarray(packing.centers, float)
    radii = np.asarray(packing.radii, float)
    r_max = float(radii.max())
    lo = np.asarray(grid.origin) - 2.0 * r_max
    hi = np.asarray(grid.origin) + grid.lengths + 2.0 * r_max
    c, index, _ = packing.box.images(centers, 2.0 * r_max, lower=lo, upper=hi)
    r = radii[index]
    keep = np.all((c + r[:, None] >= lo) & (c - r[:, None] <= hi), axis=1)
    return c[keep], r[keep], index[keep]


def grain_levelset_update(psi: np.ndarray, old: Packing, new: Packing, moved: np.ndarray,
                          grid: Grid) -> np.ndarray:
    """The grain level set of ``new`` from that of ``old`` when only the grains ``moved`` differ.

    Equal, bit for bit, to ``grain_levelset(new, grid)`` when ``psi`` is
    ``grain_levelset(old, grid)`` (same radii and box; only the centres of the
    grains flagged in ``moved`` changed).

    Parameters
    ----------
    psi : ndarray
        The level set of ``old`` on ``grid`` (not modified).
    old, new : Packing
        The grains before and after the move.
    moved : ndarray of bool, shape (n,)
        The grains whose centres changed.
    grid : Grid

    Returns
    -------
    ndarray of float64, shape ``grid.shape``

    Notes
    -----
    Cost: the cells within ``r + 2 r_max`` of the old and new positions of the
    moved grains (and their periodic copies) are marked and recomputed, once each,
    from the grains that reach them (each grain's box is scanned for marks), plus
    vectorised passes over the grid (the copy, the marks, the cells far from every
    grain, recomputed by the exact scan as in :func:`grain_levelset`).
    Falls back to the full build (the same values) when the set of grains near
    the grid changes its largest radius, or when the blocks add up to more than
    a quarter of the grid (then the full build is cheaper). Each block spans
    ``2 r + 4 r_max``: on a 1.9-million-cell grid of 750 unit disks (dx = R/25)
    the full build takes 70 ms, the update 8.6 ms for one moved grain and 38 ms
    for five (``benchmarks/couple_speed.py``).
    """
    moved = np.asarray(moved, bool)
    if new.n != old.n or moved.shape != (new.n,):
        raise ValueError(f"grain_levelset_update: moved must have shape ({new.n},), got {moved.shape}")
    if not moved.any():
        return np.array(psi, dtype=float, copy=True)
    c, r, index = _near_copies(new, grid)
    c_old, r_old, index_old = _near_copies(old, grid)
    if r.size == 0 or r_old.size == 0 or float(r.max()) != float(r_old.max()):
        return grain_levelset(new, grid)
    reach = 2.0 * float(r.max())
    dim = grid.dim
    origin3 = np.zeros(3)
    origin3[:dim] = grid.origin
    shape3 = tuple(grid.shape) + (1,) * (3 - dim)
    sel, sel_old = moved[index], moved[index_old]
    mc = np.concatenate([c[sel], c_old[sel_old]])
    mr = np.concatenate([r[sel], r_old[sel_old]])
    blocks = np.zeros((mc.shape[0], 6), np.int64)
    for ax in range(dim):
        n = grid.shape[ax]
        lo = np.floor((mc[:, ax] - mr - reach - origin3[ax]) / grid.dx - 0.5)
        hi = np.ceil((mc[:, ax] + mr + reach - origin3[ax]) / grid.dx - 0.5)
        blocks[:, 2 * ax] = np.clip(lo, 0, n - 1)
        blocks[:, 2 * ax + 1] = np.clip(hi, -1, n - 1)
        blocks[lo > n - 1, 2 * ax + 1] = -1  # wholly beyond the grid: an empty block
    blocks = blocks[np.all(blocks[:, 1::2] >= blocks[:, 0::2], axis=1)]
    if np.prod(blocks[:, 1::2] - blocks[:, 0::2] + 1, axis=1).sum() > 0.25 * np.prod(shape3):
        return grain_levelset(new, grid)  # the blocks cover most of the grid: the full build is cheaper
    out = np.array(psi, dtype=float).reshape(shape3)
    out = np.ascontiguousarray(out)
    if blocks.shape[0]:
        mark = np.zeros(shape3, np.uint8)
        for b in blocks:
            mark[b[0]:b[1] + 1, b[2]:b[3] + 1, b[4]:b[5] + 1] = 1
        out[mark.view(bool)] = -np.inf
        near = np.ones(c.shape[0], bool)  # the grains whose grown box meets a block
        for ax in range(dim):
            lo = np.floor((c[:, ax] - r - reach - origin3[ax]) / grid.dx - 0.5)
            hi = np.ceil((c[:, ax] + r + reach - origin3[ax]) / grid.dx - 0.5)
            near &= ((lo[:, None] <= blocks[None, :, 2 * ax + 1]) & (hi[:, None] >= blocks[None, :, 2 * ax])).any(axis=1)
        c3 = np.zeros((int(near.sum()), 3))
        c3[:, :dim] = c[near]
        _kernels.spheres_sdf_masked(out, mark, origin3, grid.dx, c3, r[near], reach)
    rest = np.flatnonzero(out.ravel() < -reach)
    if rest.size:
        ce, re = _every_grain(new, grid)
        _kernels.spheres_sdf_brute(out, rest.astype(np.int64), origin3, grid.dx, ce, re)
    return out.reshape(grid.shape)


def _every_grain(packing: Packing, grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Centres (m, 3; z = 0 in 2-D) and radii of every grain's copies within one period of the grid.

    Among them is the copy of each grain nearest to each grid cell (on a periodic
    axis it lies within half a period), so a scan over them is exact. O(n).
    """
    box = packing.box
    lo = np.asarray(grid.origin, dtype=float)
    c, index, _ = box.images(packing.centers, float(np.max(np.where(box.periodic, box.lengths, 0.0))),
                             lower=lo, upper=lo + grid.lengths)
    c3 = np.zeros((c.shape[0], 3))
    c3[:, : grid.dim] = c
    return c3, np.asarray(packing.radii, float)[index]


def image_levelset(mask: np.ndarray, dx: float = 1.0) -> np.ndarray:
    """Signed distance of a binary image (True = grain) by exact Euclidean distance transforms.

    The grain surface is placed half-way between a grain voxel and a pore voxel:
    a grain voxel gets ``d_pore - dx/2`` (``d_pore`` = distance between voxel
    centres to the nearest pore voxel), a pore voxel ``-(d_grain - dx/2)``.

    Parameters
    ----------
    mask : ndarray of bool or of 0/1 values, 2-D or 3-D
        Grain voxels True (1), pore voxels False (0); a micro-CT segmentation.
    dx : float
        Voxel size.

    Returns
    -------
    ndarray of float64, same shape as ``mask``

    Raises
    ------
    ValueError
        If the image is not 2-D/3-D, holds values other than 0/1, or has no pore voxel.

    Examples
    --------
    >>> m = np.zeros((5, 5), bool); m[2, 2] = True
    >>> psi = image_levelset(m)
    >>> float(psi[2, 2]), float(psi[2, 3]), float(psi[0, 2])
    (0.5, -0.5, -1.5)
    """
    arr = np.asarray(mask)
    if arr.ndim not in (2, 3):
        raise ValueError(f"image_levelset: mask must be 2-D or 3-D, got {arr.ndim}-D")
    if not np.isfinite(dx) or dx <= 0:
        raise ValueError(f"image_levelset: dx must be finite and > 0, got {dx}")
    if arr.dtype != bool:
        if arr.dtype.kind not in "biuf":
            raise ValueError(f"image_levelset: mask must be boolean or 0/1 numbers, got dtype {arr.dtype}")
        vals = np.unique(arr)
        bad = vals[(vals != 0) & (vals != 1)]
        if bad.size:
            raise ValueError(
                f"image_levelset: mask is not binary: found values {vals[:6].tolist()}"
                f"{' ...' if vals.size > 6 else ''} (expected only 0 and 1; segment the image first)"
            )
        arr = arr.astype(bool)
    if arr.all():
        raise ValueError("image_levelset: mask has no pore voxel (every voxel is grain)")
    d_pore = ndimage.distance_transform_edt(arr) * dx  # grain voxels: distance to nearest pore voxel
    if arr.any():
        d_grain = ndimage.distance_transform_edt(~arr) * dx
    else:
        d_grain = np.full(arr.shape, float(np.linalg.norm(arr.shape)) * dx)
    return np.where(arr, d_pore - 0.5 * dx, -(d_grain - 0.5 * dx))
