"""Exact signed distance to a union of spheres (disks in 2-D) on a cell-centred grid."""

from __future__ import annotations

import numpy as np
from numba import njit

_BIG = 1.0e30

@njit(cache=True, inline="always")
def _ball_box(c0, c1, c2, r, reach, origin, dx, nx, ny, nz, lo, hi):
    """Cell index range ``lo..hi`` (inclusive, per axis) of the cells whose centres lie within ``r + reach`` of
    the point along every axis (a single-cell axis gives 0..0); False when the range is empty on some axis."""
    cc = (c0, c1, c2)
    dims = (nx, ny, nz)
    ok = True
    for ax in range(3):
        if dims[ax] == 1:
            lo[ax] = 0
            hi[ax] = 0
            continue
        lo[ax] = max(0, int(np.floor((cc[ax] - r - reach - origin[ax]) / dx - 0.5)))
        hi[ax] = min(dims[ax] - 1, int(np.ceil((cc[ax] + r + reach - origin[ax]) / dx - 0.5)))
        if hi[ax] < lo[ax]:
            ok = False
    return ok


@njit(cache=True)
def spheres_sdf(out, origin, dx, centers, radii, reach):
    """Signed distance (positive inside) to a union of balls on a cell-centred grid.

    ``out`` must be pre-filled with ``-inf``; each ball updates the cells of its
    bounding box grown by ``reach``, so every value ``>= -reach`` is exact. Centres already
    include periodic image shifts; ``centers`` is (m, 3) with z = 0 in 2-D.
    """
    nx, ny, nz = out.shape
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    for g in range(radii.size):
        r = radii[g]
        c0, c1, c2 = centers[g, 0], centers[g, 1], centers[g, 2]
        if not _ball_box(c0, c1, c2, r, reach, origin, dx, nx, ny, nz, lo, hi):
            continue
        for i in range(lo[0], hi[0] + 1):
            x = origin[0] + (i + 0.5) * dx - c0
            for j in range(lo[1], hi[1] + 1):
                y = origin[1] + (j + 0.5) * dx - c1
                for k in range(lo[2], hi[2] + 1):
                    z = (origin[2] + (k + 0.5) * dx - c2) if nz > 1 else 0.0
                    v = r - np.sqrt(x * x + y * y + z * z)
                    if v > out[i, j, k]:
                        out[i, j, k] = v


@njit(cache=True)
def spheres_sdf_brute(out, cells, origin, dx, centers, radii):
    """Exact signed distance at the listed flat cells by a scan over every ball."""
    nx, ny, nz = out.shape
    of = out.ravel()
    for q in range(cells.size):
        c = cells[q]
        i = c // (ny * nz)
        j = (c // nz) % ny
        k = c % nz
        x = origin[0] + (i + 0.5) * dx
        y = origin[1] + (j + 0.5) * dx
        z = (origin[2] + (k + 0.5) * dx) if nz > 1 else 0.0
        best = -_BIG
        for g in range(radii.size):
            dx0 = x - centers[g, 0]
            dy0 = y - centers[g, 1]
            dz0 = z - centers[g, 2]
            v = radii[g] - np.sqrt(dx0 * dx0 + dy0 * dy0 + dz0 * dz0)
            if v > best:
                best = v
        of[c] = best


@njit(cache=True)
def spheres_sdf_masked(out, mark, origin, dx, centers, radii, reach):
    """:func:`spheres_sdf` on the marked cells only: the same values there, bit for bit.

    ``out`` must hold ``-inf`` on the marked cells (``mark``: uint8, same shape); each
    ball updates the marked cells of its bounding box grown by ``reach``. Cost: the
    cells of each ball's box (a test of ``mark`` each) plus the marked ones it updates.
    """
    nx, ny, nz = out.shape
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    for g in range(radii.size):
        r = radii[g]
        c0, c1, c2 = centers[g, 0], centers[g, 1], centers[g, 2]
        if not _ball_box(c0, c1, c2, r, reach, origin, dx, nx, ny, nz, lo, hi):
            continue
        for i in range(lo[0], hi[0] + 1):
            x = origin[0] + (i + 0.5) * dx - c0
            for j in range(lo[1], hi[1] + 1):
                y = origin[1] + (j + 0.5) * dx - c1
                for k in range(lo[2], hi[2] + 1):
                    if mark[i, j, k] == 0:
                        continue
                    z = (origin[2] + (k + 0.5) * dx - c2) if nz > 1 else 0.0
                    v = r - np.sqrt(x * x + y * y + z * z)
                    if v > out[i, j, k]:
                        out[i, j, k] = v
