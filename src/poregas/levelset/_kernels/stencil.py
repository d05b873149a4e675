"""Index and limiter helpers shared by the level-set kernels."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _nb(i: int, n: int, per: bool) -> int:
    """Neighbour index along one axis; -1 outside a non-periodic edge."""
    if i < 0:
        return i + n if per else -1
    if i >= n:
        return i - n if per else -1
    return i


@njit(cache=True, inline="always")
def _minmod(a: float, b: float) -> float:
    """The argument of smaller magnitude if both have the same sign, else 0."""
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True, inline="always")
def _minmod_select(a: float, b: float) -> float:
    """:func:`_minmod` without branches (the same value; faster where the signs vary from cell to cell)."""
    return 0.5 * (np.sign(a) + np.sign(b)) * min(abs(a), abs(b))


@njit(cache=True, inline="always")
def _clamp(i, n):
    if i < 0:
        return 0
    if i >= n:
        return n - 1
    return i


@njit(cache=True, inline="always")
def _differs(pf, c, p, n, st, per, neg):
    """Does a neighbour of c along one axis (index p of n, stride st) have the other sign?"""
    if n == 1:
        return False
    for s in (-1, 1):
        q = p + s
        if q < 0 or q >= n:
            if not per:
                continue
            q = q + n if q < 0 else q - n
        if (pf[c + (q - p) * st] < 0.0) != neg:
            return True
    return False


@njit(cache=True, inline="always")
def _on_interface(pf, c, nx, ny, nz, neg):
    """Has cell c (of sign ``neg``) a face neighbour of the other sign? Mirror faces, no periodic axis."""
    sx = ny * nz
    return (_differs(pf, c, c // sx, nx, sx, False, neg) or _differs(pf, c, (c // nz) % ny, ny, nz, False, neg)
            or _differs(pf, c, c % nz, nz, 1, False, neg))
