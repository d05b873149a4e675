"""Reinitialisation to a signed distance: closest-point propagation in a narrow band.

:func:`band_rebuild` in three stages: :func:`band_seeds` (interface cells and
their closest points), :func:`_propagate` (both signs at once, one per core)
and the writes.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ...packing._kernels import minimum_image
from .stencil import _differs, _minmod, _nb


@njit(cache=True)
def _crossing(a: float, b: float, am: float, bp: float, has_am: bool, has_bp: bool) -> float:
    """Fraction t in [0, 1] where phi crosses zero between a (t=0) and b (t=1).

    Quadratic through a, b with the second difference limited by minmod of the
    second differences at both ends (Min & Gibou 2007); linear if unavailable.
    """
    lin = a / (a - b)
    if not (has_am and has_bp):
        return lin
    c2 = 0.5 * _minmod(am - 2.0 * a + b, a - 2.0 * b + bp)
    if abs(c2) < 1e-12 * (abs(a) + abs(b)) + 1e-300:
        return lin
    bb = b - a - c2
    disc = bb * bb - 4.0 * c2 * a
    if disc < 0.0:
        return lin
    sq = np.sqrt(disc)
    q = -0.5 * (bb + (sq if bb >= 0.0 else -sq))
    best = lin
    bestd = 10.0
    if q != 0.0:
        for r in (q / c2, a / q):
            if 0.0 <= r <= 1.0 and abs(r - lin) < bestd:
                best = r
                bestd = abs(r - lin)
    return best


@njit(cache=True, inline="always")
def _cgrad(pf, c, stride, p, n, per):
    """Central difference along one axis (one-sided at a non-periodic edge), cell units."""
    if n == 1:
        return 0.0
    im = _nb(p - 1, n, per)
    ip = _nb(p + 1, n, per)
    if im >= 0 and ip >= 0:
        return 0.5 * (pf[c + (ip - p) * stride] - pf[c + (im - p) * stride])
    if ip >= 0:
        return pf[c + (ip - p) * stride] - pf[c]
    return pf[c] - pf[c + (im - p) * stride]


@njit(cache=True, inline="always")
def _axis_cross(pf, c, stride, p, n, per, a, neg):
    """Nearest zero crossing of phi from cell c along one axis: (fraction, side)."""
    best = 2.0
    bs = 0
    if n == 1:
        return best, bs
    for s in (-1, 1):
        ii = _nb(p + s, n, per)
        if ii < 0:
            continue
        b = pf[c + (ii - p) * stride]
        if (b < 0.0) == neg:
            continue
        im = _nb(p - s, n, per)
        ip = _nb(p + 2 * s, n, per)
        am = pf[c + (im - p) * stride] if im >= 0 else 0.0
        bp = pf[c + (ip - p) * stride] if ip >= 0 else 0.0
        t = _crossing(a, b, am, bp, im >= 0, ip >= 0)
        if t < best:
            best = t
            bs = s
    return best, bs


@njit(cache=True, inline="always")
def _interface_point(pf, c, i, j, k, nx, ny, nz, per):
    """Closest interface point of cell c if the sign of phi changes next to it.

    Returns ``(hit, d, cp0, cp1, cp2, n0, n1, n2)``: ``d`` the distance (cells)
    to the plane through the sub-cell axis crossings (exact for planes), or to
    ``phi / |grad phi|`` where that is smaller; ``cp`` the closest point in
    cell coordinates and ``n`` the unit normal from the cell towards it.
    """
    a = pf[c]
    neg = a < 0.0
    t0, s0 = _axis_cross(pf, c, ny * nz, i, nx, per[0], a, neg)
    t1, s1 = _axis_cross(pf, c, nz, j, ny, per[1], a, neg)
    t2, s2 = _axis_cross(pf, c, 1, k, nz, per[2], a, neg)
    if s0 == 0 and s1 == 0 and s2 == 0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # plane through the axis crossings (exact for planes)
    if min(t0, t1, t2) < 1e-9:
        d = 0.0
        o0 = 0.0
        o1 = 0.0
        o2 = 0.0
    else:
        inv2 = 0.0
        if s0 != 0:
            inv2 += 1.0 / (t0 * t0)
        if s1 != 0:
            inv2 += 1.0 / (t1 * t1)
        if s2 != 0:
            inv2 += 1.0 / (t2 * t2)
        d = 1.0 / np.sqrt(inv2)
        o0 = s0 * d * d / t0 if s0 != 0 else 0.0
        o1 = s1 * d * d / t1 if s1 != 0 else 0.0
        o2 = s2 * d * d / t2 if s2 != 0 else 0.0
    # gradient estimate phi / |grad phi| (second order where phi is smooth)
    g0 = _cgrad(pf, c, ny * nz, i, nx, per[0])
    g1 = _cgrad(pf, c, nz, j, ny, per[1])
    g2 = _cgrad(pf, c, 1, k, nz, per[2])
    gg = np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
    if gg > 1e-12:
        dg = abs(a) / gg
        if dg < d:
            d = dg
            f = -a / (gg * gg)
            o0 = f * g0
            o1 = f * g1
            o2 = f * g2
    if d > 0.0:
        n0 = o0 / d
        n1 = o1 / d
        n2 = o2 / d
    elif gg > 1e-12:
        f = -1.0 / gg if a >= 0.0 else 1.0 / gg
        n0 = f * g0
        n1 = f * g1
        n2 = f * g2
    else:
        n0 = 0.0
        n1 = 0.0
        n2 = 0.0
    return True, d, i + o0, j + o1, k + o2, n0, n1, n2


@njit(cache=True, inline="always")
def _put_point(cp, m, c0, c1, c2, n0, n1, n2):
    """Row m of a closest-point table: the point (0:3) and the unit normal towards it (3:6)."""
    cp[m, 0] = c0
    cp[m, 1] = c1
    cp[m, 2] = c2
    cp[m, 3] = n0
    cp[m, 4] = n1
    cp[m, 5] = n2


@njit(cache=True, inline="always")
def _plane_distance(i, j, k, cp, s, d2, dims, per, slack):
    """Distance (cells) from cell (i, j, k) to the tangent plane at closest point ``s``.

    ``d2`` is the squared distance to the point itself; the value blends into
    the point distance when the point lies more than ``sqrt(slack)`` cells off
    the normal.
    """
    d = np.sqrt(d2)
    dp = 0.0
    pos = (i, j, k)
    for ax in range(3):
        dd = minimum_image(pos[ax] - cp[s, ax], float(dims[ax]), per[ax])
        dp += dd * cp[s, 3 + ax]
    dp = abs(dp)
    lat2 = d * d - dp * dp - slack
    return np.sqrt(dp * dp + lat2) if lat2 > 0.0 else dp


@njit(cache=True, parallel=True)
def _count_interface(pf, cells, nx, ny, nz, per, nchunk, counts):
    """Interface cells (a face neighbour of the other sign) among ``cells``, counted per chunk."""
    sx = ny * nz
    size = (cells.size + nchunk - 1) // nchunk
    for chh in prange(nchunk):
        ch = np.int64(chh)
        cnt = 0
        for qq in range(ch * size, min(cells.size, (ch + 1) * size)):
            c = cells[qq]
            i = c // sx
            j = (c // nz) % ny
            k = c % nz
            neg = pf[c] < 0.0
            if (_differs(pf, c, i, nx, sx, per[0], neg) or _differs(pf, c, j, ny, nz, per[1], neg)
                    or _differs(pf, c, k, nz, 1, per[2], neg)):
                cnt += 1
        counts[ch] = cnt


@njit(cache=True, parallel=True)
def _fill_interface(pf, cells, nx, ny, nz, per, nchunk, first, idxs, cp, dist):
    """Closest points of the interface cells among ``cells``, chunk by chunk from ``first``."""
    sx = ny * nz
    size = (cells.size + nchunk - 1) // nchunk
    for chh in prange(nchunk):
        ch = np.int64(chh)
        m = first[ch]
        for qq in range(ch * size, min(cells.size, (ch + 1) * size)):
            c = cells[qq]
            hit, d, c0, c1, c2, n0, n1, n2 = _interface_point(pf, c, c // sx, (c // nz) % ny, c % nz,
                                                              nx, ny, nz, per)
            if not hit:
                continue
            idxs[m] = c
            _put_point(cp, m, c0, c1, c2, n0, n1, n2)
            dist[m] = d * d  # squared during propagation
            m += 1


@njit(cache=True)
def _interface_cells(pf, cells, nx, ny, nz, per):
    """``(idxs, cp, dist)`` of the interface cells among ``cells`` (both cores, in ``cells`` order)."""
    nchunk = 64
    counts = np.zeros(nchunk, np.int64)
    _count_interface(pf, cells, nx, ny, nz, per, nchunk, counts)
    first = np.zeros(nchunk, np.int64)
    for ch in range(1, nchunk):
        first[ch] = first[ch - 1] + counts[ch - 1]
    m = first[-1] + counts[-1]
    idxs = np.empty(m, np.int64)
    cp = np.empty((m, 6))  # closest point (0:3) and unit normal towards it (3:6)
    dist = np.empty(m)
    _fill_interface(pf, cells, nx, ny, nz, per, nchunk, first, idxs, cp, dist)
    return idxs, cp, dist


@njit(cache=True)
def _neighbours(nz):
    """Offsets (di, dj, dk) of the 26 neighbours of a cell (the 8 in-plane ones when ``nz == 1``)."""
    nn = 8 if nz == 1 else 26
    off = np.empty((nn, 3), np.int64)
    t = 0
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                if (di == 0 and dj == 0 and dk == 0) or (nz == 1 and dk != 0):
                    continue
                off[t, 0] = di
                off[t, 1] = dj
                off[t, 2] = dk
                t += 1
    return off


@njit(cache=True, inline="always")
def _interior(i, j, k, nx, ny, nz):
    """Are all neighbours of (i, j, k) inside the grid (no wrap or face to handle)?"""
    return 0 < i < nx - 1 and 0 < j < ny - 1 and (nz == 1 or 0 < k < nz - 1)


@njit(cache=True, inline="always")
def _neighbour(i, j, k, off, t, nx, ny, nz, per, inside):
    """Flat index and coordinates of neighbour t of (i, j, k); index -1 outside a closed face."""
    if inside:
        ii = i + off[t, 0]
        jj = j + off[t, 1]
        kk = k + off[t, 2]
        return (ii * ny + jj) * nz + kk, ii, jj, kk
    ii = _nb(i + off[t, 0], nx, per[0])
    jj = _nb(j + off[t, 1], ny, per[1])
    kk = _nb(k + off[t, 2], nz, per[2])
    if ii < 0 or jj < 0 or kk < 0:
        return -1, ii, jj, kk
    return (ii * ny + jj) * nz + kk, ii, jj, kk


@njit(cache=True, nogil=True)
def _propagate(seeds, cps, dists, phi, negative, slot, best, per, width, rows, src, d2, cand):
    """Carry the seeds' closest points into the cells of one sign, layer by layer (26-neighbourhood).

    Each front cell offers its closest point to the unassigned neighbours of
    the sign chosen by ``negative`` (phi < 0, else phi >= 0), which keep the
    nearest offer and join the band if nearer than ``width`` cells. The first
    front is every seed (interface cell) of either sign; ``slot[seed]`` must
    hold its position and ``best[seed]`` -1. ``best`` (float, grid size)
    holds the nearest offer of each candidate, +inf before any (-1 once
    settled), and ``slot`` its source seed, then the cell's row (-1 for
    rejected cells). The two signs write disjoint cells, so they can run at
    once with the same result; a neighbour whose ``best`` reads -1 is skipped
    before its sign is looked at (settled cells of this sign take no offer, and
    a cell of the other sign, whose ``best`` the other side may be writing, is
    skipped whatever it reads), which saves the sign read for about two thirds
    of the neighbours. Fills rows ``0:count`` of ``rows`` (cells),
    ``src`` (their seed) and ``d2`` (squared distance); ``cand`` is scratch.
    Returns ``count``, or -1 if a buffer is too small (``slot`` and ``best``
    then restored on this sign's cells). ``best`` ends +inf on all but the seeds.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sx = ny * nz
    dims = (nx, ny, nz)
    nseed = seeds.size
    cap = rows.size
    if cap < nseed:
        return -1
    for q in range(nseed):
        rows[q] = seeds[q]
        src[q] = q
        d2[q] = dists[q]
    count = nseed
    w2 = width * width
    off = _neighbours(nz)
    nn = off.shape[0]
    step = np.empty(nn, np.int64)
    for t in range(nn):
        step[t] = off[t, 0] * sx + off[t, 1] * nz + off[t, 2]
    plain = not (per[0] or per[1] or per[2])
    nc = 0
    start = 0
    end = count
    overflow = False
    while start < end and not overflow:
        c_first = nc
        for q in range(start, end):
            if nc + nn > cand.size:
                overflow = True
                break
            c = rows[q]
            s = src[q]
            i = c // sx
            j = (c // nz) % ny
            k = c % nz
            inside = _interior(i, j, k, nx, ny, nz)
            if inside and plain:  # the common case, without branches on the neighbour's state
                p0 = cps[s, 0]
                p1 = cps[s, 1]
                p2 = cps[s, 2]
                for t in range(nn):
                    m = c + step[t]
                    bm = best[m]
                    if bm == -1.0:  # settled (a seed, or a cell of an earlier layer): no offer changes it
                        continue
                    if (pf[m] < 0.0) != negative:
                        continue
                    e0 = i + off[t, 0] - p0
                    e1 = j + off[t, 1] - p1
                    e2 = k + off[t, 2] - p2
                    dd = e0 * e0 + e1 * e1 + e2 * e2
                    cand[nc] = m
                    nc += bm == np.inf  # first offer: a new candidate
                    if dd < bm:
                        best[m] = dd
                        slot[m] = s
            else:
                for t in range(nn):
                    m, ii, jj, kk = _neighbour(i, j, k, off, t, nx, ny, nz, per, inside)
                    if m < 0:
                        continue
                    bm = best[m]
                    if bm == -1.0 or (pf[m] < 0.0) != negative:
                        continue
                    dd = _cpdist(ii, jj, kk, cps, s, dims, per)
                    cand[nc] = m
                    nc += bm == np.inf
                    if dd < bm:
                        best[m] = dd
                        slot[m] = s
        new_start = count
        for r in range(c_first, nc):
            m = cand[r]
            dd = best[m]
            best[m] = -1.0
            if dd < w2 and count < cap:
                rows[count] = m
                src[count] = slot[m]
                d2[count] = dd
                slot[m] = count
                count += 1
            else:
                overflow |= dd < w2
                slot[m] = -1
        start = new_start
        end = count
    for r in range(nc):
        best[cand[r]] = np.inf
        if overflow:
            slot[cand[r]] = -1
    return -1 if overflow else count


@njit(cache=True, parallel=True)
def _propagate_both(seeds, cps, dists, phi, slot, best, per, width, rows, src, d2, cand, counts):
    """:func:`_propagate` for both signs at once (row 0 of the buffers: phi < 0; row 1: phi >= 0)."""
    for side in prange(2):
        counts[side] = _propagate(seeds, cps, dists, phi, side == 0, slot, best, per, width, rows[side],
                                  src[side], d2[side], cand[side])


@njit(cache=True, parallel=True)
def _write_band(pf, of, ff, use_floor, rows, src, cp, d2, nseed, start, count, keep_interface, width, h,
                nx, ny, nz, per):
    """Values of band rows ``start:count``: the tangent-plane distance (the point's own below row ``nseed``)."""
    sx = ny * nz
    dims = (nx, ny, nz)
    for qq in prange(start, count):
        q = np.int64(qq)
        c = rows[q]
        if q < nseed and keep_interface:
            v = pf[c]
        else:
            if q < nseed:
                d = np.sqrt(d2[q])
            else:
                d = _plane_distance(c // sx, (c // nz) % ny, c % nz, cp, src[q], d2[q], dims, per, 1.0)
            d = min(d, width) * h
            v = -d if pf[c] < 0.0 else d
        if use_floor and ff[c] > v:
            v = ff[c]
        of[c] = v


@njit(cache=True, parallel=True)
def _write_outside(pf, of, ff, use_floor, cells, slot, width, h):
    """``+-width`` (or the floor) on the scanned cells that left the band."""
    for qq in prange(cells.size):
        c = cells[qq]
        if slot[c] < 0:
            v = -width * h if pf[c] < 0.0 else width * h
            if use_floor and ff[c] > v:
                v = ff[c]
            of[c] = v


@njit(cache=True)
def band_seeds(phi, px, py, pz, scan, slot, best):
    """The interface cells of ``phi`` among ``scan`` (the whole grid if empty), with their closest points.

    A cell is an interface cell if a face neighbour has the other sign; it
    gets a closest point and normal on the interface (sub-cell axis
    crossings, or ``phi / |grad phi|`` where smaller). Marks them for
    :func:`_propagate`: ``slot`` = position, ``best`` = -1. Returns
    ``(idxs, cp, dist)`` with ``dist`` the squared distance in cells.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    per = (px and nx > 1, py and ny > 1, pz and nz > 1)
    cells = np.arange(pf.size) if scan.size == 0 else scan
    idxs, cp, dist = _interface_cells(pf, cells, nx, ny, nz, per)
    for q in range(idxs.size):
        slot[idxs[q]] = q
        best[idxs[q]] = -1.0
    return idxs, cp, dist


@njit(cache=True)
def band_rebuild(phi, h, width, px, py, pz, keep_interface, out, slot, best, scan, floor, use_floor,
                 rows, src, d2, cand):
    """Rebuild the signed-distance band of ``phi`` into ``out``; returns ``(band cells, ok)``.

    :func:`band_seeds` finds the interface cells and their closest points,
    :func:`_propagate` carries them into both signs at once, and each band
    cell gets its distance to the tangent plane at its closest point
    (blending into the point distance more than a cell off the normal);
    interface cells keep their value with ``keep_interface``; the scanned
    cells that left the band get ``+-width``. With a non-empty ``scan`` only
    those cells and the new band are written, so ``out`` may be ``phi``
    itself (in place) provided every cell outside ``scan`` already holds
    ``+-width``. ``floor``: with ``use_floor`` the written values are
    ``max(value, floor)``. ``rows``, ``src``, ``d2`` and ``cand`` are
    ``(2, capacity)`` scratch buffers, one row per sign; if they are too
    small nothing is written and ``ok`` is False. Leaves ``slot`` all -1 and
    ``best`` all +inf.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    of = out.ravel()
    ff = floor.ravel()
    per = (px and nx > 1, py and ny > 1, pz and nz > 1)
    seeds, cp, dist = band_seeds(phi, px, py, pz, scan, slot, best)
    nseed = seeds.size
    counts = np.zeros(2, np.int64)
    _propagate_both(seeds, cp, dist, phi, slot, best, per, width, rows, src, d2, cand, counts)
    for q in range(nseed):
        best[seeds[q]] = np.inf
    if counts[0] < 0 or counts[1] < 0:
        for side in range(2):
            for q in range(nseed, max(counts[side], 0)):
                slot[rows[side, q]] = -1
        for q in range(nseed):
            slot[seeds[q]] = -1
        return np.zeros(0, np.int64), False
    # slot >= 0 marks the band cells for _write_outside (which writes no band cell)
    cells = np.arange(pf.size) if scan.size == 0 else scan
    _write_outside(pf, of, ff, use_floor, cells, slot, width, h)
    n0, n1 = counts[0], counts[1]
    _write_band(pf, of, ff, use_floor, rows[0], src[0], cp, d2[0], nseed, 0, n0, keep_interface, width, h,
                nx, ny, nz, per)
    _write_band(pf, of, ff, use_floor, rows[1], src[1], cp, d2[1], nseed, nseed, n1, keep_interface, width, h,
                nx, ny, nz, per)
    band = np.empty(n0 + n1 - nseed, np.int64)
    band[:n0] = rows[0, :n0]
    band[n0:] = rows[1, nseed:n1]
    for q in range(band.size):
        slot[band[q]] = -1
    return band, True


@njit(cache=True, inline="always")
def _cpdist(i, j, k, cp, s, dims, per):
    """Squared distance from cell (i, j, k) to closest point ``s`` (minimum image on periodic axes)."""
    d2 = 0.0
    pos = (i, j, k)
    for ax in range(3):
        dd = minimum_image(pos[ax] - cp[s, ax], float(dims[ax]), per[ax])
        d2 += dd * dd
    return d2
