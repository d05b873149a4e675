"""Whole-grid reinitialisation by an exact Euclidean feature transform (both cores).

The interface cells (a sign change next to them) get their sub-cell closest
point as in :mod:`.reinit`. A separable feature transform
(lower envelopes of parabolas along x, y and z: Felzenszwalb & Huttenlocher
2012) then gives every cell its nearest interface cell, and the cell's value
is its distance to the tangent plane at the nearest closest point among the
interface cells of its 26 neighbours (``sweeps`` Jacobi sweeps). Every pass
runs over independent grid lines, so the cost is a few sweeps of the grid
shared by the cores, whatever the band width.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .reinit import (
    _cpdist,
    _interface_point,
    _interior,
    _neighbour,
    _neighbours,
    _plane_distance,
    _put_point,
)
from .stencil import _differs

_INF = np.inf


@njit(cache=True, parallel=True)
def _flag_interface(pf, nx, ny, nz, per, flag, per_slab):
    """``flag[c] = 1`` where a face neighbour of c has the other sign; counts per x-slab."""
    sx = ny * nz
    for ii in prange(nx):
        i = np.int64(ii)
        cnt = 0
        for j in range(ny):
            for k in range(nz):
                c = i * sx + j * nz + k
                neg = pf[c] < 0.0
                hit = (_differs(pf, c, i, nx, sx, per[0], neg) or _differs(pf, c, j, ny, nz, per[1], neg)
                       or _differs(pf, c, k, nz, 1, per[2], neg))
                flag[c] = 1 if hit else 0
                cnt += hit
        per_slab[i] = cnt


@njit(cache=True, parallel=True)
def _fill_seeds(pf, nx, ny, nz, per, flag, first, seed, cp, dist, g):
    """Closest points of the flagged cells, numbered slab by slab from ``first``; ``g`` = 0 there, inf elsewhere."""
    sx = ny * nz
    for ii in prange(nx):
        i = np.int64(ii)
        m = first[i]
        for j in range(ny):
            for k in range(nz):
                c = i * sx + j * nz + k
                if flag[c] == 0:
                    seed[c] = -1
                    g[c] = _INF
                    continue
                _, d, c0, c1, c2, n0, n1, n2 = _interface_point(pf, c, i, j, k, nx, ny, nz, per)
                _put_point(cp, m, c0, c1, c2, n0, n1, n2)
                dist[m] = d
                seed[c] = m
                g[c] = 0.0
                m += 1


@njit(cache=True, inline="always")
def _envelope(f, lab, n, periodic, v, z, fo, lo):
    """1-D squared distance transform of the sampled function ``f`` (inf = no seed).

    ``fo[p] = min_q (p - q)^2 + f[q]`` and ``lo[p]`` the label of the minimiser,
    for p in 0..n-1; on a periodic line the seeds repeat with period n.
    ``v`` (int) and ``z`` (float) are scratch of size ``3 n + 1``.
    """
    reps = 3 if periodic else 1
    off = -n if periodic else 0
    k = -1
    for t in range(reps * n):
        q = t + off
        fq = f[t % n]
        if fq == _INF:
            continue
        if k < 0:
            k = 0
            v[0] = q
            z[0] = -_INF
            z[1] = _INF
            continue
        while True:
            r = v[k]
            s = ((fq + q * q) - (f[(r - off) % n] + r * r)) / (2.0 * (q - r))
            if s <= z[k]:
                k -= 1
                if k < 0:
                    break
            else:
                break
        k += 1
        v[k] = q
        z[k] = s if k > 0 else -_INF
        z[k + 1] = _INF
    if k < 0:
        for p in range(n):
            fo[p] = _INF
            lo[p] = -1
        return
    k = 0
    for p in range(n):
        while z[k + 1] < p:
            k += 1
        r = v[k]
        idx = (r - off) % n
        fo[p] = (p - r) * (p - r) + f[idx]
        lo[p] = lab[idx]


@njit(cache=True, parallel=True)
def _transform_axis(g, lab, nx, ny, nz, ax, periodic):
    """One separable pass of the feature transform along axis ``ax`` (in place)."""
    dims = (nx, ny, nz)
    n = dims[ax]
    if n == 1:
        return
    strides = (ny * nz, nz, 1)
    st = strides[ax]
    # the lines: every cell of the plane normal to ax
    a1 = (ax + 1) % 3
    a2 = (ax + 2) % 3
    n1 = dims[a1]
    n2 = dims[a2]
    s1 = strides[a1]
    s2 = strides[a2]
    for ll in prange(n1 * n2):
        line = np.int64(ll)
        base = (line // n2) * s1 + (line % n2) * s2
        f = np.empty(n)
        lb = np.empty(n, np.int32)
        fo = np.empty(n)
        lo = np.empty(n, np.int32)
        v = np.empty(3 * n + 1, np.int64)
        z = np.empty(3 * n + 2)
        for p in range(n):
            f[p] = g[base + p * st]
            lb[p] = lab[base + p * st]
        _envelope(f, lb, n, periodic, v, z, fo, lo)
        for p in range(n):
            g[base + p * st] = fo[p]
            lab[base + p * st] = lo[p]


@njit(cache=True, parallel=True)
def _relabel(nx, ny, nz, per, lab, cp, width, out):
    """``out[c]``: of the seeds of c and of its 26 neighbours in ``lab``, the one whose closest point is nearest.

    The nearest seed centre is not always the nearest closest point; a Jacobi
    sweep (reads ``lab``, writes ``out``) within ``width + 2`` cells.
    """
    sx = ny * nz
    dims = (nx, ny, nz)
    lim = (width + 2.0) * (width + 2.0)
    off = _neighbours(nz)
    for ii in prange(nx):
        i = np.int64(ii)
        for j in range(ny):
            for k in range(nz):
                c = i * sx + j * nz + k
                s = lab[c]
                out[c] = s
                if s < 0:
                    continue
                d2 = _cpdist(i, j, k, cp, s, dims, per)
                if d2 > lim:
                    continue
                inside = _interior(i, j, k, nx, ny, nz)
                for t in range(off.shape[0]):
                    n, _, _, _ = _neighbour(i, j, k, off, t, nx, ny, nz, per, inside)
                    if n < 0:
                        continue
                    u = lab[n]
                    if u >= 0 and u != s:
                        e2 = _cpdist(i, j, k, cp, u, dims, per)
                        if e2 < d2:
                            d2 = e2
                            s = u
                out[c] = s


@njit(cache=True, parallel=True)
def _band_values(pf, nx, ny, nz, per, seed, lab, cp, dist, width, h, keep_interface, slack, out):
    """Signed distance from each cell's seed (tangent plane); ``+-width`` beyond the band."""
    sx = ny * nz
    dims = (nx, ny, nz)
    for ii in prange(nx):
        i = np.int64(ii)
        for j in range(ny):
            for k in range(nz):
                c = i * sx + j * nz + k
                a = pf[c]
                m = seed[c]
                if m >= 0:
                    if keep_interface:
                        out[c] = a
                    else:
                        d = min(dist[m], width) * h
                        out[c] = -d if a < 0.0 else d
                    continue
                s = lab[c]
                if s < 0:
                    out[c] = -width * h if a < 0.0 else width * h
                    continue
                d2 = _cpdist(i, j, k, cp, s, dims, per)
                d = min(_plane_distance(i, j, k, cp, s, d2, dims, per, slack), width) * h
                out[c] = -d if a < 0.0 else d


@njit(cache=True)
def reinit_transform(phi, h, width, px, py, pz, keep_interface, out, sweeps):
    """Signed distance to the zero level set of ``phi`` within ``width`` cells, whole grid.

    The same interface construction and tangent-plane values as
    :mod:`.reinit`, with the nearest interface cell found by the
    exact feature transform instead of layer-by-layer propagation. ``h`` is
    the cell size; ``out`` may not be ``phi``.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    of = out.ravel()
    per = (px and nx > 1, py and ny > 1, pz and nz > 1)
    flag = np.empty(pf.size, np.uint8)
    per_slab = np.empty(nx, np.int64)
    _flag_interface(pf, nx, ny, nz, per, flag, per_slab)
    first = np.zeros(nx, np.int64)
    for i in range(1, nx):
        first[i] = first[i - 1] + per_slab[i - 1]
    m = first[nx - 1] + per_slab[nx - 1]
    seed = np.empty(pf.size, np.int32)
    cp = np.empty((m, 6))
    dist = np.empty(m)
    g = np.empty(pf.size)
    _fill_seeds(pf, nx, ny, nz, per, flag, first, seed, cp, dist, g)
    lab = seed.copy()
    for ax in (2, 1, 0):
        _transform_axis(g, lab, nx, ny, nz, ax, per[ax])
    other = np.empty_like(lab)
    for _ in range(sweeps):
        _relabel(nx, ny, nz, per, lab, cp, width, other)
        lab, other = other, lab
    # unrefined, the nearest closest point may lie up to ~1.4 cells off the normal
    slack = 2.0 if sweeps == 0 else 1.0
    _band_values(pf, nx, ny, nz, per, seed, lab, cp, dist, width, h, keep_interface, slack, of)
