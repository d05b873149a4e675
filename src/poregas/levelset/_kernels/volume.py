"""Volume of a level set's negative region, in one pass over the grid (both cores)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def _slab_cells(f, h, out):
    """``out[i]``: sum over x-slab i of ``clip(1/2 - f / h, 0, 1)``."""
    nx, ny, nz = f.shape
    for ii in prange(nx):
        i = np.int64(ii)
        s = 0.0
        for j in range(ny):
            for k in range(nz):
                v = 0.5 - f[i, j, k] / h
                if v >= 1.0:
                    s += 1.0
                elif v > 0.0:
                    s += v
        out[i] = s


@njit(cache=True)
def region_cells(f, h):
    """Cells (fractional) of ``{f < 0}``; slab sums added in order, so thread-count independent."""
    out = np.empty(f.shape[0])
    _slab_cells(f, h, out)
    total = 0.0
    for i in range(out.size):
        total += out[i]
    return total
