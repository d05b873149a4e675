"""The moving part of the band: the cells near interface cells that an Euler step of Eq. 2 still moves."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .flow import _euler_step
from .stencil import _differs


@njit(cache=True, parallel=True)
def _movers(pf, sf, band, work, nx, ny, nz, thr, flag):
    """``flag[q] = 1`` where band cell q is an interface cell whose Euler update ``max(work[q], psi)`` moves
    phi by more than ``thr`` (both cores)."""
    sx = ny * nz
    for q in prange(band.size):
        c = band[q]
        v = work[q]
        s = sf[c]
        new = max(s, v)
        flag[q] = 0
        if abs(new - pf[c]) > thr:
            neg = pf[c] < 0.0
            if (_differs(pf, c, c // sx, nx, sx, False, neg) or _differs(pf, c, (c // nz) % ny, ny, nz, False, neg)
                    or _differs(pf, c, c % nz, nz, 1, False, neg)):
                flag[q] = 1


@njit(cache=True)
def _paint(flag, coords, reach, nx, ny, nz, mark, value):
    """``mark = value`` in the cube of half-width ``reach`` around each flagged band cell (clipped at the faces)."""
    rz = reach if nz > 1 else 0
    for q in range(flag.size):
        if not flag[q]:
            continue
        i, j, k = coords[q, 0], coords[q, 1], coords[q, 2]
        for ii in range(max(i - reach, 0), min(i + reach + 1, nx)):
            for jj in range(max(j - reach, 0), min(j + reach + 1, ny)):
                base = (ii * ny + jj) * nz
                for kk in range(max(k - rz, 0), min(k + rz + 1, nz)):
                    mark[base + kk] = value


@njit(cache=True)
def moving_part(phi, psi, band, coords, a, b, dx, dt, kcap, thr, reach, work, mark):
    """Positions in ``band`` of the cells within ``reach`` cells (a cube) of a moving interface cell.

    A moving interface cell is a band cell with a face neighbour of the other
    sign whose next Euler step of Eq. 2 (:func:`~.flow.evolve`'s, with the
    grain constraint) changes phi by more than ``thr``. ``work`` has at least
    ``band.size`` entries; ``mark`` is an all-zero uint8 scratch of the grid's
    size, left so. Returns int64 positions in increasing order (so in grid
    order when ``band`` is). Cost: one rate sweep over the band (both cores)
    and ``(2 reach + 1)^3`` writes a moving cell (serial).
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sf = psi.ravel()
    _euler_step(pf, band, coords, nx, ny, nz, a, b, dx, dt, kcap, work)
    flag = np.empty(band.size, np.uint8)
    _movers(pf, sf, band, work, nx, ny, nz, thr, flag)
    _paint(flag, coords, reach, nx, ny, nz, mark, 1)
    n = 0
    for q in range(band.size):
        n += mark[band[q]]
    out = np.empty(n, np.int64)
    n = 0
    for q in range(band.size):
        if mark[band[q]]:
            out[n] = q
            n += 1
    _paint(flag, coords, reach, nx, ny, nz, mark, 0)
    return out
