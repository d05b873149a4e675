"""Threaded kernels of the FIRE jamming walk: the pair-list build, the force sweep and the step.

Private: :mod:`poregas.packing.generate` calls :func:`fire_minimize`, which
:mod:`poregas.packing._kernels` documents (the same arguments and FIRE rules).
Each FIRE step is three parallel regions, each a sweep over all grains or all
pairs (at 10^6 grains tens of milliseconds of work for one wake-up):

1. the force sweep: the half pair list cut in ``PAIR_BLOCKS`` (2) fixed ranges,
   each scattering its forces into its own array (no write conflicts, no atomics);
2. the sum of those arrays into the force, with the FIRE power ``F.v``, ``|v|^2``,
   ``|F|^2`` and the stopping test's ``sum |F_i|^2 inv_mass_i`` summed over fixed
   blocks of ``BLOCK`` grains and then in block order;
3. the velocity and position update, with the largest displacement since the
   last build (a maximum, exact in any order); a grain's move per step may be
   capped (``max_move``, the generator's stages far above jamming), its velocity scaled down.

The pair-list build scans fixed blocks of grains in parallel into one scratch
array and copies them in block order, so it gives exactly the pairs, in exactly
the order, of the serial :func:`poregas.packing._kernels.build_pairs`. Every cut
(pair ranges, grain blocks) depends on the sizes only, never on the thread
count, so a pack is the same bit for bit on any number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._kernels import (
    JAMMED,
    MAX_STEPS,
    OUTSIDE,
    RELAXED,
    _cell_of,
    _cell_shape,
    _forces2,
    _forces3,
    _scan,
    _sort_by_cell,
    fire_mix,
    minimum_image,
    wrap,
)

#: Grains per block of the parallel grain sweeps (fixed: it sets the order of the sums).
BLOCK = 8192
#: Fixed ranges of the pair list, each scattering into its own force array, from SPLIT_FROM grains on.
PAIR_BLOCKS = 2
#: Smaller packs keep one force array: then every sum runs in the serial kernels' order (the same bytes).
SPLIT_FROM = 20_000
#: Scratch slots per grain of the threaded build (a block that needs more asks for a larger scratch).
SCRATCH_PER_GRAIN = 16


def workspace(n: int, d: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The build's scratch and per-grain counts and the force arrays of :func:`fire_minimize` for ``n`` grains.

    ``PAIR_BLOCKS`` force arrays from ``SPLIT_FROM`` grains on, one below; the
    rule depends on ``n`` only. Memory ``(SCRATCH_PER_GRAIN + 1 + PAIR_BLOCKS d) 8 n`` bytes.
    """
    nb = max(1, -(-n // BLOCK))
    scratch = np.empty(nb * SCRATCH_PER_GRAIN * min(n, BLOCK), np.int64)
    return scratch, np.empty(n, np.int64), np.empty((PAIR_BLOCKS if n >= SPLIT_FROM else 1, n, d))


def grow_scratch(n: int, per_block: int) -> np.ndarray:
    """A build scratch with ``per_block`` slots (and a margin) for each of the blocks of ``n`` grains."""
    return np.empty(max(1, -(-n // BLOCK)) * (int(per_block * 1.25) + 64), np.int64)


@njit(parallel=True, cache=True)
def _cell_grid_threaded(x, r, skin, lengths, periodic, origin):
    """:func:`poregas.packing._kernels._cell_grid` with the grains' cells found in threads (the same result)."""
    n, d = x.shape
    nc, hc = _cell_shape(r, skin, lengths, n, d)
    xw = np.zeros((n, 3))
    cell = np.empty(n, np.int64)
    for i in prange(n):
        cell[i] = _cell_of(i, x, lengths, periodic, origin, nc, xw)
    for i in range(n):
        if cell[i] < 0:
            return i, nc, hc, np.zeros(1, np.int64), np.empty(0, np.int64), xw
    count, order = _sort_by_cell(cell, nc[0] * nc[1] * nc[2])
    return -1, nc, hc, count, order, xw


@njit(parallel=True, cache=True)
def build_pairs_threaded(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts):
    """:func:`poregas.packing._kernels.build_pairs` with the scan over blocks of ``BLOCK`` grains in threads.

    The same pairs in the same order. ``scratch`` (int64, ``nb * c`` slots for
    ``nb`` blocks, ``c`` per block) holds each block's ``j`` before they are copied
    in block order; ``counts`` (int64[n]) the pairs per grain. Returns ``(m,
    needed)``: ``m`` the number of pairs (``-1 - i`` for a bad grain ``i``, as
    ``build_pairs``; ``m > len(pi)``: ``pi, pj`` too short, nothing copied) and
    ``needed`` > 0 the scratch slots per block the fullest block needed, when it
    did not fit (then ``m`` is 0). O(n) for a dense pack.
    """
    n = x.shape[0]
    bad, nc, hc, count, order, xw = _cell_grid_threaded(x, r, skin, lengths, periodic, origin)
    if bad >= 0:
        return -1 - bad, 0
    nb = max(1, (n + BLOCK - 1) // BLOCK)
    per = scratch.shape[0] // nb
    filled = np.zeros(nb, np.int64)
    for b in prange(nb):
        o = b * per
        cap = o + per
        k = 0
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            c = _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, scratch, o + k, cap)
            counts[i] = c
            k += c
        filled[b] = k
    worst = 0
    for b in range(nb):
        worst = max(worst, filled[b])
    if worst > per:
        return 0, worst
    start = np.zeros(nb + 1, np.int64)
    for b in range(nb):
        start[b + 1] = start[b] + filled[b]
    m = start[nb]
    if m > pi.shape[0]:
        return m, 0
    for b in prange(nb):
        t = start[b]
        o = b * per
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            for q in range(counts[i]):
                pi[t] = i
                pj[t] = scratch[o]
                t += 1
                o += 1
    return m, 0


@njit(parallel=True, cache=True)
def forces_split(x, r, lengths, periodic, pi, pj, m, fb):
    """Overlap forces of the first ``m`` pairs: pair range ``b`` of ``PAIR_BLOCKS`` into ``fb[b]``.

    ``fb`` has shape ``(PAIR_BLOCKS, n, d)``; the force on grain ``i`` is the sum of
    ``fb[:, i]`` (see :func:`sum_power`). Returns (energy, contacts, sum of
    overlaps), the ranges' sums added in range order. O(n + m).
    """
    n, d = x.shape
    nb = fb.shape[0]
    part = np.zeros((nb, 3))
    for b in prange(nb):
        f = fb[b]
        for i in range(n):
            for k in range(d):
                f[i, k] = 0.0
        p0 = m * b // nb
        p1 = m * (b + 1) // nb
        if d == 3:
            u, nco, sov = _forces3(x, r, lengths, periodic, pi, pj, p0, p1, f)
        else:
            u, nco, sov = _forces2(x, r, lengths, periodic, pi, pj, p0, p1, f)
        part[b, 0] = u
        part[b, 1] = nco
        part[b, 2] = sov
    u = 0.0
    nco = 0
    sov = 0.0
    for b in range(nb):
        u += part[b, 0]
        nco += int(part[b, 1])
        sov += part[b, 2]
    return u, nco, sov


@njit(parallel=True, cache=True)
def sum_power(fb, v, inv_mass):
    """Sum the force arrays into ``fb[0]``; returns ``(F.v, |v|^2, |F|^2, sum |F_i|^2 inv_mass_i)`` summed over
    fixed grain blocks. O(n d)."""
    nf, n, d = fb.shape
    nb = max(1, (n + BLOCK - 1) // BLOCK)
    part = np.zeros((nb, 4))
    for b in prange(nb):
        pw = 0.0
        vv = 0.0
        ff = 0.0
        fm = 0.0
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            w = inv_mass[i]
            for k in range(d):
                fk = fb[0, i, k]
                for a in range(1, nf):
                    fk += fb[a, i, k]
                fb[0, i, k] = fk
                vk = v[i, k]
                pw += fk * vk
                vv += vk * vk
                ff += fk * fk
                fm += fk * fk * w
        part[b, 0] = pw
        part[b, 1] = vv
        part[b, 2] = ff
        part[b, 3] = fm
    pw = 0.0
    vv = 0.0
    ff = 0.0
    fm = 0.0
    for b in range(nb):
        pw += part[b, 0]
        vv += part[b, 1]
        ff += part[b, 2]
        fm += part[b, 3]
    return pw, vv, ff, fm


@njit(parallel=True, cache=True)
def step(x, v, f, x0, inv_mass, dt, a1, c, lengths, periodic, max_move):
    """Semi-implicit Euler step of FIRE (``v = a1 v + c F + dt F / m``, ``x += dt v``); returns the largest
    squared minimum-image displacement from ``x0``.

    A grain whose step ``dt |v|`` would exceed ``max_move`` has its velocity scaled
    down to move exactly ``max_move`` (``inf``: no cap, the plain step bit for bit). O(n d).
    """
    n, d = x.shape
    nb = max(1, (n + BLOCK - 1) // BLOCK)
    part = np.zeros(nb)
    cap2 = max_move * max_move
    vi = np.empty((nb, 3))
    for b in prange(nb):
        moved = 0.0
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            w = dt * inv_mass[i]
            vv = 0.0
            for k in range(d):
                vk = a1 * v[i, k] + c * f[i, k] + w * f[i, k]
                vi[b, k] = vk
                vv += vk * vk
            if dt * dt * vv > cap2:
                q = max_move / (dt * np.sqrt(vv))
                for k in range(d):
                    vi[b, k] *= q
            s = 0.0
            for k in range(d):
                vk = vi[b, k]
                v[i, k] = vk
                x[i, k] += dt * vk
                t = minimum_image(x[i, k] - x0[i, k], lengths[k], periodic[k])
                s += t * t
            moved = max(moved, s)
        part[b] = moved
    return part.max()


@njit(cache=True)
def _rebuild(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts):
    wrap(x, lengths, periodic, origin)
    return build_pairs_threaded(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts)


@njit(cache=True)
def fire_minimize(
    x,
    v,
    state,
    r,
    inv_mass,
    lengths,
    periodic,
    origin,
    skin,
    max_steps,
    u_tol,
    f_tol,
    pi,
    pj,
    scratch,
    counts,
    fb,
    max_move=np.inf,
):
    """:func:`poregas.packing._kernels.fire_minimize` on threads (its arguments, rules and returns).

    Also takes the build's ``scratch`` and ``counts`` (see :func:`build_pairs_threaded`), the force
    arrays ``fb`` (``(PAIR_BLOCKS, n, d)``) and ``max_move``, the largest distance a grain moves in one
    step (see :func:`step`; the default ``inf``, no cap, gives the serial kernel's rules). A call that needs more scratch stops with its state saved
    and returns ``-2 - slots`` (slots per block) as ``n_pairs_needed``; the caller grows it and continues.
    """
    n = x.shape[0]
    x0 = x.copy()
    m, need = build_pairs_threaded(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts)
    if need > 0:
        return MAX_STEPS, 0, 0.0, 0, 0.0, -2 - need
    if m < 0:
        return OUTSIDE, 0, 0.0, 0, 0.0, m
    if m > pi.shape[0]:
        return MAX_STEPS, 0, 0.0, 0, 0.0, m
    u, nco, sov = forces_split(x, r, lengths, periodic, pi, pj, m, fb)
    f = fb[0]
    dt = state[0]
    alpha = state[1]
    npos = int(state[2])
    dtmax = state[3]
    half2 = 0.25 * skin * skin
    status = MAX_STEPS
    nstep = 0
    while nstep < max_steps:
        if u < u_tol * n:
            status = RELAXED
            break
        pw, vv, ff, fm = sum_power(fb, v, inv_mass)
        if nco > 0 and np.sqrt(fm / n) < f_tol * sov / nco:
            status = JAMMED
            break
        a1, c, dt, alpha, npos = fire_mix(pw, vv, ff, dt, alpha, npos, dtmax)
        moved = step(x, v, f, x0, inv_mass, dt, a1, c, lengths, periodic, max_move)
        if moved > half2:
            m, need = _rebuild(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts)
            if need > 0 or m < 0 or m > pi.shape[0]:
                nstep += 1
                state[0] = dt
                state[1] = alpha
                state[2] = npos
                code = -2 - need if need > 0 else m
                return (OUTSIDE if m < 0 else MAX_STEPS), nstep, u, nco, 0.0, code
            x0[:] = x
        u, nco, sov = forces_split(x, r, lengths, periodic, pi, pj, m, fb)
        nstep += 1
    wrap(x, lengths, periodic, origin)
    state[0] = dt
    state[1] = alpha
    state[2] = npos
    mean_ov = sov / nco if nco > 0 else 0.0
    return status, nstep, u, nco, mean_ov, m
