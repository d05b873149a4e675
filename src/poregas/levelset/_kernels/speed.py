"""How far the zero level set of phi moved over a window of Eq. 2 iterations."""

from __future__ import annotations

import numpy as np
from numba import njit

from .stencil import _differs


@njit(cache=True)
def interface_motion(phi, cells, before):
    """``(largest |phi - before|, sign changes)`` over the interface cells among ``cells``.

    ``cells``: flat indices (the band at the start of the window), ``before``
    their values then. An interface cell has a face neighbour of the other
    sign now, or changed sign. Grid-pinned cells (``phi = psi``) and frozen
    cells do not change, so they count zero. One pass over ``cells``, serial
    (a few microseconds per thousand cells).
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sx = ny * nz
    largest = 0.0
    flips = 0
    for q in range(cells.size):
        c = cells[q]
        v = pf[c]
        neg = v < 0.0
        flipped = neg != (before[q] < 0.0)
        if flipped:
            flips += 1
        elif not (
            _differs(pf, c, c // sx, nx, sx, False, neg)
            or _differs(pf, c, (c // nz) % ny, ny, nz, False, neg)
            or _differs(pf, c, c % nz, nz, 1, False, neg)
        ):
            continue
        d = abs(v - before[q])
        largest = max(largest, d)
    return largest, np.int64(flips)
