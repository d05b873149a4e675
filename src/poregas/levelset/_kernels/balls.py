"""Kernels of the morphological drainage: a union of balls as a level set, the flood of its centres, its volume."""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _extent(base, R2):
    """The largest integer e >= 0 with ``base + e * e <= R2`` (as compared in floating point), -1 if none."""
    if base > R2:
        return -1
    e = int(np.sqrt(R2 - base))
    while base + (e + 1) * (e + 1) <= R2:
        e += 1
    while e > 0 and base + e * e > R2:
        e -= 1
    return e


@njit(cache=True, parallel=True)
def insert_balls(phi, psi, centres, sides, first, r, reach, dx, periodic, lost):
    """``phi = max(min(phi, |x - s| dx - r), psi)`` at each cell x within ``reach`` of a centre s.

    ``centres`` (m, 3) int64 cell indices sorted by their first column, ``first[i]``
    the index of the first centre with x index >= i (length nx + 1); ``r`` and
    ``reach`` in length units; ``periodic`` (3,) uint8 wraps an axis. ``phi >= psi``
    must hold on entry. ``sides[q]`` (uint8, bit a for face neighbour a of
    :func:`_neighbour`) flags the neighbours of centre q that are centres already in
    ``phi`` or in this call, with a radius of at least ``r``: beyond a centre
    neighbour s + e, every cell x with ``e . (x - s) >= 1`` is strictly nearer to it,
    so the ball of s is written only on its side of each (a centre amid centres
    writes its own cell only) and the result is the same bits as the whole balls.
    Every cell is written, frozen ones too (the caller puts those back); ``lost``
    (uint8, flat) is set at each cell the call takes from ``phi >= 0`` to below. Each
    x-row is written by one thread only, and min/max are exact, so the result does
    not depend on the thread count or the centres' order; :func:`insert_balls_serial`
    is the same on the calling thread alone (no parallel region: for small grids).
    Cost: per centre, the cells of its ball of radius ``reach`` on its free sides
    (scan lines, the innermost along z without branches).
    """
    for ii in prange(phi.shape[0]):
        _ball_slab(np.int64(ii), phi, psi, centres, sides, first, r, reach, dx, periodic, lost)


@njit(cache=True)
def insert_balls_serial(phi, psi, centres, sides, first, r, reach, dx, periodic, lost):
    """:func:`insert_balls` on the calling thread (the same bits)."""
    for i in range(phi.shape[0]):
        _ball_slab(i, phi, psi, centres, sides, first, r, reach, dx, periodic, lost)


@njit(cache=True, inline="always")
def _ball_slab(i, phi, psi, centres, sides, first, r, reach, dx, periodic, lost):
    """The cells of x-slab ``i`` of :func:`insert_balls`."""
    nx, ny, nz = phi.shape
    R = reach / dx
    ri = int(np.floor(R))
    R2 = R * R
    flat = phi.reshape(-1)
    sflat = psi.reshape(-1)
    for oi in range(-ri, ri + 1):
        ci = i - oi
        if ci < 0 or ci >= nx:
            if periodic[0] == 0:
                continue
            ci = ci % nx
        di2 = oi * oi
        ej = _extent(di2, R2)
        if ej < 0:
            continue
        if periodic[1] == 0:
            ej = min(ej, ny - 1)
        for q in range(first[ci], first[ci + 1]):
            side = sides[q]
            if (oi > 0 and side & 2) or (oi < 0 and side & 1):
                continue
            cj = centres[q, 1]
            ck = centres[q, 2]
            j0 = 0 if side & 4 else -ej
            j1 = 0 if side & 8 else ej
            for oj in range(j0, j1 + 1):
                j = cj + oj
                if j < 0 or j >= ny:
                    if periodic[1] == 0:
                        continue
                    j = j % ny
                dj2 = di2 + oj * oj
                ek = 0 if nz == 1 else _extent(dj2, R2)
                if periodic[2] == 0:
                    ek = min(ek, nz - 1)
                k0 = ck if side & 16 else ck - ek
                k1 = ck if side & 32 else ck + ek
                row = (i * ny + j) * nz
                if periodic[2] == 0:
                    _row_min(flat, sflat, lost, row, max(k0, 0), min(k1, nz - 1) + 1, ck, dj2, dx, r)
                else:  # the row wraps: the cells k0 .. k1 modulo nz, a piece per period
                    lo = k0
                    while lo <= k1:
                        base = (lo // nz) * nz
                        hi = min(k1 + 1, base + nz)
                        _row_min(flat, sflat, lost, row, lo - base, hi - base, ck - base, dj2, dx, r)
                        lo = hi


@njit(cache=True, inline="always")
def _row_min(flat, sflat, lost, row, k0, k1, ck, dj2, dx, r):
    """``flat[row + k] = max(sflat[row + k], min(flat[row + k], sqrt(dj2 + (k - ck)^2) dx - r))``, k0 <= k < k1.

    ``lost[row + k]`` is set where the value falls from >= 0 to below.
    """
    for k in range(k0, k1):
        ok = k - ck
        v = np.sqrt(np.float64(dj2 + ok * ok)) * dx - r
        c = row + k
        old = flat[c]
        new = max(sflat[c], min(old, v))
        flat[c] = new
        lost[c] |= (old >= 0.0) & (new < 0.0)


@njit(cache=True, inline="always")
def _neighbour(c, a, nx, ny, nz, periodic):
    """Linear index of face neighbour ``a`` (0..5: -x, +x, -y, +y, -z, +z) of cell ``c``, or -1 past a wall."""
    k = c % nz
    j = (c // nz) % ny
    i = c // (ny * nz)
    if a == 0:
        i -= 1
    elif a == 1:
        i += 1
    elif a == 2:
        j -= 1
    elif a == 3:
        j += 1
    elif a == 4:
        k -= 1
    else:
        k += 1
    if i < 0 or i >= nx:
        if periodic[0] == 0 or nx < 2:
            return -1
        i %= nx
    if j < 0 or j >= ny:
        if periodic[1] == 0 or ny < 2:
            return -1
        j %= ny
    if k < 0 or k >= nz:
        if periodic[2] == 0 or nz < 2:
            return -1
        k %= nz
    return (i * ny + j) * nz + k


@njit(cache=True)
def grow_connected(connected, candidate, source, starts, shape, periodic, out):
    """Flood the ``connected`` cells through ``candidate`` cells (face neighbours) from the ``starts``.

    Flat (C-order) uint8 arrays of a grid of ``shape`` (3,): a start joins when it
    is a candidate not yet connected that is a ``source`` cell or has a connected
    face neighbour; every candidate reachable from a joining cell joins too.
    The linear indices of the cells that joined go to ``out``; their number is
    returned. The set reached does not depend on the order of the starts.
    Cost: one neighbour check per start, six per joining cell (sequential).
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    n_out = 0
    stack = np.empty(out.size, np.int64)
    for t in range(starts.size):
        s = starts[t]
        if connected[s] != 0 or candidate[s] == 0:
            continue
        joined = source[s] != 0
        a = 0
        while not joined and a < 6:
            q = _neighbour(s, a, nx, ny, nz, periodic)
            joined = q >= 0 and connected[q] != 0
            a += 1
        if not joined:
            continue
        connected[s] = 1
        out[n_out] = s
        n_out += 1
        top = 1
        stack[0] = s
        while top > 0:
            top -= 1
            c = stack[top]
            for a in range(6):
                q = _neighbour(c, a, nx, ny, nz, periodic)
                if q >= 0 and connected[q] == 0 and candidate[q] != 0:
                    connected[q] = 1
                    out[n_out] = q
                    n_out += 1
                    stack[top] = q
                    top += 1
    return n_out


@njit(cache=True)
def centre_sides(connected, cells, shape, periodic):
    """For each cell of ``cells``, the bits a (0..5, as :func:`_neighbour`) of its face neighbours that are ``connected``.

    A neighbour past a wall is not. Cost: six checks per cell.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    out = np.zeros(cells.size, np.uint8)
    for t in range(cells.size):
        c = cells[t]
        bits = 0
        for a in range(6):
            q = _neighbour(c, a, nx, ny, nz, periodic)
            if q >= 0 and connected[q] != 0:
                bits |= 1 << a
        out[t] = bits
    return out


@njit(cache=True, inline="always")
def _wetting_slab(phi, psi, h, i):
    """Sum over x-slab ``i`` of ``clip(1/2 - max(-phi, psi) / h, 0, 1)`` (in index order)."""
    ny, nz = phi.shape[1], phi.shape[2]
    s = 0.0
    for j in range(ny):
        for k in range(nz):
            f = -phi[i, j, k]
            p = psi[i, j, k]
            v = 0.5 - max(p, f) / h
            if v >= 1.0:
                s += 1.0
            elif v > 0.0:
                s += v
    return s


@njit(cache=True, parallel=True)
def _wetting_slabs(phi, psi, h, out, touched):
    """``out[i]``: the sum of :func:`_wetting_slab` for the ``touched`` slabs (cleared), threads sharing them."""
    for ii in prange(phi.shape[0]):
        i = np.int64(ii)
        if touched[i] != 0:
            touched[i] = 0
            out[i] = _wetting_slab(phi, psi, h, i)


@njit(cache=True)
def _wetting_slabs_serial(phi, psi, h, out, touched):
    """:func:`_wetting_slabs` on the calling thread."""
    for i in range(phi.shape[0]):
        if touched[i] != 0:
            touched[i] = 0
            out[i] = _wetting_slab(phi, psi, h, i)


@njit(cache=True)
def wetting_cells(phi, psi, h, slabs, touched, parallel):
    """Cells (fractional) of wetting phase, ``{max(-phi, psi) < 0}``, on 3-D views; slab sums added in order.

    The volume fractions of :func:`~poregas.levelset.measures.volume_fraction`
    of the wetting level set, without temporaries; the same bits as
    ``region_cells`` of ``max(-phi, psi)``, for any thread count and with
    ``parallel`` or not (threads share the slabs, or the calling thread sums
    them). ``slabs`` (length nx) holds each x-slab's sum from the last call:
    only the slabs flagged in ``touched`` (uint8, cleared here) are summed again.
    Cost: one pass over the touched slabs.
    """
    if parallel:
        _wetting_slabs(phi, psi, h, slabs, touched)
    else:
        _wetting_slabs_serial(phi, psi, h, slabs, touched)
    total = 0.0
    for i in range(slabs.size):
        total += slabs[i]
    return total
