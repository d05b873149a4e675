"""Numba kernels of the packing package: the minimum image of a box, the cell-list
Verlet neighbour list and the wrap of positions into a box (the FIRE minimisation
of the packing generator, threaded, is in :mod:`poregas.packing._kernels_fire`).

Private: :mod:`poregas.packing.neighbours` (the neighbour list) and
:mod:`poregas.packing.generate` (the packing generator) validate inputs and
document the algorithms. Every kernel works in 2D and 3D (``x`` has shape
``(n, d)``) and takes the box in its kernel form (:meth:`Box.kernel_form`):
``lengths`` float64[d], ``periodic`` bool[d] and, where cells are needed,
``origin`` float64[d]. Every separation goes through :func:`minimum_image`.

Every kernel here is serial, so results are bit-for-bit the same for any number
of numba threads (the packing generator's threaded scan of :func:`_scan` over
fixed blocks of grains gives the same pairs in the same order as :func:`build_pairs`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Most cells a neighbour list uses per grain (dilute systems get larger cells instead of empty ones).
_MAX_CELLS_PER_GRAIN = 8


@njit(cache=True)
def minimum_image(t, length, periodic):
    """Shortest periodic image of the separation ``t`` along one axis of edge ``length``.

    ``t`` itself on a wall axis (``periodic`` False) and whenever
    ``|t| <= length / 2`` (then no division is done); else
    ``t - length * rint(t / length)``, the formula of :meth:`Box.minimum_image`,
    so both give the same bits. O(1); inlined by LLVM into the calling kernel.
    """
    if periodic and (t > 0.5 * length or t < -0.5 * length):
        return t - length * np.rint(t / length)
    return t


@njit(cache=True)
def max_displacement2(x, x_ref, lengths, periodic):
    """Largest squared minimum-image displacement ``|x_i - x_ref_i|^2`` over the grains. O(n d)."""
    n, d = x.shape
    best = 0.0
    for i in range(n):
        s = 0.0
        for k in range(d):
            t = minimum_image(x[i, k] - x_ref[i, k], lengths[k], periodic[k])
            s += t * t
        best = max(best, s)
    return best


@njit(cache=True)
def needs_rebuild(x, x_ref, skin, lengths, periodic):
    """True when some grain moved more than ``skin / 2`` (minimum image) since ``x_ref``. O(n d)."""
    return max_displacement2(x, x_ref, lengths, periodic) > 0.25 * skin * skin


@njit(cache=True)
def _axis_range(xw, cut, hc, nc, periodic):
    """Cells that the interval ``[xw - cut, xw + cut]`` touches along one axis.

    Returns ``(first, last, wrap)``; every cell once. Periodic axis: all cells
    (no wrap) when the interval spans the axis, else ``first..last`` taken
    modulo ``nc``. Wall axis: ``first..last`` clamped to the cells.
    """
    lo = int(np.floor((xw - cut) / hc))
    hi = int(np.floor((xw + cut) / hc))
    if not periodic:
        return max(lo, 0), min(hi, nc - 1), False
    if hi - lo + 1 >= nc:
        return 0, nc - 1, False
    return lo, hi, True


@njit(cache=True)
def _cell_edge(r, skin, lengths, n, d):
    """Cell edge ``2 mean(r) + skin``, enlarged where it would make more than
    ``_MAX_CELLS_PER_GRAIN`` cells per grain (dilute systems, zero radii)."""
    h = 2.0 * r.mean() + skin
    vol = 1.0
    for k in range(d):
        vol *= lengths[k]
    floor_h = (vol / (_MAX_CELLS_PER_GRAIN * max(n, 1))) ** (1.0 / d)
    return max(h, floor_h)


@njit(cache=True)
def _cell_grid(x, r, skin, lengths, periodic, origin):
    """Cell list (CSR by cell) with cells of edge >= 2 mean(r) + skin.

    Returns ``(bad, nc, hc, count, order, xw, xs, rs)``: ``bad = -1`` or the
    first grain with a non-finite coordinate or outside ``[origin, origin + L]``
    along a wall axis (then the rest is not filled); cells per axis, cell edges,
    cell offsets into ``order`` (grains sorted by cell), the positions relative
    to ``origin``, wrapped along periodic axes, and ``x``, ``r`` in cell order
    (``xs[t] = x[order[t]]``, so a cell's grains are read from contiguous memory). On a wall axis cells clamp at the
    walls (a grain on the upper wall is in the last cell). O(n + cells).
    """
    n, d = x.shape
    h = _cell_edge(r, skin, lengths, n, d)
    nc = np.ones(3, np.int64)
    hc = np.ones(3)
    for k in range(d):
        nc[k] = max(1, int(np.floor(lengths[k] / h)))
        hc[k] = lengths[k] / nc[k]
    ncell = nc[0] * nc[1] * nc[2]
    inv = 1.0 / lengths
    # counting sort of the grains by cell (CSR layout)
    cid = np.zeros((n, 3), np.int64)
    xw = np.zeros((n, 3))
    count = np.zeros(ncell + 1, np.int64)
    order = np.empty(n, np.int64)
    for i in range(n):
        for k in range(d):
            xi = x[i, k]
            if not np.isfinite(xi) or (not periodic[k] and (xi < origin[k] or xi > origin[k] + lengths[k])):
                return i, nc, hc, count, order, xw, xw, r
            u = (xi - origin[k]) * inv[k]
            if periodic[k]:
                u -= np.floor(u)
            ck = int(u * nc[k])
            if ck >= nc[k]:
                ck = nc[k] - 1
            cid[i, k] = ck
            xw[i, k] = u * lengths[k]
        c = (cid[i, 0] * nc[1] + cid[i, 1]) * nc[2] + cid[i, 2]
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    for i in range(n):
        c = (cid[i, 0] * nc[1] + cid[i, 1]) * nc[2] + cid[i, 2]
        order[fill[c]] = i
        fill[c] += 1
    xs = np.empty((n, d))
    rs = np.empty(n)
    for t in range(n):
        j = order[t]
        rs[t] = r[j]
        for k in range(d):
            xs[t, k] = x[j, k]
    return -1, nc, hc, count, order, xw, xs, rs


@njit(cache=True)
def _wrap_cell(a, n, wrap):
    if wrap:
        if a < 0:
            return a + n
        if a >= n:
            return a - n
    return a


@njit(cache=True)
def _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, out, o0, cap):
    """Half-list neighbours of grain ``i`` written to ``out[o0:]``; returns their number.

    A pair is found from its larger grain (ties: the smaller index), which scans
    the cells that the cube of half-edge ``2 r_i + skin`` around it touches, so a
    wide size distribution costs O(sum r_i^d) rather than O(n r_max^d). Slots
    at or past ``cap`` are counted, not written.
    """
    d = x.shape[1]
    ri = r[i]
    cut_i = 2.0 * ri + skin
    a0, a1, wa = _axis_range(xw[i, 0], cut_i, hc[0], nc[0], periodic[0])
    b0, b1, wb = _axis_range(xw[i, 1], cut_i, hc[1], nc[1], periodic[1])
    if d == 3:
        c0, c1, wc = _axis_range(xw[i, 2], cut_i, hc[2], nc[2], periodic[2])
    else:
        c0, c1, wc = 0, 0, False
    m = 0
    for a in range(a0, a1 + 1):
        aa = _wrap_cell(a, nc[0], wa)
        for b in range(b0, b1 + 1):
            base = (aa * nc[1] + _wrap_cell(b, nc[1], wb)) * nc[2]
            for c in range(c0, c1 + 1):
                q = base + _wrap_cell(c, nc[2], wc)
                for t in range(count[q], count[q + 1]):
                    j = order[t]
                    rj = rs[t]
                    if rj > ri or (rj == ri and j <= i):
                        continue
                    s = 0.0
                    for k in range(d):
                        dx = minimum_image(xs[t, k] - x[i, k], lengths[k], periodic[k])
                        s += dx * dx
                    cut = ri + rj + skin
                    if s < cut * cut:
                        if o0 + m < cap:
                            out[o0 + m] = j
                        m += 1
    return m


@njit(cache=True)
def build_pairs(x, r, skin, lengths, periodic, origin, pi, pj):
    """Fill ``pi, pj`` with the pairs closer than ``r_i + r_j + skin`` (minimum image).

    The one neighbour-list build (see :mod:`poregas.packing.neighbours`): a
    cell list with cells of edge >= 2 mean(r) + skin, periodic or clamped at
    the walls per axis; grains are scanned in index order, so ``pi`` ascends
    and the result is the same for any number of threads (the build is
    serial: measured faster than a two-pass threaded build on this shared
    2-core machine). Returns the number of pairs ``m``; when it exceeds
    ``len(pi)`` the arrays hold only the first ones and the caller must retry
    with larger arrays. Returns ``-1 - i`` when grain ``i`` has a non-finite
    coordinate or lies outside ``[origin, origin + L]`` along a wall axis.
    Needs ``r_1 + r_2 + skin < L / 2`` on every periodic axis (``r_1, r_2`` the
    two largest radii; checked by the callers). O(n) time and memory for a
    dense pack.
    """
    n = x.shape[0]
    bad, nc, hc, count, order, xw, xs, rs = _cell_grid(x, r, skin, lengths, periodic, origin)
    if bad >= 0:
        return -1 - bad
    cap = pi.shape[0]
    m = 0
    for i in range(n):
        k = _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, pj, m, cap)
        for t in range(m, min(m + k, cap)):
            pi[t] = i
        m += k
    return m


@njit(cache=True)
def wrap(x, lengths, periodic, origin):
    """Wrap positions ``x`` (in place) into ``[origin, origin + L)`` along periodic axes. O(n d).

    Positions already inside are not touched (not even by ``- origin + origin``).
    """
    n, d = x.shape
    for i in range(n):
        for k in range(d):
            if not periodic[k]:
                continue
            t = x[i, k] - origin[k]
            if t < 0.0 or t >= lengths[k]:
                t -= lengths[k] * np.floor(t / lengths[k])
                if t >= lengths[k]:
                    t = 0.0
                x[i, k] = t + origin[k]
