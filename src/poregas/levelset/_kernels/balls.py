"""Union of balls as a level set: each ball's signed distance min-ed into phi, floored at psi (both cores)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def insert_balls(phi, psi, frozen, centres, first, r, reach, dx, periodic):
    """``phi = max(min(phi, |x - s| dx - r), psi)`` at each unfrozen cell x within ``reach`` of a centre s.

    ``centres`` (m, 3) int64 cell indices sorted by their first column, ``first[i]``
    the index of the first centre with x index >= i (length nx + 1); ``r`` and
    ``reach`` in length units; ``periodic`` (3,) uint8 wraps an axis. Each
    x-row is written by one thread only, and min/max are exact, so the result
    does not depend on the thread count or the centres' order.
    Cost: per centre, the cells of its ball of radius ``reach``.
    """
    nx, ny, nz = phi.shape
    R = reach / dx
    ri = int(np.floor(R))
    rj = min(ri, ny - 1) if periodic[1] == 0 else ri
    rk = 0 if nz == 1 else (min(ri, nz - 1) if periodic[2] == 0 else ri)
    R2 = R * R
    for ii in prange(nx):
        i = np.int64(ii)
        for oi in range(-ri, ri + 1):
            ci = i - oi
            if ci < 0 or ci >= nx:
                if periodic[0] == 0:
                    continue
                ci = ci % nx
            di2 = oi * oi
            if di2 > R2:
                continue
            for q in range(first[ci], first[ci + 1]):
                cj = centres[q, 1]
                ck = centres[q, 2]
                for oj in range(-rj, rj + 1):
                    dj2 = di2 + oj * oj
                    if dj2 > R2:
                        continue
                    j = cj + oj
                    if j < 0 or j >= ny:
                        if periodic[1] == 0:
                            continue
                        j = j % ny
                    for ok in range(-rk, rk + 1):
                        d2 = dj2 + ok * ok
                        if d2 > R2:
                            continue
                        k = ck + ok
                        if k < 0 or k >= nz:
                            if periodic[2] == 0:
                                continue
                            k = k % nz
                        if frozen[i, j, k]:
                            continue
                        v = np.sqrt(d2) * dx - r
                        if v < phi[i, j, k]:  # phi >= psi holds already, so max(min(phi, v), psi) = max(v, psi)
                            p = psi[i, j, k]
                            phi[i, j, k] = v if v > p else p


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
def shell_cells(connected, cells, shape, periodic):
    """For each cell of ``cells``, True unless all six face neighbours are ``connected`` (a wall counts as not).

    Cost: six checks per cell.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    out = np.empty(cells.size, np.bool_)
    for t in range(cells.size):
        c = cells[t]
        edge = False
        for a in range(6):
            if nz == 1 and a >= 4:
                break
            q = _neighbour(c, a, nx, ny, nz, periodic)
            if q < 0 or connected[q] == 0:
                edge = True
                break
        out[t] = edge
    return out
