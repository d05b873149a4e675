"""Numba kernels of the packing generator: cell lists, Verlet pair lists, harmonic
soft-sphere forces and FIRE energy minimisation in a periodic box.

Private: called only by :mod:`poregas.packing.generate`, which validates inputs
and documents the algorithm. Every kernel works in 2D and 3D (``x`` has shape
``(n, d)``) and costs O(n) per sweep. The Verlet-list build (about half the
time of a FIRE minimisation: ~0.85 us per grain against ~0.06 us for a force
sweep) runs on all numba threads and gives the same pairs in the same order as
the serial :func:`build_pairs`; everything else is single-threaded, so results
are bit-for-bit the same for any number of threads.

Energy (lengths in units of the mean radius)::

    U = 1/2 * sum over overlapping pairs (r_i + r_j - |x_i - x_j|)**2

so the force on a grain is the sum of its overlaps along the contact normals.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

# FIRE parameters: the values recommended by Bitzek et al. 2006, PRL 97, 170201.
_N_MIN = 5
_F_INC = 1.1
_F_DEC = 0.5
ALPHA0 = 0.1
_F_ALPHA = 0.99

# status codes of fire_minimize
RELAXED = 0  # energy reached ~0: no overlap left (unjammed)
JAMMED = 1  # forces balanced with overlaps left (jammed)
MAX_STEPS = 2  # step budget exhausted


@njit(cache=True)
def _axis_range(xw, cut, hc, nc):
    """Cells that the interval ``[xw - cut, xw + cut]`` touches along one axis.

    Returns ``(first, last, wrap)``; every cell once: all of them (no wrap) when
    the interval spans the axis, else ``first..last`` taken modulo ``nc``.
    """
    lo = int(np.floor((xw - cut) / hc))
    hi = int(np.floor((xw + cut) / hc))
    if hi - lo + 1 >= nc:
        return 0, nc - 1, False
    return lo, hi, True


@njit(cache=True)
def _cell_grid(x, r, skin, box):
    """Cell list (CSR by cell) with cells of edge >= 2 mean(r) + skin.

    Returns ``(nc, hc, count, order, xw)``: cells per axis, cell edges, cell
    offsets into ``order`` (grains sorted by cell) and the wrapped positions.
    """
    n, d = x.shape
    h = 2.0 * r.mean() + skin
    nc = np.ones(3, np.int64)
    hc = np.ones(3)
    for k in range(d):
        nc[k] = max(1, int(np.floor(box[k] / h)))
        hc[k] = box[k] / nc[k]
    ncell = nc[0] * nc[1] * nc[2]
    inv = 1.0 / box
    # counting sort of the grains by cell (CSR layout)
    cid = np.zeros((n, 3), np.int64)
    xw = np.zeros((n, 3))
    count = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        for k in range(d):
            u = x[i, k] * inv[k]
            u -= np.floor(u)
            ck = int(u * nc[k])
            if ck >= nc[k]:
                ck = nc[k] - 1
            cid[i, k] = ck
            xw[i, k] = u * box[k]
        c = (cid[i, 0] * nc[1] + cid[i, 1]) * nc[2] + cid[i, 2]
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = (cid[i, 0] * nc[1] + cid[i, 1]) * nc[2] + cid[i, 2]
        order[fill[c]] = i
        fill[c] += 1
    return nc, hc, count, order, xw


@njit(cache=True)
def build_pairs(x, r, skin, box, pi, pj):
    """Fill ``pi, pj`` with the pairs closer than ``r_i + r_j + skin`` (minimum image).

    Cell list with cells of edge >= 2 mean(r) + skin. Each pair is found from
    its larger grain, which scans the cells that the cube of half-edge
    ``2 r_i + skin`` around it touches; so a wide
    size distribution costs O(sum r_i^d) rather than O(n r_max^d). Returns the
    number of pairs; when it exceeds ``len(pi)`` the arrays hold only the first
    ones and the caller must retry with larger arrays. Needs
    ``2 max(r) + skin < min(box) / 2`` (checked by the caller).
    """
    n, d = x.shape
    nc, hc, count, order, xw = _cell_grid(x, r, skin, box)
    inv = 1.0 / box
    cap = pi.shape[0]
    m = 0
    for i in range(n):
        ri = r[i]
        cut_i = 2.0 * ri + skin
        a0, a1, wa = _axis_range(xw[i, 0], cut_i, hc[0], nc[0])
        b0, b1, wb = _axis_range(xw[i, 1], cut_i, hc[1], nc[1])
        if d == 3:
            c0, c1, wc = _axis_range(xw[i, 2], cut_i, hc[2], nc[2])
        else:
            c0, c1, wc = 0, 0, False
        for a in range(a0, a1 + 1):
            aa = a
            if wa:
                if aa < 0:
                    aa += nc[0]
                elif aa >= nc[0]:
                    aa -= nc[0]
            for b in range(b0, b1 + 1):
                bb = b
                if wb:
                    if bb < 0:
                        bb += nc[1]
                    elif bb >= nc[1]:
                        bb -= nc[1]
                base = (aa * nc[1] + bb) * nc[2]
                for c in range(c0, c1 + 1):
                    cc = c
                    if wc:
                        if cc < 0:
                            cc += nc[2]
                        elif cc >= nc[2]:
                            cc -= nc[2]
                    q = base + cc
                    for t in range(count[q], count[q + 1]):
                        j = order[t]
                        rj = r[j]
                        if rj > ri or (rj == ri and j <= i):
                            continue
                        s = 0.0
                        for k in range(d):
                            dx = x[j, k] - x[i, k]
                            dx -= box[k] * np.floor(dx * inv[k] + 0.5)
                            s += dx * dx
                        cut = ri + rj + skin
                        if s < cut * cut:
                            if m < cap:
                                pi[m] = i
                                pj[m] = j
                            m += 1
    return m


@njit(cache=True)
def _scan(i, x, r, xw, skin, box, inv, nc, hc, count, order, out, o0, bound_only):
    """Half-list neighbours of grain ``i`` (the rule of :func:`build_pairs`) written
    to ``out[o0:]``; returns their number. With ``bound_only`` nothing is written and
    the return value is the population of the scanned cells (an upper bound)."""
    d = x.shape[1]
    ri = r[i]
    cut_i = 2.0 * ri + skin
    a0, a1, wa = _axis_range(xw[i, 0], cut_i, hc[0], nc[0])
    b0, b1, wb = _axis_range(xw[i, 1], cut_i, hc[1], nc[1])
    if d == 3:
        c0, c1, wc = _axis_range(xw[i, 2], cut_i, hc[2], nc[2])
    else:
        c0, c1, wc = 0, 0, False
    m = 0
    for a in range(a0, a1 + 1):
        aa = a
        if wa:
            if aa < 0:
                aa += nc[0]
            elif aa >= nc[0]:
                aa -= nc[0]
        for b in range(b0, b1 + 1):
            bb = b
            if wb:
                if bb < 0:
                    bb += nc[1]
                elif bb >= nc[1]:
                    bb -= nc[1]
            base = (aa * nc[1] + bb) * nc[2]
            for c in range(c0, c1 + 1):
                cc = c
                if wc:
                    if cc < 0:
                        cc += nc[2]
                    elif cc >= nc[2]:
                        cc -= nc[2]
                q = base + cc
                if bound_only:
                    m += count[q + 1] - count[q]
                    continue
                for t in range(count[q], count[q + 1]):
                    j = order[t]
                    rj = r[j]
                    if rj > ri or (rj == ri and j <= i):
                        continue
                    s = 0.0
                    for k in range(d):
                        dx = x[j, k] - x[i, k]
                        dx -= box[k] * np.floor(dx * inv[k] + 0.5)
                        s += dx * dx
                    cut = ri + rj + skin
                    if s < cut * cut:
                        out[o0 + m] = j
                        m += 1
    return m


@njit(parallel=True, cache=True)
def build_pairs_parallel(x, r, skin, box, pi, pj):
    """:func:`build_pairs` on all threads: the same pairs in the same order.

    Each grain's pairs are found in parallel (an upper-bound pass sizes the
    per-grain slots, a second pass fills them) and then packed in grain order,
    so ``pi, pj`` are identical to the serial result for any number of threads.
    """
    n, d = x.shape
    nc, hc, count, order, xw = _cell_grid(x, r, skin, box)
    inv = 1.0 / box
    dummy = np.empty(0, np.int64)
    bound = np.empty(n + 1, np.int64)
    bound[0] = 0
    for i in prange(n):
        bound[i + 1] = _scan(i, x, r, xw, skin, box, inv, nc, hc, count, order, dummy, 0, True)
    for i in range(n):
        bound[i + 1] += bound[i]
    slots = np.empty(bound[n], np.int64)
    off = np.empty(n + 1, np.int64)
    off[0] = 0
    for i in prange(n):
        off[i + 1] = _scan(i, x, r, xw, skin, box, inv, nc, hc, count, order, slots, bound[i], False)
    for i in range(n):
        off[i + 1] += off[i]
    m = off[n]
    if m > pi.shape[0]:
        return m
    for i in prange(n):
        o = off[i]
        for t in range(off[i + 1] - o):
            pi[o + t] = i
            pj[o + t] = slots[bound[i] + t]
    return m


@njit(cache=True)
def _forces3(x, r, box, pi, pj, m, f):
    bx, by, bz = box[0], box[1], box[2]
    ix, iy, iz = 1.0 / bx, 1.0 / by, 1.0 / bz
    u = 0.0
    nco = 0
    sov = 0.0
    for p in range(m):
        i = pi[p]
        j = pj[p]
        dx = x[j, 0] - x[i, 0]
        dx -= bx * np.floor(dx * ix + 0.5)
        dy = x[j, 1] - x[i, 1]
        dy -= by * np.floor(dy * iy + 0.5)
        dz = x[j, 2] - x[i, 2]
        dz -= bz * np.floor(dz * iz + 0.5)
        s = dx * dx + dy * dy + dz * dz
        sig = r[i] + r[j]
        if s < sig * sig and s > 0.0:
            dist = np.sqrt(s)
            ov = sig - dist
            u += 0.5 * ov * ov
            nco += 1
            sov += ov
            g = ov / dist
            f[i, 0] -= g * dx
            f[j, 0] += g * dx
            f[i, 1] -= g * dy
            f[j, 1] += g * dy
            f[i, 2] -= g * dz
            f[j, 2] += g * dz
    return u, nco, sov


@njit(cache=True)
def _forces2(x, r, box, pi, pj, m, f):
    bx, by = box[0], box[1]
    ix, iy = 1.0 / bx, 1.0 / by
    u = 0.0
    nco = 0
    sov = 0.0
    for p in range(m):
        i = pi[p]
        j = pj[p]
        dx = x[j, 0] - x[i, 0]
        dx -= bx * np.floor(dx * ix + 0.5)
        dy = x[j, 1] - x[i, 1]
        dy -= by * np.floor(dy * iy + 0.5)
        s = dx * dx + dy * dy
        sig = r[i] + r[j]
        if s < sig * sig and s > 0.0:
            dist = np.sqrt(s)
            ov = sig - dist
            u += 0.5 * ov * ov
            nco += 1
            sov += ov
            g = ov / dist
            f[i, 0] -= g * dx
            f[j, 0] += g * dx
            f[i, 1] -= g * dy
            f[j, 1] += g * dy
    return u, nco, sov


@njit(cache=True)
def forces(x, r, box, pi, pj, m, f):
    """Harmonic overlap forces into ``f``; returns (energy, number of contacts, sum of overlaps).

    Two grains at the same point exert no force on each other (no direction).
    """
    n, d = x.shape
    for i in range(n):
        for k in range(d):
            f[i, k] = 0.0
    if d == 3:
        return _forces3(x, r, box, pi, pj, m, f)
    return _forces2(x, r, box, pi, pj, m, f)


@njit(cache=True)
def _wrap(x, box):
    n, d = x.shape
    for i in range(n):
        for k in range(d):
            t = x[i, k]
            if t < 0.0 or t >= box[k]:
                t -= box[k] * np.floor(t / box[k])
                if t >= box[k]:
                    t = 0.0
                x[i, k] = t


def new_pair_arrays(n: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """Pair-list arrays sized for a dense pack (grown on demand by the caller)."""
    cap = max(64, (12 if d == 3 else 6) * n)
    return np.empty(cap, np.int64), np.empty(cap, np.int64)


@njit(cache=True)
def fire_minimize(x, v, state, r, inv_mass, box, skin, max_steps, u_tol, f_tol, pi, pj):
    """Minimise the overlap energy of grains ``x`` (modified in place) with FIRE.

    Stops when the energy per grain falls below ``u_tol`` (RELAXED), when the
    root-mean-square net force falls below ``f_tol`` times the mean contact
    overlap while overlaps remain (JAMMED), or after ``max_steps`` (MAX_STEPS).
    The Verlet list is rebuilt whenever a grain moved more than ``skin/2``.
    ``inv_mass`` holds the inverse inertia of each grain (FIRE only needs the
    right order of magnitude: it sets the stable time step of grains with many
    contacts).

    The FIRE state lives in ``v`` (velocities) and ``state`` = ``[dt, alpha,
    n_positive, dt_max]``, both updated in place, so a minimisation can be run
    in chunks of ``max_steps``: consecutive calls continue one minimisation
    (start a new one with ``v = 0`` and ``state = [dt0, 0.1, 0, 10 dt0]``).
    Each call starts with a fresh pair list and ends with the grains wrapped
    into the box, so the chunk length is part of the (deterministic) result.

    Returns
    -------
    status, steps, energy, n_contacts, mean_overlap, n_pairs_needed
        ``n_pairs_needed > len(pi)`` means the pair arrays were too small: the
        call stopped early with its state saved, and the caller continues it
        with larger arrays.
    """
    n, d = x.shape
    f = np.zeros((n, d))
    x0 = x.copy()
    m = build_pairs_parallel(x, r, skin, box, pi, pj)
    if m > pi.shape[0]:
        return MAX_STEPS, 0, 0.0, 0, 0.0, m
    u, nco, sov = forces(x, r, box, pi, pj, m, f)
    dt = state[0]
    alpha = state[1]
    npos = int(state[2])
    dtmax = state[3]
    half2 = 0.25 * skin * skin
    status = MAX_STEPS
    step = 0
    while step < max_steps:
        if u < u_tol * n:
            status = RELAXED
            break
        pw = 0.0
        vv = 0.0
        ff = 0.0
        for i in range(n):
            for k in range(d):
                pw += f[i, k] * v[i, k]
                vv += v[i, k] * v[i, k]
                ff += f[i, k] * f[i, k]
        if nco > 0 and np.sqrt(ff / n) < f_tol * sov / nco:
            status = JAMMED
            break
        # FIRE: mix the velocity towards the force, adapt the time step
        if pw > 0.0:
            a1 = 1.0 - alpha
            c = alpha * np.sqrt(vv / ff) if ff > 0.0 else 0.0
            npos += 1
            if npos > _N_MIN:
                dt = min(dt * _F_INC, dtmax)
                alpha *= _F_ALPHA
        else:
            npos = 0
            dt *= _F_DEC
            alpha = ALPHA0
            a1 = 0.0
            c = 0.0
        # semi-implicit Euler step, tracking the largest displacement
        moved = 0.0
        for i in range(n):
            s = 0.0
            w = dt * inv_mass[i]
            for k in range(d):
                vk = a1 * v[i, k] + c * f[i, k] + w * f[i, k]
                v[i, k] = vk
                x[i, k] += dt * vk
                t = x[i, k] - x0[i, k]
                s += t * t
            if s > moved:
                moved = s
        if moved > half2:
            _wrap(x, box)
            m = build_pairs_parallel(x, r, skin, box, pi, pj)
            if m > pi.shape[0]:
                step += 1
                state[0] = dt
                state[1] = alpha
                state[2] = npos
                return MAX_STEPS, step, u, nco, 0.0, m
            for i in range(n):
                for k in range(d):
                    x0[i, k] = x[i, k]
        u, nco, sov = forces(x, r, box, pi, pj, m, f)
        step += 1
    _wrap(x, box)
    state[0] = dt
    state[1] = alpha
    state[2] = npos
    mean_ov = sov / nco if nco > 0 else 0.0
    return status, step, u, nco, mean_ov, m


@njit(cache=True)
def contact_ratio_min(x, r, box, pi, pj, m):
    """Smallest ``|x_i - x_j| / (r_i + r_j)`` over the listed pairs (1e300 if none)."""
    n, d = x.shape
    best = 1e300
    for p in range(m):
        i = pi[p]
        j = pj[p]
        s = 0.0
        for k in range(d):
            t = x[j, k] - x[i, k]
            t -= box[k] * np.rint(t / box[k])
            s += t * t
        q = np.sqrt(s) / (r[i] + r[j])
        if q < best:
            best = q
    return best
