"""The moving part of the band (the cells near interface cells that Eq. 2 still moves) and grid-mask dilation."""

from __future__ import annotations

from numba import njit, prange

from .stencil import _on_interface


@njit(cache=True, parallel=True)
def _mark_movers(pf, cells, before, thr, nx, ny, nz, mask):
    """``mask[c] = 1`` at each of ``cells`` that moved by more than ``thr`` since ``before`` and is an interface
    cell (a face neighbour of the other sign); the other cells are left alone (both cores)."""
    for q in prange(cells.size):
        c = cells[q]
        if abs(pf[c] - before[q]) > thr and _on_interface(pf, c, nx, ny, nz, pf[c] < 0.0):
            mask[c] = 1


@njit(cache=True)
def moving_region(phi, cells, before, thr, reach, mask, scratch):
    """``mask`` (uint8, the grid's shape): 1 within ``reach`` cells (a cube) of a moving interface cell, else 0.

    A moving interface cell is one of ``cells`` (flat indices, with ``before``
    their values at an earlier time) whose value changed by more than ``thr``
    and that has a face neighbour of the other sign. ``scratch`` is a uint8
    array of the grid's size. Cost: one pass over ``cells`` and
    :func:`dilate` (three passes over the grid).
    """
    nx, ny, nz = phi.shape
    mask.ravel()[:] = 0
    _mark_movers(phi.ravel(), cells, before, thr, nx, ny, nz, mask.ravel())
    dilate(mask, reach, scratch)


@njit(cache=True, parallel=True)
def _dilate_lines(src, dst, n_lines, length, stride, line_step, inner, reach):
    """``dst = 1`` where ``src`` has a 1 within ``reach`` cells along one axis (a running count per line)."""
    for line in prange(n_lines):
        base = (line // inner) * line_step + line % inner
        count = 0
        for p in range(min(reach, length)):
            count += src[base + p * stride]
        for p in range(length):
            ahead = p + reach
            if ahead < length:
                count += src[base + ahead * stride]
            behind = p - reach - 1
            if behind >= 0:
                count -= src[base + behind * stride]
            dst[base + p * stride] = 1 if count > 0 else 0


@njit(cache=True)
def dilate(mask, reach, scratch):
    """``mask`` (uint8, 3-D) grown by ``reach`` cells in a cube, in place; ``scratch`` the same size.

    Cost: three passes over the grid, grid lines on all cores, whatever ``reach``.
    """
    nx, ny, nz = mask.shape
    m = mask.ravel()
    s = scratch.ravel()
    _dilate_lines(m, s, ny * nz, nx, ny * nz, ny * nz, ny * nz, reach)  # along x: lines (j, k)
    if ny > 1:
        _dilate_lines(s, m, nx * nz, ny, nz, ny * nz, nz, reach)  # along y: lines (i, k)
    else:
        m[:] = s
    if nz > 1:
        _dilate_lines(m, s, nx * ny, nz, 1, nz, 1, reach)  # along z: lines (i, j)
        m[:] = s
