"""Numba kernels of the packing package: the minimum image of a box, the cell-list
Verlet neighbour list, harmonic soft-sphere forces and FIRE energy minimisation.

Private: :mod:`poregas.packing.neighbours` (the neighbour list) and
:mod:`poregas.packing.generate` (the packing generator) validate inputs and
document the algorithms. Every kernel works in 2D and 3D (``x`` has shape
``(n, d)``) and takes the box in its kernel form (:meth:`Box.kernel_form`):
``lengths`` float64[d], ``periodic`` bool[d] and, where cells are needed,
``origin`` float64[d]. Every separation goes through :func:`minimum_image`.

Every kernel here is serial, so results are bit-for-bit the same for any number
of numba threads (the threaded FIRE of packs from 20,000 grains is in
:mod:`poregas.packing._kernels_fire`: the same bytes for any thread count too). The Verlet-list build is serial too: on this shared 2-core
machine (load average ~9) one build of 100,000 random grains at fraction 0.64
took 228-248 ms serial against 314-441 ms for the former two-pass threaded
build on 1-2 threads, and ``generate_packing(20_000, seed=1)`` 17.1-17.8 s CPU /
32-40 s wall against 24.8-26.6 s / 48-67 s with it.

Energy (lengths in units of the mean radius)::

    U = 1/2 * sum over overlapping pairs (r_i + r_j - |x_i - x_j|)**2

so the force on a grain is the sum of its overlaps along the contact normals.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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
OUTSIDE = 3  # a grain left the box along a wall axis (walls exert no force in this kernel)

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
        if s > best:
            best = s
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
def _cell_shape(r, skin, lengths, n, d):
    """Cells per axis (int64[3], 1 past ``d``) and their edges, of edge >= :func:`_cell_edge`. O(d)."""
    h = _cell_edge(r, skin, lengths, n, d)
    nc = np.ones(3, np.int64)
    hc = np.ones(3)
    for k in range(d):
        nc[k] = max(1, int(np.floor(lengths[k] / h)))
        hc[k] = lengths[k] / nc[k]
    return nc, hc


@njit(cache=True)
def _cell_of(i, x, lengths, periodic, origin, nc, xw):
    """Cell of grain ``i`` (row-major over the axes), its position relative to ``origin`` wrapped along
    periodic axes written to ``xw[i]``; -1 for a non-finite coordinate or one outside ``[origin, origin + L]``
    along a wall axis. On a wall axis cells clamp (a grain on the upper wall is in the last cell). O(d)."""
    d = x.shape[1]
    c = 0
    for k in range(3):
        ck = 0
        if k < d:
            xi = x[i, k]
            if not np.isfinite(xi) or (not periodic[k] and (xi < origin[k] or xi > origin[k] + lengths[k])):
                return -1
            u = (xi - origin[k]) * (1.0 / lengths[k])
            if periodic[k]:
                u -= np.floor(u)
            ck = min(int(u * nc[k]), nc[k] - 1)
            xw[i, k] = u * lengths[k]
        c = c * nc[k] + ck
    return c


@njit(cache=True)
def _sort_by_cell(cell, ncell):
    """Counting sort of the grains by ``cell``: ``(count, order)``, CSR offsets of each cell into ``order``
    (grains in index order within a cell). O(n + cells)."""
    n = cell.shape[0]
    count = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        count[cell[i] + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return count, order


@njit(cache=True)
def _cell_grid(x, r, skin, lengths, periodic, origin):
    """Cell list (CSR by cell) with cells of edge >= 2 mean(r) + skin.

    Returns ``(bad, nc, hc, count, order, xw)``: ``bad = -1`` or the first
    grain with a non-finite coordinate or outside ``[origin, origin + L]`` along
    a wall axis (then the rest is not filled); cells per axis, cell edges, cell
    offsets into ``order`` (grains sorted by cell) and the positions relative to
    ``origin``, wrapped along periodic axes (:func:`_cell_of`). O(n + cells).
    """
    n, d = x.shape
    nc, hc = _cell_shape(r, skin, lengths, n, d)
    xw = np.zeros((n, 3))
    cell = np.empty(n, np.int64)
    for i in range(n):
        cell[i] = _cell_of(i, x, lengths, periodic, origin, nc, xw)
        if cell[i] < 0:
            return i, nc, hc, np.zeros(1, np.int64), np.empty(0, np.int64), xw
    count, order = _sort_by_cell(cell, nc[0] * nc[1] * nc[2])
    return -1, nc, hc, count, order, xw


@njit(cache=True)
def _wrap_cell(a, n, wrap):
    if wrap:
        if a < 0:
            return a + n
        if a >= n:
            return a - n
    return a


@njit(cache=True)
def _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, out, o0, cap):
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
                    rj = r[j]
                    if rj > ri or (rj == ri and j <= i):
                        continue
                    s = 0.0
                    for k in range(d):
                        dx = minimum_image(x[j, k] - x[i, k], lengths[k], periodic[k])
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
    bad, nc, hc, count, order, xw = _cell_grid(x, r, skin, lengths, periodic, origin)
    if bad >= 0:
        return -1 - bad
    cap = pi.shape[0]
    m = 0
    for i in range(n):
        k = _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, pj, m, cap)
        for t in range(m, min(m + k, cap)):
            pi[t] = i
        m += k
    return m


@njit(cache=True)
def _forces3(x, r, lengths, periodic, pi, pj, p0, p1, f):
    """Forces of the pairs ``p0..p1 - 1`` added into ``f``; returns (energy, contacts, sum of overlaps)."""
    lx, ly, lz = lengths[0], lengths[1], lengths[2]
    px, py, pz = periodic[0], periodic[1], periodic[2]
    u = 0.0
    nco = 0
    sov = 0.0
    for p in range(p0, p1):
        i = pi[p]
        j = pj[p]
        dx = minimum_image(x[j, 0] - x[i, 0], lx, px)
        dy = minimum_image(x[j, 1] - x[i, 1], ly, py)
        dz = minimum_image(x[j, 2] - x[i, 2], lz, pz)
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
def _forces2(x, r, lengths, periodic, pi, pj, p0, p1, f):
    """Forces of the pairs ``p0..p1 - 1`` added into ``f``; returns (energy, contacts, sum of overlaps)."""
    lx, ly = lengths[0], lengths[1]
    px, py = periodic[0], periodic[1]
    u = 0.0
    nco = 0
    sov = 0.0
    for p in range(p0, p1):
        i = pi[p]
        j = pj[p]
        dx = minimum_image(x[j, 0] - x[i, 0], lx, px)
        dy = minimum_image(x[j, 1] - x[i, 1], ly, py)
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
def forces(x, r, lengths, periodic, pi, pj, m, f):
    """Harmonic overlap forces of the first ``m`` listed pairs into ``f``; returns
    (energy, number of contacts, sum of overlaps). O(n + m).

    Two grains at the same point exert no force on each other (no direction).
    """
    n, d = x.shape
    for i in range(n):
        for k in range(d):
            f[i, k] = 0.0
    if d == 3:
        return _forces3(x, r, lengths, periodic, pi, pj, 0, m, f)
    return _forces2(x, r, lengths, periodic, pi, pj, 0, m, f)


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


def new_pair_arrays(n: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """Pair-list arrays sized for a dense pack (grown on demand by the caller)."""
    cap = max(64, (12 if d == 3 else 6) * n)
    return np.empty(cap, np.int64), np.empty(cap, np.int64)


@njit(cache=True)
def fire_mix(pw, vv, ff, dt, alpha, npos, dtmax):
    """FIRE's rule for one step (Bitzek et al. 2006), from the power ``pw = F.v``, ``vv = |v|^2`` and ``ff = |F|^2``.

    Returns ``(a1, c, dt, alpha, npos)``: the new velocity is ``a1 v + c F`` plus
    the step ``dt F / m`` (mixed towards the force while the power is positive,
    the time step growing after ``_N_MIN`` such steps; zeroed with the time step
    halved when it is not). O(1).
    """
    if pw > 0.0:
        a1 = 1.0 - alpha
        c = alpha * np.sqrt(vv / ff) if ff > 0.0 else 0.0
        npos += 1
        if npos > _N_MIN:
            dt = min(dt * _F_INC, dtmax)
            alpha *= _F_ALPHA
        return a1, c, dt, alpha, npos
    return 0.0, 0.0, dt * _F_DEC, ALPHA0, 0


@njit(cache=True)
def fire_minimize(x, v, state, r, inv_mass, lengths, periodic, origin, skin, max_steps, u_tol, f_tol, pi, pj):
    """Minimise the overlap energy of grains ``x`` (modified in place) with FIRE.

    Stops when the energy per grain falls below ``u_tol`` (RELAXED), when the
    root mean square of the net forces weighted by the inverse inertia,
    ``sqrt(sum_i |F_i|^2 inv_mass_i / n)`` (the plain rms force for unit
    inertia), falls below ``f_tol`` times the mean contact overlap while
    overlaps remain (JAMMED), or after ``max_steps`` (MAX_STEPS). The weight
    counts a large grain's force per contact: its inertia grows as its contacts.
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
    The box is in kernel form (``lengths, periodic, origin``); walls exert no
    force here, so a grain that leaves the box along a wall axis stops the
    call with status OUTSIDE (the generator's boxes are periodic).

    Returns
    -------
    status, steps, energy, n_contacts, mean_overlap, n_pairs_needed
        ``n_pairs_needed > len(pi)`` means the pair arrays were too small: the
        call stopped early with its state saved, and the caller continues it
        with larger arrays. With status OUTSIDE, ``n_pairs_needed`` is
        ``-1 - i`` for the grain ``i`` that left.
    """
    n, d = x.shape
    f = np.zeros((n, d))
    x0 = x.copy()
    m = build_pairs(x, r, skin, lengths, periodic, origin, pi, pj)
    if m < 0:
        return OUTSIDE, 0, 0.0, 0, 0.0, m
    if m > pi.shape[0]:
        return MAX_STEPS, 0, 0.0, 0, 0.0, m
    u, nco, sov = forces(x, r, lengths, periodic, pi, pj, m, f)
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
        fm = 0.0
        for i in range(n):
            w = inv_mass[i]
            for k in range(d):
                pw += f[i, k] * v[i, k]
                vv += v[i, k] * v[i, k]
                ff += f[i, k] * f[i, k]
                fm += f[i, k] * f[i, k] * w
        if nco > 0 and np.sqrt(fm / n) < f_tol * sov / nco:
            status = JAMMED
            break
        a1, c, dt, alpha, npos = fire_mix(pw, vv, ff, dt, alpha, npos, dtmax)
        # semi-implicit Euler step, tracking the largest displacement
        moved = 0.0
        for i in range(n):
            s = 0.0
            w = dt * inv_mass[i]
            for k in range(d):
                vk = a1 * v[i, k] + c * f[i, k] + w * f[i, k]
                v[i, k] = vk
                x[i, k] += dt * vk
                t = minimum_image(x[i, k] - x0[i, k], lengths[k], periodic[k])
                s += t * t
            if s > moved:
                moved = s
        if moved > half2:  # the rule of needs_rebuild, fused into the step
            wrap(x, lengths, periodic, origin)
            m = build_pairs(x, r, skin, lengths, periodic, origin, pi, pj)
            if m < 0 or m > pi.shape[0]:
                step += 1
                state[0] = dt
                state[1] = alpha
                state[2] = npos
                return (OUTSIDE if m < 0 else MAX_STEPS), step, u, nco, 0.0, m
            for i in range(n):
                for k in range(d):
                    x0[i, k] = x[i, k]
        u, nco, sov = forces(x, r, lengths, periodic, pi, pj, m, f)
        step += 1
    wrap(x, lengths, periodic, origin)
    state[0] = dt
    state[1] = alpha
    state[2] = npos
    mean_ov = sov / nco if nco > 0 else 0.0
    return status, step, u, nco, mean_ov, m


@njit(cache=True)
def contact_ratio_min(x, r, lengths, periodic, pi, pj, m):
    """Smallest ``|x_i - x_j| / (r_i + r_j)`` over the first ``m`` listed pairs (1e300 if none). O(m)."""
    n, d = x.shape
    best = 1e300
    for p in range(m):
        i = pi[p]
        j = pj[p]
        s = 0.0
        for k in range(d):
            t = minimum_image(x[j, k] - x[i, k], lengths[k], periodic[k])
            s += t * t
        q = np.sqrt(s) / (r[i] + r[j])
        if q < best:
            best = q
    return best
