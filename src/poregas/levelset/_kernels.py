"""Numba kernels of the level-set PQS engine (private: call the wrappers).

Every array is 3-D, C-ordered, shape ``(nx, ny, nz)``; a 2-D problem is stored
with ``nz == 1`` (derivatives along a size-1 axis vanish). Lengths inside the
kernels are in cell units unless a ``dx`` argument says otherwise.

Sign convention (see ``pqs.py``): ``phi < 0`` in the non-wetting phase,
``psi > 0`` in grains; the constraint is ``phi = max(phi, psi)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_BIG = 1.0e30


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _nb(i: int, n: int, per: bool) -> int:
    """Neighbour index along one axis; -1 outside a non-periodic edge."""
    if i < 0:
        return i + n if per else -1
    if i >= n:
        return i - n if per else -1
    return i


@njit(cache=True, inline="always")
def _minmod(a: float, b: float) -> float:
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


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


# ---------------------------------------------------------------------------
# reinitialisation: closest-point propagation in a narrow band
# ---------------------------------------------------------------------------
@njit(cache=True)
def reinit_band(phi, h, width, px, py, pz, keep_interface, out, slot, scan, floor, use_floor, correct):
    """Signed distance to the zero level set of ``phi`` within ``width`` cells.

    Cells next to a sign change get a closest point and normal on the
    interface (sub-cell axis crossings, or ``phi / |grad phi|`` where smaller);
    closest points are carried outward layer by layer through the
    26-neighbourhood, each cell keeping the nearest of its neighbours' points,
    then (``correct``) one correcting sweep. A cell's value is its distance to the tangent
    plane at its closest point (blending into the point distance more than a
    cell off the normal). Cells outside the band get ``+-width``.

    ``scan``: cells that may hold the interface (the previous band); empty
    means the whole grid. With a non-empty ``scan`` only those cells and the
    new band are written, so ``out`` may be ``phi`` itself (in place) provided
    every cell outside ``scan`` already holds ``+-width``. ``slot`` (int32,
    size N) must be all -1 and is left so. ``floor``: with ``use_floor`` the
    written values are ``max(value, floor)``.

    Values of ``phi`` and ``floor`` are lengths, ``h`` is the cell size and
    ``width`` is in cells (the construction itself is scale-free).

    Returns the flat indices of the band cells.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    of = out.ravel()
    ff = floor.ravel()
    n = pf.size
    per = (px and nx > 1, py and ny > 1, pz and nz > 1)
    dims = (nx, ny, nz)
    full = scan.size == 0
    nscan = n if full else scan.size
    cap = 4096
    idxs = np.empty(cap, np.int64)
    cp = np.empty((cap, 6))  # closest point (0:3) and unit normal towards it (3:6)
    dist = np.empty(cap)
    iface = np.empty(cap, np.bool_)
    count = 0
    # ---- pass 1: interface cells ------------------------------------------
    sx = ny * nz
    for qq in range(nscan):
        c = qq if full else scan[qq]
        a = pf[c]
        neg = a < 0.0
        i = c // sx
        j = (c // nz) % ny
        k = c % nz
        t0, s0 = _axis_cross(pf, c, sx, i, nx, per[0], a, neg)
        t1, s1 = _axis_cross(pf, c, nz, j, ny, per[1], a, neg)
        t2, s2 = _axis_cross(pf, c, 1, k, nz, per[2], a, neg)
        if s0 == 0 and s1 == 0 and s2 == 0:
            continue
        if count == cap:
            cap *= 2
            idxs, cp, dist, iface = _grow(idxs, cp, dist, iface, cap)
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
        g0 = _cgrad(pf, c, sx, i, nx, per[0])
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
        idxs[count] = c
        iface[count] = True
        cp[count, 0] = i + o0
        cp[count, 1] = j + o1
        cp[count, 2] = k + o2
        if d > 0.0:
            cp[count, 3] = o0 / d
            cp[count, 4] = o1 / d
            cp[count, 5] = o2 / d
        elif gg > 1e-12:
            f = -1.0 / gg if a >= 0.0 else 1.0 / gg
            cp[count, 3] = f * g0
            cp[count, 4] = f * g1
            cp[count, 5] = f * g2
        else:
            cp[count, 3] = 0.0
            cp[count, 4] = 0.0
            cp[count, 5] = 0.0
        dist[count] = d * d  # squared during propagation
        slot[c] = count
        count += 1
    # ---- pass 2: layers outward through the 26-neighbourhood ----------------
    # each front cell offers its closest point to its unassigned neighbours, which
    # keep the nearest offer (slot = -10 - candidate) and join the band if < width
    w2 = width * width
    start = 0
    end = count
    ccap = 4096
    cand = np.empty(ccap, np.int64)
    cbest = np.empty(ccap)
    csrc = np.empty(ccap, np.int64)
    nc = 0
    while start < end:
        c_first = nc
        for q in range(start, end):
            c = idxs[q]
            i = c // sx
            j = (c // nz) % ny
            k = c % nz
            for di in (-1, 0, 1):
                ii = _nb(i + di, nx, per[0])
                if ii < 0:
                    continue
                for dj in (-1, 0, 1):
                    jj = _nb(j + dj, ny, per[1])
                    if jj < 0:
                        continue
                    for dk in (-1, 0, 1):
                        kk = _nb(k + dk, nz, per[2])
                        if kk < 0:
                            continue
                        m = (ii * ny + jj) * nz + kk
                        sm = slot[m]
                        if sm >= 0 or sm == -3:
                            continue
                        dd = _cpdist(ii, jj, kk, cp, q, dims, per)
                        if sm == -1:
                            if nc == ccap:
                                ccap *= 2
                                cand, cbest, csrc = _grow3(cand, cbest, csrc, nc, ccap)
                            cand[nc] = m
                            cbest[nc] = dd
                            csrc[nc] = q
                            slot[m] = -10 - nc
                            nc += 1
                        else:
                            r = -10 - sm
                            if dd < cbest[r]:
                                cbest[r] = dd
                                csrc[r] = q
        new_start = count
        for r in range(c_first, nc):
            m = cand[r]
            if cbest[r] < w2:
                if count == cap:
                    cap *= 2
                    idxs, cp, dist, iface = _grow(idxs, cp, dist, iface, cap)
                bq = csrc[r]
                idxs[count] = m
                iface[count] = False
                for col in range(6):
                    cp[count, col] = cp[bq, col]
                dist[count] = cbest[r]
                slot[m] = count
                count += 1
            else:
                slot[m] = -3
        start = new_start
        end = count
    # ---- pass 3: one correcting sweep --------------------------------------
    for q in range(count if correct else 0):
        if iface[q]:
            continue
        c = idxs[q]
        i = c // sx
        j = (c // nz) % ny
        k = c % nz
        for di in (-1, 0, 1):
            ii = _nb(i + di, nx, per[0])
            if ii < 0:
                continue
            for dj in (-1, 0, 1):
                jj = _nb(j + dj, ny, per[1])
                if jj < 0:
                    continue
                for dk in (-1, 0, 1):
                    kk = _nb(k + dk, nz, per[2])
                    if kk < 0:
                        continue
                    s = slot[(ii * ny + jj) * nz + kk]
                    if s < 0 or s == q:
                        continue
                    dd = _cpdist(i, j, k, cp, s, dims, per)
                    if dd < dist[q]:
                        dist[q] = dd
                        for col in range(6):
                            cp[q, col] = cp[s, col]
    # ---- write: cells leaving the band, then the band ------------------------
    for qq in range(nscan):
        c = qq if full else scan[qq]
        if slot[c] < 0:
            v = -width * h if pf[c] < 0.0 else width * h
            if use_floor and ff[c] > v:
                v = ff[c]
            of[c] = v
    for q in range(count):
        c = idxs[q]
        if iface[q] and keep_interface:
            v = pf[c]
        else:
            d = np.sqrt(dist[q])
            if not iface[q]:
                # distance to the tangent plane at the closest point, blending into
                # the point distance for points more than one cell off the normal
                i = c // sx
                j = (c // nz) % ny
                k = c % nz
                dp = 0.0
                pos = (i, j, k)
                for ax in range(3):
                    dd = pos[ax] - cp[q, ax]
                    if per[ax]:
                        dd -= dims[ax] * np.floor(dd / dims[ax] + 0.5)
                    dp += dd * cp[q, 3 + ax]
                dp = abs(dp)
                lat2 = d * d - dp * dp - 1.0
                d = np.sqrt(dp * dp + lat2) if lat2 > 0.0 else dp
            d = min(d, width) * h
            v = -d if pf[c] < 0.0 else d
        if use_floor and ff[c] > v:
            v = ff[c]
        of[c] = v
    # ---- leave the scratch clean ---------------------------------------------
    for q in range(count):
        slot[idxs[q]] = -1
    for r in range(nc):
        slot[cand[r]] = -1
    return idxs[:count].copy()


@njit(cache=True, inline="always")
def _cpdist(i, j, k, cp, s, dims, per):
    """Squared distance from cell (i, j, k) to closest point ``s`` (minimum image on periodic axes)."""
    d2 = 0.0
    pos = (i, j, k)
    for ax in range(3):
        dd = pos[ax] - cp[s, ax]
        if per[ax]:
            L = dims[ax]
            dd -= L * np.floor(dd / L + 0.5)
        d2 += dd * dd
    return d2


@njit(cache=True)
def _grow3(cand, cbest, csrc, n, cap):
    a = np.empty(cap, np.int64)
    b = np.empty(cap)
    c = np.empty(cap, np.int64)
    a[:n] = cand[:n]
    b[:n] = cbest[:n]
    c[:n] = csrc[:n]
    return a, b, c


@njit(cache=True)
def _grow(idxs, cp, dist, iface, cap):
    n = idxs.size
    i2 = np.empty(cap, np.int64)
    c2 = np.empty((cap, cp.shape[1]))
    d2 = np.empty(cap)
    f2 = np.empty(cap, np.bool_)
    i2[:n] = idxs
    c2[:n] = cp
    d2[:n] = dist
    f2[:n] = iface
    return i2, c2, d2, f2


# ---------------------------------------------------------------------------
# Eq. 2 in the band: phi_t + (a - b kappa) |grad phi| = 0
# ---------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _val(pf, i, j, k, ny, nz):
    return pf[(i * ny + j) * nz + k]


@njit(cache=True, inline="always")
def _clamp(i, n):
    if i < 0:
        return 0
    if i >= n:
        return n - 1
    return i


@njit(cache=True, inline="always")
def _axis_terms(pf, c, stride, p, n, a, inv):
    """Godunov/ENO2 squared-gradient part, central first and second derivative along one axis."""
    if n == 1:
        return 0.0, 0.0, 0.0
    vm2 = pf[c + (_clamp(p - 2, n) - p) * stride]
    vm1 = pf[c + (_clamp(p - 1, n) - p) * stride]
    v0 = pf[c]
    vp1 = pf[c + (_clamp(p + 1, n) - p) * stride]
    vp2 = pf[c + (_clamp(p + 2, n) - p) * stride]
    dm2 = v0 - 2.0 * vm1 + vm2
    d0 = vp1 - 2.0 * v0 + vm1
    dp2 = vp2 - 2.0 * vp1 + v0
    dminus = (v0 - vm1 + 0.5 * _minmod(dm2, d0)) * inv
    dplus = (vp1 - v0 - 0.5 * _minmod(d0, dp2)) * inv
    if a >= 0.0:
        lo = max(dminus, 0.0)
        hi = min(dplus, 0.0)
    else:
        lo = min(dminus, 0.0)
        hi = max(dplus, 0.0)
    return max(lo * lo, hi * hi), 0.5 * (vp1 - vm1) * inv, d0 * inv * inv


@njit(cache=True, fastmath=True)
def evolve(phi, psi, band, a, b, dx, dt, n_iter, kcap, work):
    """``n_iter`` explicit Euler steps of Eq. 2 on the cells ``band``.

    Godunov upwinding of ``a |grad phi|`` with ENO2 one-sided differences,
    central differences for ``b kappa |grad phi|`` (kappa capped at ``kcap``),
    mirror (zero-gradient) ghost cells at the box faces, then the grain
    constraint ``phi = max(phi, psi)``. ``work`` has ``band.size`` entries.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sf = psi.ravel()
    nb = band.size
    inv = 1.0 / dx
    inv2 = inv * inv
    for _ in range(n_iter):
        for q in range(nb):
            c = band[q]
            i = c // (ny * nz)
            j = (c // nz) % ny
            k = c % nz
            p0 = pf[c]
            g0, px, xx = _axis_terms(pf, c, ny * nz, i, nx, a, inv)
            g1, py, yy = _axis_terms(pf, c, nz, j, ny, a, inv)
            g2_, pz, zz = _axis_terms(pf, c, 1, k, nz, a, inv)
            g2 = g0 + g1 + g2_
            # mixed derivatives
            dxy = 0.0
            dxz = 0.0
            dyz = 0.0
            ip = _clamp(i + 1, nx)
            im = _clamp(i - 1, nx)
            jp = _clamp(j + 1, ny)
            jm = _clamp(j - 1, ny)
            kp = _clamp(k + 1, nz)
            km = _clamp(k - 1, nz)
            if nx > 1 and ny > 1:
                dxy = 0.25 * inv2 * (_val(pf, ip, jp, k, ny, nz) - _val(pf, ip, jm, k, ny, nz)
                                     - _val(pf, im, jp, k, ny, nz) + _val(pf, im, jm, k, ny, nz))
            if nx > 1 and nz > 1:
                dxz = 0.25 * inv2 * (_val(pf, ip, j, kp, ny, nz) - _val(pf, ip, j, km, ny, nz)
                                     - _val(pf, im, j, kp, ny, nz) + _val(pf, im, j, km, ny, nz))
            if ny > 1 and nz > 1:
                dyz = 0.25 * inv2 * (_val(pf, i, jp, kp, ny, nz) - _val(pf, i, jp, km, ny, nz)
                                     - _val(pf, i, jm, kp, ny, nz) + _val(pf, i, jm, km, ny, nz))
            gc2 = px * px + py * py + pz * pz
            curv_term = 0.0
            if gc2 > 1e-12:
                num = (xx * (py * py + pz * pz) + yy * (px * px + pz * pz)
                       + zz * (px * px + py * py)
                       - 2.0 * (px * py * dxy + px * pz * dxz + py * pz * dyz))
                gc = np.sqrt(gc2)
                kap = num / (gc2 * gc)
                if kap > kcap:
                    kap = kcap
                elif kap < -kcap:
                    kap = -kcap
                curv_term = b * kap * gc
            work[q] = p0 - dt * (a * np.sqrt(g2) - curv_term)
        for q in range(nb):
            c = band[q]
            v = work[q]
            s = sf[c]
            pf[c] = v if v > s else s


@njit(cache=True)
def build_band(phi, psi, band_all, active, limit, grain_depth):
    """Cells of ``band_all`` with ``|phi| < limit``, ``psi < grain_depth`` and the ``active`` flag."""
    pf = phi.ravel()
    sf = psi.ravel()
    af = active.ravel()
    out = np.empty(band_all.size, np.int64)
    m = 0
    for q in range(band_all.size):
        c = band_all[q]
        if af[c] and abs(pf[c]) < limit and sf[c] < grain_depth:
            out[m] = c
            m += 1
    return np.sort(out[:m])


# ---------------------------------------------------------------------------
# exact signed distance to a union of spheres / disks
# ---------------------------------------------------------------------------
@njit(cache=True)
def spheres_sdf(out, origin, dx, centers, radii, reach):
    """Signed distance (positive inside) to a union of balls on a cell-centred grid.

    ``out`` must be pre-filled with ``-inf``; each ball updates the cells of its
    bounding box grown by ``reach``, so every value ``>= -reach`` is exact. Centres already
    include periodic image shifts; ``centers`` is (m, 3) with z = 0 in 2-D.
    """
    nx, ny, nz = out.shape
    for g in range(radii.size):
        r = radii[g]
        c0, c1, c2 = centers[g, 0], centers[g, 1], centers[g, 2]
        lo = np.empty(3, np.int64)
        hi = np.empty(3, np.int64)
        cc = (c0, c1, c2)
        dims = (nx, ny, nz)
        skip = False
        for ax in range(3):
            if dims[ax] == 1:
                lo[ax] = 0
                hi[ax] = 0
                continue
            lo[ax] = max(0, int(np.floor((cc[ax] - r - reach - origin[ax]) / dx - 0.5)))
            hi[ax] = min(dims[ax] - 1, int(np.ceil((cc[ax] + r + reach - origin[ax]) / dx - 0.5)))
            if hi[ax] < lo[ax]:
                skip = True
        if skip:
            continue
        for i in range(lo[0], hi[0] + 1):
            x = origin[0] + (i + 0.5) * dx - c0
            for j in range(lo[1], hi[1] + 1):
                y = origin[1] + (j + 0.5) * dx - c1
                for k in range(lo[2], hi[2] + 1):
                    z = (origin[2] + (k + 0.5) * dx - c2) if nz > 1 else 0.0
                    v = r - np.sqrt(x * x + y * y + z * z)
                    if v > out[i, j, k]:
                        out[i, j, k] = v


@njit(cache=True)
def spheres_sdf_brute(out, cells, origin, dx, centers, radii):
    """Exact signed distance at the listed flat cells by a scan over every ball."""
    nx, ny, nz = out.shape
    of = out.ravel()
    for q in range(cells.size):
        c = cells[q]
        i = c // (ny * nz)
        j = (c // nz) % ny
        k = c % nz
        x = origin[0] + (i + 0.5) * dx
        y = origin[1] + (j + 0.5) * dx
        z = (origin[2] + (k + 0.5) * dx) if nz > 1 else 0.0
        best = -_BIG
        for g in range(radii.size):
            dx0 = x - centers[g, 0]
            dy0 = y - centers[g, 1]
            dz0 = z - centers[g, 2]
            v = radii[g] - np.sqrt(dx0 * dx0 + dy0 * dy0 + dz0 * dz0)
            if v > best:
                best = v
        of[c] = best


@njit(cache=True)
def interface_shift(phi, ref, psi, band, grain_gap):
    """Largest motion (in cells) of the zero level set of ``phi`` since ``ref``.

    For every band cell and each axis neighbour across which ``phi`` changes
    sign, the sub-cell crossing fraction is compared with that of ``ref``; a
    pair whose sign pattern differs in ``ref`` counts as one cell of motion.
    Pairs with a cell within ``grain_gap`` of a grain (``psi > -grain_gap``)
    are skipped: the contact line is held by the grain constraint.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    rf = ref.ravel()
    sf = psi.ravel()
    nb = band.size
    part = np.zeros(nb)
    for q in range(nb):
        c = band[q]
        if sf[c] > -grain_gap:
            continue
        a = pf[c]
        i = c // (ny * nz)
        j = (c // nz) % ny
        k = c % nz
        best = 0.0
        for ax in range(3):
            if ax == 0:
                if i + 1 >= nx:
                    continue
                m = c + ny * nz
            elif ax == 1:
                if j + 1 >= ny:
                    continue
                m = c + nz
            else:
                if k + 1 >= nz:
                    continue
                m = c + 1
            b = pf[m]
            ra = rf[c]
            rb = rf[m]
            if (a < 0.0) == (b < 0.0):
                if (ra < 0.0) != (rb < 0.0):
                    best = max(best, 1.0)
                continue
            if sf[m] > -grain_gap:
                continue
            if (ra < 0.0) == (rb < 0.0) or (ra < 0.0) != (a < 0.0):
                best = max(best, 1.0)
                continue
            t = a / (a - b)
            tr = ra / (ra - rb)
            best = max(best, abs(t - tr))
        part[q] = best
    return part.max() if nb > 0 else 0.0
