"""Kernels of the water forest: a spanning forest of the water connected to its sources, kept up as water is lost.

Flat (C-order) arrays of a grid of ``shape`` (3,) int64. ``state`` (uint8) is 1 for a cell of the
forest, 2 for an orphan (a forest cell whose path to its root was cut this call), 3 for a cell lost
this call and 0 for any other cell; each cell's children are a list, ``first_child`` (-1: none) and
``next_sibling`` (-1: the end). The roots are the source cells. Cells are water while ``phi >= 0``;
water is only ever lost.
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
def _wrap(i, n, wrap):
    """Index ``i`` on an axis of ``n`` cells: as it is inside, modulo ``n`` past an end if ``wrap``, else -1."""
    if 0 <= i < n:
        return i
    if wrap == 0 or n < 2:
        return -1
    return i % n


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
        i = _wrap(i0 + di, nx, periodic[0])
        if i < 0:
            continue
        for dj in range(-1, 2):
            j = _wrap(j0 + dj, ny, periodic[1])
            if j < 0:
                continue
            for d in range(-dk, dk + 1):
                steps = abs(di) + abs(dj) + abs(d)
                if steps == 0 or (not full and steps != 1):
                    continue
                k = _wrap(k0 + d, nz, periodic[2])
                if k < 0:
                    continue
                buf[m] = (i * ny + j) * nz + k
                m += 1
    return m


@njit(cache=True, inline="always")
def _link(c, p, first_child, next_sibling):
    """Make ``c`` a child of ``p`` (at the head of its list)."""
    next_sibling[c] = first_child[p]
    first_child[p] = c


@njit(cache=True)
def _join(queue, n_q, shape, periodic, full, edge, state, first_child, next_sibling):
    """Join to the forest the orphans (state 2) that the forest cells ``queue[:n_q]`` reach (breadth first).

    Each joins the first cell that reaches it (a child of it) and is queued in its turn. Cost: 3^d - 1
    neighbour checks per queued cell (sequential).
    """
    offs = _offsets(shape, full)
    buf = np.empty(26, np.int64)
    head = 0
    while head < n_q:
        x = queue[head]
        head += 1
        m = _neighbours(x, offs, edge, shape, periodic, full, buf)
        for a in range(m):
            q = buf[a]
            if state[q] == 2:
                state[q] = 1
                _link(q, x, first_child, next_sibling)
                queue[n_q] = q
                n_q += 1


@njit(cache=True)
def build_forest(phi, water, source, shape, periodic, full, edge, state, first_child, next_sibling, queue, cut):
    """Grow the forest from the ``source`` cells (breadth first) through the ``water`` cells; the rest is cut.

    ``water`` (uint8) flags the cells that may join (with ``phi >= 0``); ``source`` the linear indices of the
    roots (those that are water); ``queue`` (the water's size) is scratch. The water not reached goes to
    ``cut``; returns its number.
    Cost: two passes over the grid and one visit of each reached cell (3^d - 1 neighbour checks; sequential).
    """
    n = phi.size
    first_child[:] = -1
    for c in range(n):  # all the water an orphan to start with
        state[c] = 2 if (water[c] != 0 and phi[c] >= 0.0) else 0
    n_q = 0
    for t in range(source.size):
        c = source[t]
        if state[c] == 2:
            state[c] = 1
            queue[n_q] = c
            n_q += 1
    _join(queue, n_q, shape, periodic, full, edge, state, first_child, next_sibling)
    n_cut = 0
    for c in range(n):
        if state[c] == 2:
            state[c] = 0
            cut[n_cut] = c
            n_cut += 1
    return n_cut


@njit(cache=True, inline="always")
def _orphan_children(x, state, first_child, next_sibling, orphans, n_orph):
    """Mark the forest children of ``x`` as orphans (appended to ``orphans``); returns the new count."""
    ch = first_child[x]
    while ch >= 0:
        if state[ch] == 1:
            state[ch] = 2
            orphans[n_orph] = ch
            n_orph += 1
        ch = next_sibling[ch]
    return n_orph


@njit(cache=True)
def cut_forest(phi, changed, shape, periodic, full, edge, state, first_child, next_sibling, lost, orphans, queue,
               cut):
    """Drop the forest cells of ``changed`` with ``phi < 0``; re-root what hung below them; cut what cannot be.

    ``changed`` holds the linear indices of every cell whose ``phi`` may have fallen below 0 since the last
    call (more do no harm). The forest cells below a lost one (its descendants, through the child lists)
    are orphans; an orphan with a forest neighbour joins it, and the orphans it reaches join through it
    (breadth first); the orphans that remain have no path to a source and go to ``cut`` (and leave the
    forest). ``lost``, ``orphans`` and ``queue`` (the water's size) are scratch. Returns the number cut:
    the same cells as flooding the water from the sources. Child lists keep the cells that left the forest
    (lost or cut) as entries to step over: such a cell never joins a list again.
    Cost: a check per changed cell, a visit of each orphan (its child list and 3^d - 1 neighbours; sequential).
    """
    n_lost = 0
    for t in range(changed.size):
        c = changed[t]
        if state[c] == 1 and phi[c] < 0.0:
            state[c] = 3
            lost[n_lost] = c
            n_lost += 1
    n_orph = 0
    for t in range(n_lost):
        n_orph = _orphan_children(lost[t], state, first_child, next_sibling, orphans, n_orph)
    head = 0
    while head < n_orph:
        n_orph = _orphan_children(orphans[head], state, first_child, next_sibling, orphans, n_orph)
        head += 1
    for t in range(n_lost):
        state[lost[t]] = 0
    for t in range(n_orph):
        first_child[orphans[t]] = -1
    offs = _offsets(shape, full)
    buf = np.empty(26, np.int64)
    n_q = 0
    for t in range(n_orph):  # the orphans next to the forest join it ...
        c = orphans[t]
        m = _neighbours(c, offs, edge, shape, periodic, full, buf)
        for a in range(m):
            if state[buf[a]] == 1:
                _link(c, buf[a], first_child, next_sibling)
                queue[n_q] = c
                n_q += 1
                break
    for t in range(n_q):
        state[queue[t]] = 1
    _join(queue, n_q, shape, periodic, full, edge, state, first_child, next_sibling)  # ... and what they reach
    n_cut = 0
    for t in range(n_orph):
        c = orphans[t]
        if state[c] == 2:
            state[c] = 0
            cut[n_cut] = c
            n_cut += 1
    return n_cut
