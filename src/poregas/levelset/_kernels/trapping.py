"""Kernels of the water forest: a spanning forest of the water connected to its sources, kept up as water is lost.

Flat (C-order) arrays of a grid of ``shape`` (3,) int64. ``state`` (uint8) is 1 for a cell of the
forest, 2 for an orphan (a forest cell whose path to its root was cut this call) and 0 for any other
cell; ``parent`` holds each forest cell's parent (-1 at a root, a source cell); ``order`` lists the
forest's cells parents first (-1 marks a dropped entry), ``n_order`` entries of its capacity (twice
the water's cells). Cells are water while ``phi >= 0``; water is only ever lost.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _offsets(shape, full):
    """Flat-index offsets of a cell's neighbours (all 3^d - 1, or the 2d face ones) on a C-order grid of ``shape``."""
    ny, nz = shape[1], shape[2]
    dk = 0 if nz == 1 else 1
    out = np.empty(26, np.int64)
    m = 0
    for di in range(-1, 2):
        for dj in range(-1, 2):
            for k in range(-dk, dk + 1):
                steps = abs(di) + abs(dj) + abs(k)
                if steps == 0 or (not full and steps != 1):
                    continue
                out[m] = (di * ny + dj) * nz + k
                m += 1
    return out[:m]


@njit(cache=True)
def boundary_cells(shape):
    """uint8 flags (flat, C order) of the cells on the grid's boundary: every face; in 2-D (nz = 1) the four edges."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    edge = np.zeros(nx * ny * nz, np.uint8)
    for i in range(nx):
        for j in range(ny):
            side = i == 0 or i == nx - 1 or j == 0 or j == ny - 1
            base = (i * ny + j) * nz
            if side:
                for k in range(nz):
                    edge[base + k] = 1
            elif nz > 1:
                edge[base] = 1
                edge[base + nz - 1] = 1
    return edge


@njit(cache=True, inline="always")
def _neighbours(c, offs, edge, shape, periodic, full, buf):
    """The neighbours of cell ``c`` into ``buf`` (fixed order, the periodic axes wrapped); returns their number."""
    if edge[c] == 0:
        for t in range(offs.size):
            buf[t] = c + offs[t]
        return offs.size
    nx, ny, nz = shape[0], shape[1], shape[2]
    dk = 0 if nz == 1 else 1
    k0 = c % nz
    j0 = (c // nz) % ny
    i0 = c // (ny * nz)
    m = 0
    for di in range(-1, 2):
        i = i0 + di
        if i < 0 or i >= nx:
            if periodic[0] == 0 or nx < 2:
                continue
            i %= nx
        for dj in range(-1, 2):
            j = j0 + dj
            if j < 0 or j >= ny:
                if periodic[1] == 0 or ny < 2:
                    continue
                j %= ny
            for d in range(-dk, dk + 1):
                steps = abs(di) + abs(dj) + abs(d)
                if steps == 0 or (not full and steps != 1):
                    continue
                k = k0 + d
                if k < 0 or k >= nz:
                    if periodic[2] == 0 or nz < 2:
                        continue
                    k %= nz
                buf[m] = (i * ny + j) * nz + k
                m += 1
    return m


@njit(cache=True)
def build_forest(phi, water, source, shape, periodic, full, edge, state, parent, order, cut):
    """Grow the forest from the ``source`` cells (breadth first) through the ``water`` cells; the rest is cut.

    ``water`` (uint8) flags the cells that may join (with ``phi >= 0``); ``source`` the linear indices of the
    roots (those that are water). The water not reached goes to ``cut``. Returns ``(n_order, n_cut)``.
    Cost: one visit of each reached cell (3^d - 1 neighbour checks) and one pass over the grid (sequential).
    """
    n = phi.size
    offs = _offsets(shape, full)
    buf = np.empty(26, np.int64)
    state[:] = 0
    n_order = 0
    for t in range(source.size):
        c = source[t]
        if water[c] != 0 and phi[c] >= 0.0 and state[c] == 0:
            state[c] = 1
            parent[c] = -1
            order[n_order] = c
            n_order += 1
    head = 0
    while head < n_order:
        c = order[head]
        head += 1
        m = _neighbours(c, offs, edge, shape, periodic, full, buf)
        for a in range(m):
            q = buf[a]
            if state[q] == 0 and water[q] != 0 and phi[q] >= 0.0:
                state[q] = 1
                parent[q] = c
                order[n_order] = q
                n_order += 1
    n_cut = 0
    for c in range(n):
        if state[c] == 0 and water[c] != 0 and phi[c] >= 0.0:
            cut[n_cut] = c
            n_cut += 1
    return n_order, n_cut


@njit(cache=True)
def cut_forest(phi, shape, periodic, full, edge, state, parent, order, n_order, slot, orphans, cut):
    """Drop the forest's cells with ``phi < 0``; re-root what lost its path; the water left without one is cut.

    One pass over ``order`` (compacting it) drops the lost cells and marks as orphans the cells whose parent
    is lost or an orphan. An orphan with a forest neighbour joins it, and the orphans it reaches (breadth
    first) join through it; the orphans that remain have no path to a source and go to ``cut`` (and leave
    the forest). ``slot`` (the grid's size) and ``orphans`` (the order's capacity) are scratch.
    Returns ``(n_order, n_cut)``: the same cells as flooding the water from the sources.
    Cost: one pass over the forest (a parent check per cell) and 3^d - 1 neighbour checks per orphan (sequential).
    """
    offs = _offsets(shape, full)
    buf = np.empty(26, np.int64)
    w = 0
    n_orph = 0
    for t in range(n_order):
        c = order[t]
        if c < 0:
            continue
        if phi[c] < 0.0:
            state[c] = 0
            continue
        p = parent[c]
        if p >= 0 and state[p] != 1:
            state[c] = 2
            slot[c] = w
            orphans[n_orph] = c
            n_orph += 1
        order[w] = c
        w += 1
    n_order = w
    head = n_order
    for t in range(n_orph):  # the orphans next to the forest join it ...
        c = orphans[t]
        m = _neighbours(c, offs, edge, shape, periodic, full, buf)
        for a in range(m):
            if state[buf[a]] == 1:
                parent[c] = buf[a]
                order[slot[c]] = -1
                order[n_order] = c
                n_order += 1
                break
    for t in range(head, n_order):
        state[order[t]] = 1
    while head < n_order:  # ... and the orphans they reach join through them, breadth first
        x = order[head]
        head += 1
        m = _neighbours(x, offs, edge, shape, periodic, full, buf)
        for a in range(m):
            q = buf[a]
            if state[q] == 2:
                state[q] = 1
                parent[q] = x
                order[slot[q]] = -1
                order[n_order] = q
                n_order += 1
    n_cut = 0
    for t in range(n_orph):
        c = orphans[t]
        if state[c] == 2:
            state[c] = 0
            order[slot[c]] = -1
            cut[n_cut] = c
            n_cut += 1
    return n_order, n_cut
