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
    _axis_range,
    _cell_of,
    _cell_shape,
    _forces2,
    _forces3,
    _scan,
    _sort_by_cell,
    _wrap_cell,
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
#: Extra pair slots per fast grain (a re-scan finds ~15 pairs within the early skin; overflow: a full build).
EXTRA_PER_FAST = 64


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
    bad, nc, hc, count, order, xw = _cell_grid_threaded(x, r, skin, lengths, periodic, origin)
    if bad >= 0:
        return -1 - bad, 0
    return _pairs_from_grid(x, r, skin, lengths, periodic, nc, hc, count, order, xw, pi, pj, scratch, counts)


@njit(parallel=True, cache=True)
def _pairs_from_grid(x, r, skin, lengths, periodic, nc, hc, count, order, xw, pi, pj, scratch, counts):
    """The pairs of :func:`build_pairs_threaded` from its cell grid (``_cell_grid``'s returns); its returns."""
    n = x.shape[0]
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


def fast_workspace(n: int, fraction: float) -> tuple:
    """The state of :func:`fire_minimize`'s partial list updates: up to ``fraction * n`` fast grains.

    ``(fast, flist, new, ei, ej, head, nxt, start, meta)``: a flag per grain, the
    fast grains, the scratch of one update's new ones, the extra pairs (``ei[p]``
    the grain whose re-scan found the pair, ``ej[p]`` the other), a linked list of
    each fast grain's extra pairs (``head``, ``nxt``), the main list's offsets per
    grain (``start``, n + 1) and ``meta = [fast grains, extra pairs, full builds, re-scans]`` (the last two
    counted over the workspace's life).
    ``fraction`` 0: every update is a full build (the serial kernels' rule).
    Memory ``(17 + (16 + 24 EXTRA_PER_FAST) fraction) n`` bytes (33 n at 1 %).
    """
    nf = int(fraction * n)
    ne = nf * EXTRA_PER_FAST
    return (
        np.zeros(n, np.bool_),
        np.empty(nf, np.int64),
        np.empty(nf, np.int64),
        np.empty(ne, np.int64),
        np.empty(ne, np.int64),
        np.full(n, -1, np.int64),
        np.empty(ne, np.int64),
        np.zeros(n + 1, np.int64),
        np.zeros(4, np.int64),
    )


@njit(cache=True)
def _listed(i, j, r, pj, start, fw):
    """True when the pair ``(i, j)`` is in the main list or among the extra pairs. O(pairs of i and j)."""
    fast, head, nxt, ej = fw[0], fw[5], fw[6], fw[4]
    a, b = (i, j) if r[j] < r[i] or (r[j] == r[i] and j > i) else (j, i)  # the grain whose scan lists it
    for t in range(start[a], start[a + 1]):
        if pj[t] == b:
            return True
    for a, b in ((i, j), (j, i)):
        if fast[a]:
            p = head[a]
            while p >= 0:
                if ej[p] == b:
                    return True
                p = nxt[p]
    return False


@njit(cache=True)
def _near(i, j, x0, r, skin, lengths, periodic):
    """True when the references of ``i`` and ``j`` are closer than ``r_i + r_j + skin`` (the list's test)."""
    s = 0.0
    for k in range(x0.shape[1]):
        t = minimum_image(x0[j, k] - x0[i, k], lengths[k], periodic[k])
        s += t * t
    cut = r[i] + r[j] + skin
    return s < cut * cut


@njit(cache=True)
def _add_pair(i, j, r, pj, start, fw):
    """Adds ``(i, j)`` to the extra pairs unless listed; returns False when the extra arrays are full."""
    if _listed(i, j, r, pj, start, fw):
        return True
    ei, ej, head, nxt, meta = fw[3], fw[4], fw[5], fw[6], fw[8]
    e = meta[1]
    if e >= ei.shape[0]:
        return False
    ei[e] = i
    ej[e] = j
    nxt[e] = head[i]
    head[i] = e
    meta[1] = e + 1
    return True


@njit(cache=True)
def _rescan(i, x0, r, rmax, skin, lengths, periodic, origin, grid, pj, start, fw):
    """Lists every pair of grain ``i`` whose references are within ``r_i + r_j + skin``: the grains not fast
    from the last build's cell grid (their reference is where it put them), the fast ones one by one.
    Returns False when the extra arrays are full. O(grains within ``r_i + r_max + skin`` + fast grains)."""
    nc, hc, count, order = grid
    fast, flist, meta = fw[0], fw[1], fw[8]
    d = x0.shape[1]
    lo = np.zeros(3, np.int64)
    hi = np.zeros(3, np.int64)
    wr = np.zeros(3, np.bool_)
    cut = r[i] + rmax + skin
    for k in range(d):
        u = (x0[i, k] - origin[k]) * (1.0 / lengths[k])
        if periodic[k]:
            u -= np.floor(u)
        lo[k], hi[k], wr[k] = _axis_range(u * lengths[k], cut, hc[k], nc[k], periodic[k])
    for a in range(lo[0], hi[0] + 1):
        aa = _wrap_cell(a, nc[0], wr[0])
        for b in range(lo[1], hi[1] + 1):
            base = (aa * nc[1] + _wrap_cell(b, nc[1], wr[1])) * nc[2]
            for c in range(lo[2], hi[2] + 1):
                q = base + _wrap_cell(c, nc[2], wr[2])
                for t in range(count[q], count[q + 1]):
                    j = order[t]
                    near = not fast[j] and _near(i, j, x0, r, skin, lengths, periodic)
                    if near and not _add_pair(i, j, r, pj, start, fw):
                        return False
    for q in range(meta[0]):
        j = flist[q]
        near = j != i and _near(i, j, x0, r, skin, lengths, periodic)
        if near and not _add_pair(i, j, r, pj, start, fw):
            return False
    return True


@njit(cache=True)
def update_list(x, x0, r, rmax, skin, lengths, periodic, origin, grid, pj, start, fw):
    """Keeps the pair list exact after a step in which some grain moved more than ``skin / 2`` from its reference.

    The grains past ``skin / 2`` (in index order) become fast: their reference is
    set to where they are and their pairs are found again (:func:`_rescan`), so
    every grain is again within ``skin / 2`` of its reference and every pair whose
    references are within ``r_i + r_j + skin`` is listed: no pair missing from the
    list can overlap. Returns False (nothing changed but references and flags of
    this update: the caller does a full build) when the fast grains would exceed
    the workspace or the extra pairs overflow. O(n d) plus the re-scans.
    """
    fast, flist, new, meta = fw[0], fw[1], fw[2], fw[8]
    n, d = x.shape
    half2 = 0.25 * skin * skin
    k = 0
    nf = meta[0]
    for i in range(n):
        s = 0.0
        for a in range(d):
            t = minimum_image(x[i, a] - x0[i, a], lengths[a], periodic[a])
            s += t * t
        if s > half2:
            if k >= new.shape[0] or (not fast[i] and nf >= flist.shape[0]):
                return False
            new[k] = i
            k += 1
            if not fast[i]:
                nf += 1
    for q in range(k):
        i = new[q]
        for a in range(d):
            x0[i, a] = x[i, a]
        if not fast[i]:
            fast[i] = True
            flist[meta[0]] = i
            meta[0] += 1
    meta[3] += k
    for q in range(k):
        if not _rescan(new[q], x0, r, rmax, skin, lengths, periodic, origin, grid, pj, start, fw):
            return False
    return True


@njit(parallel=True, cache=True)
def full_build(x, x0, r, skin, lengths, periodic, origin, pi, pj, scratch, counts, fw):
    """Builds the whole list (:func:`build_pairs_threaded`'s returns ``m, need``), sets every reference to
    ``x`` and clears the fast grains and extra pairs; also returns the cell grid. O(n)."""
    bad, nc, hc, count, order, xw = _cell_grid_threaded(x, r, skin, lengths, periodic, origin)
    grid = (nc, hc, count, order)
    if bad >= 0:
        return -1 - bad, 0, grid
    m, need = _pairs_from_grid(x, r, skin, lengths, periodic, nc, hc, count, order, xw, pi, pj, scratch, counts)
    fast, flist, head, start, meta = fw[0], fw[1], fw[5], fw[7], fw[8]
    for q in range(meta[0]):
        fast[flist[q]] = False
        head[flist[q]] = -1
    meta[0] = 0
    meta[1] = 0
    meta[2] += 1
    if need == 0 and 0 <= m <= pi.shape[0]:
        for i in range(x.shape[0]):
            start[i + 1] = start[i] + counts[i]
    x0[:] = x
    return m, need, grid


@njit(cache=True)
def extra_forces(x, r, lengths, periodic, fw, f):
    """Forces of the extra pairs added into ``f`` (serial, in list order); (energy, contacts, sum of overlaps)."""
    ne = fw[8][1]
    if x.shape[1] == 3:
        return _forces3(x, r, lengths, periodic, fw[3], fw[4], 0, ne, f)
    return _forces2(x, r, lengths, periodic, fw[3], fw[4], 0, ne, f)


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
    fw,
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
    rmax = r.max()
    m, need, grid = full_build(x, x0, r, skin, lengths, periodic, origin, pi, pj, scratch, counts, fw)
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
        if moved > half2 and not update_list(x, x0, r, rmax, skin, lengths, periodic, origin, grid, pj, fw[7], fw):
            wrap(x, lengths, periodic, origin)
            m, need, grid = full_build(x, x0, r, skin, lengths, periodic, origin, pi, pj, scratch, counts, fw)
            if need > 0 or m < 0 or m > pi.shape[0]:
                nstep += 1
                state[0] = dt
                state[1] = alpha
                state[2] = npos
                code = -2 - need if need > 0 else m
                return (OUTSIDE if m < 0 else MAX_STEPS), nstep, u, nco, 0.0, code
        u, nco, sov = forces_split(x, r, lengths, periodic, pi, pj, m, fb)
        if fw[8][1] > 0:
            u2, nco2, sov2 = extra_forces(x, r, lengths, periodic, fw, f)
            u += u2
            nco += nco2
            sov += sov2
        nstep += 1
    wrap(x, lengths, periodic, origin)
    state[0] = dt
    state[1] = alpha
    state[2] = npos
    mean_ov = sov / nco if nco > 0 else 0.0
    return status, nstep, u, nco, mean_ov, m
