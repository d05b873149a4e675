"""Index and limiter helpers shared by the level-set kernels."""

from __future__ import annotations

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
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True, inline="always")
def _clamp(i, n):
    if i < 0:
        return 0
    if i >= n:
        return n - 1
    return i
