"""Numba kernels of the fluid network: domain and throat geometry, the backward-Euler matrix, throat fluxes
(called by dem.fluid_network); its solves are in dem._kernels_solve, the fluid forces in dem._kernels_forces.

Every kernel is serial and sums in index order, so its bytes do not depend on the thread count.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Cephes' atan: rational approximation on |x| <= 0.66 after the reduction by pi/4 or pi/2 (1 ulp of libm's)
_ATAN_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
           -1.228866684490136173410e2, -6.485021904942025371773e1)
_ATAN_Q = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
           4.853903996359136964868e2, 1.945506571482613964425e2)
_ATAN_MOREBITS = 6.123233995736765886130e-17
_TAN_3PI_8 = 2.41421356237309504880


@numba.njit(inline="always")
def _atan2_upper(num, den):
    """``atan2(num, den)`` for ``num >= 0`` (in [0, pi]) by Cephes' atan (its reduction and rational
    approximation as selects): within one ulp of libm's over 10^-9 < |num / den| < 10^9, half its
    time in :func:`domain_geometry` (a tenth in a loop of its own)."""
    t = num / abs(den) if den != 0.0 else math.inf
    big = t > _TAN_3PI_8
    mid = t > 0.66
    x = -1.0 / t if big else ((t - 1.0) / (t + 1.0) if mid else t)
    y = math.pi / 2 + _ATAN_MOREBITS if big else (math.pi / 4 + 0.5 * _ATAN_MOREBITS if mid else 0.0)
    z = x * x
    p = (((_ATAN_P[0] * z + _ATAN_P[1]) * z + _ATAN_P[2]) * z + _ATAN_P[3]) * z + _ATAN_P[4]
    q = ((((z + _ATAN_Q[0]) * z + _ATAN_Q[1]) * z + _ATAN_Q[2]) * z + _ATAN_Q[3]) * z + _ATAN_Q[4]
    a = y + (x + x * (z * p / q))
    return a if den >= 0.0 else math.pi - a


@numba.njit(inline="always")
def _solid_denominator(la, lb, lc, sa, sb, sc, sab, sac, sbc):
    """Van Oosterom and Strackee's ``tan(Omega / 2) = |det| / D`` at a tetrahedron's vertex:
    ``D = l_a l_b l_c + (a.b) l_c + (a.c) l_b + (b.c) l_a`` from its three edges' lengths l, squared lengths s
    and the squared lengths of the opposite edges (``a.b = (s_a + s_b - s_ab) / 2``)."""
    ab = 0.5 * (sa + sb - sab)
    ac = 0.5 * (sa + sc - sac)
    bc = 0.5 * (sb + sc - sbc)
    return la * lb * lc + ab * lc + ac * lb + bc * la


@numba.njit(inline="always")
def _tetra_denominators(p, den):
    """``det`` of a tetrahedron's edges from vertex 0 (six times its signed volume), and into ``den`` (4,) the
    solid angles' denominators at its vertices (:func:`_solid_denominator`; ``p`` (4, 3)): the six edge lengths
    once."""
    ux, uy, uz = p[1, 0] - p[0, 0], p[1, 1] - p[0, 1], p[1, 2] - p[0, 2]
    vx, vy, vz = p[2, 0] - p[0, 0], p[2, 1] - p[0, 1], p[2, 2] - p[0, 2]
    wx, wy, wz = p[3, 0] - p[0, 0], p[3, 1] - p[0, 1], p[3, 2] - p[0, 2]
    det = ux * (vy * wz - vz * wy) + uy * (vz * wx - vx * wz) + uz * (vx * wy - vy * wx)
    s01 = ux * ux + uy * uy + uz * uz
    s02 = vx * vx + vy * vy + vz * vz
    s03 = wx * wx + wy * wy + wz * wz
    s12 = (vx - ux) ** 2 + (vy - uy) ** 2 + (vz - uz) ** 2
    s13 = (wx - ux) ** 2 + (wy - uy) ** 2 + (wz - uz) ** 2
    s23 = (wx - vx) ** 2 + (wy - vy) ** 2 + (wz - vz) ** 2
    l01, l02, l03 = math.sqrt(s01), math.sqrt(s02), math.sqrt(s03)
    l12, l13, l23 = math.sqrt(s12), math.sqrt(s13), math.sqrt(s23)
    den[0] = _solid_denominator(l01, l02, l03, s01, s02, s03, s12, s13, s23)
    den[1] = _solid_denominator(l12, l13, l01, s12, s13, s01, s23, s02, s03)
    den[2] = _solid_denominator(l23, l02, l12, s23, s02, s12, s03, s13, s01)
    den[3] = _solid_denominator(l03, l13, l23, s03, s13, s23, s01, s02, s12)
    return det


@numba.njit(cache=True)
def domain_geometry(x, lengths, wrap, grains, shifts, radii):
    """Vertex positions (T, k, d), signed volume (T,), pore volume (T,) and centroid (T, d) of every domain.

    ``pos[t, i] = x[g] + (shifts[t, i] + wrap[g]) * lengths`` with ``g = grains[t, i]``
    (as ``FluidMesh.positions``); the pore volume is the simplex minus the grain
    sectors: 2D ``A - sum theta_i r_i^2 / 2`` (theta the triangle's angle at i), 3D
    ``V - sum Omega_i r_i^3 / 3`` (Omega the solid angle at i, Van Oosterom and
    Strackee: :func:`_tetra_denominators`, then all the angles in one loop of
    :func:`_atan2_upper`) as :mod:`poregas.network.geometry`. O(T): 0.5 ms of CPU
    for 6,100 tetrahedra.
    """
    nt, k = grains.shape
    d = x.shape[1]
    pos = np.empty((nt, k, d))
    signed = np.empty(nt)
    pore = np.empty(nt)
    cen = np.empty((nt, d))
    for t in range(nt):
        for i in range(k):
            g = grains[t, i]
            for c in range(d):
                pos[t, i, c] = x[g, c] + (shifts[t, i, c] + wrap[g, c]) * lengths[c]
        for c in range(d):
            s = 0.0
            for i in range(k):
                s += pos[t, i, c]
            cen[t, c] = s / k
    if d == 2:
        for t in range(nt):
            ax = pos[t, 1, 0] - pos[t, 0, 0]
            ay = pos[t, 1, 1] - pos[t, 0, 1]
            bx = pos[t, 2, 0] - pos[t, 0, 0]
            by = pos[t, 2, 1] - pos[t, 0, 1]
            area = 0.5 * (ax * by - ay * bx)
            signed[t] = area
            sectors = 0.0
            for i in range(3):
                p = (i + 1) % 3
                q = (i + 2) % 3
                ux = pos[t, p, 0] - pos[t, i, 0]
                uy = pos[t, p, 1] - pos[t, i, 1]
                vx = pos[t, q, 0] - pos[t, i, 0]
                vy = pos[t, q, 1] - pos[t, i, 1]
                cosang = (ux * vx + uy * vy) / (math.sqrt(ux * ux + uy * uy) * math.sqrt(vx * vx + vy * vy))
                cosang = min(1.0, max(-1.0, cosang))
                sectors += 0.5 * math.acos(cosang) * radii[t, i] ** 2
            pore[t] = abs(area) - sectors
        return pos, signed, pore, cen
    num = np.empty((nt, 4))
    den = np.empty((nt, 4))
    for t in range(nt):
        det = _tetra_denominators(pos[t], den[t])
        signed[t] = det / 6.0
        for i in range(4):
            num[t, i] = abs(det)
    nf = num.ravel()
    df = den.ravel()
    omega = np.empty(4 * nt)
    for j in range(4 * nt):  # elementwise: vectorised
        omega[j] = 2.0 * _atan2_upper(nf[j], df[j])
    for t in range(nt):
        sectors = omega[4 * t] * radii[t, 0] ** 3
        sectors += omega[4 * t + 1] * radii[t, 1] ** 3
        sectors += omega[4 * t + 2] * radii[t, 2] ** 3
        sectors += omega[4 * t + 3] * radii[t, 3] ** 3
        pore[t] = num[t, 0] / 6.0 - sectors / 3.0
    return pos, signed, pore, cen


@numba.njit(cache=True)
def throat_geometry(pos, cen, radii, conns, tshift, lengths, local, face_vertices):
    """Centroid distance L (M,), face vertex positions (M, d, d) and radii (M, d) of every throat.

    The face is the one of ``conns[m, 0]`` opposite its local vertex ``local[m]``. O(M).
    """
    m = conns.shape[0]
    d = pos.shape[2]
    length = np.empty(m)
    fpos = np.empty((m, d, d))
    frad = np.empty((m, d))
    for e in range(m):
        a = conns[e, 0]
        b = conns[e, 1]
        s = 0.0
        for c in range(d):
            u = cen[b, c] + tshift[e, c] * lengths[c] - cen[a, c]
            s += u * u
        length[e] = math.sqrt(s)
        j = local[e]
        for v in range(d):
            i = face_vertices[j, v]
            frad[e, v] = radii[a, i]
            for c in range(d):
                fpos[e, v, c] = pos[a, i, c]
    return length, fpos, frad


@numba.njit(cache=True)
def disk_gaps(fpos, frad):
    """Surface gap ``|X1 - X0| - r0 - r1`` of each 2D throat's two disks (M,)."""
    m = fpos.shape[0]
    out = np.empty(m)
    for e in range(m):
        dx = fpos[e, 1, 0] - fpos[e, 0, 0]
        dy = fpos[e, 1, 1] - fpos[e, 0, 1]
        out[e] = math.sqrt(dx * dx + dy * dy) - (frad[e, 0] + frad[e, 1])
    return out


@numba.njit(cache=True)
def system_pattern(conns, idx):
    """CSR pattern of the free domains' matrix: ``ptr`` (nf + 1,), ``col`` and ``throat`` (nnz,) in column order.

    ``idx`` maps a domain to its free row (-1 for a reservoir); throats between a free
    and a reservoir domain add to the diagonal only (``diag_throats``: ``dptr``/``dthroat``).
    """
    m = conns.shape[0]
    nf = 0
    for i in range(idx.shape[0]):
        if idx[i] >= 0:
            nf += 1
    cnt = np.zeros(nf + 1, np.int64)
    dcnt = np.zeros(nf + 1, np.int64)
    for e in range(m):
        ia = idx[conns[e, 0]]
        ib = idx[conns[e, 1]]
        if ia >= 0:
            dcnt[ia + 1] += 1
        if ib >= 0:
            dcnt[ib + 1] += 1
        if ia >= 0 and ib >= 0 and ia != ib:
            cnt[ia + 1] += 1
            cnt[ib + 1] += 1
    for i in range(nf):
        cnt[i + 1] += cnt[i]
        dcnt[i + 1] += dcnt[i]
    col = np.empty(cnt[nf], np.int64)
    thr = np.empty(cnt[nf], np.int64)
    dthr = np.empty(dcnt[nf], np.int64)
    fill = cnt[:nf].copy()
    dfill = dcnt[:nf].copy()
    for e in range(m):
        ia = idx[conns[e, 0]]
        ib = idx[conns[e, 1]]
        if ia >= 0:
            dthr[dfill[ia]] = e
            dfill[ia] += 1
        if ib >= 0:
            dthr[dfill[ib]] = e
            dfill[ib] += 1
        if ia >= 0 and ib >= 0 and ia != ib:
            col[fill[ia]] = ib
            thr[fill[ia]] = e
            fill[ia] += 1
            col[fill[ib]] = ia
            thr[fill[ib]] = e
            fill[ib] += 1
    # sort each row by column (insertion sort: rows are short)
    for i in range(nf):
        for k in range(cnt[i] + 1, cnt[i + 1]):
            cv = col[k]
            tv = thr[k]
            q = k - 1
            while q >= cnt[i] and col[q] > cv:
                col[q + 1] = col[q]
                thr[q + 1] = thr[q]
                q -= 1
            col[q + 1] = cv
            thr[q + 1] = tv
    return cnt, col, thr, dcnt, dthr


@numba.njit(cache=True)
def assemble(store, c, free_domain, ptr, thr, dptr, dthr, diag, off):
    """Fill the matrix values of ``(V/K_f + dt L)`` into the pattern: ``diag`` (nf,) and ``off`` (nnz,).

    ``store`` (T,) is ``V/K_f``, ``c`` (M,) ``dt C``, ``free_domain`` (nf,) the domain of each row. O(T + M).
    """
    nf = diag.shape[0]
    for i in range(nf):
        s = store[free_domain[i]]
        for k in range(dptr[i], dptr[i + 1]):
            s += c[dthr[k]]
        diag[i] = s
        for k in range(ptr[i], ptr[i + 1]):
            off[k] = -c[thr[k]]


@numba.njit(cache=True)
def matvec(diag, off, ptr, col, x, y):
    """``y = A x`` for the matrix of :func:`assemble`, rows in order."""
    for i in range(diag.shape[0]):
        s = diag[i] * x[i]
        for k in range(ptr[i], ptr[i + 1]):
            s += off[k] * x[col[k]]
        y[i] = s


@numba.njit(cache=True)
def reservoir_rhs(store, pstar, c, conns, idx, fixed_pressure, free_domain):
    """Right-hand side (nf,): ``V/K_f p*`` plus ``dt C p_b`` of every throat to a reservoir, throats in order."""
    nf = free_domain.shape[0]
    rhs = np.empty(nf)
    for i in range(nf):
        rhs[i] = store[free_domain[i]] * pstar[free_domain[i]]
    for e in range(conns.shape[0]):
        ia = idx[conns[e, 0]]
        ib = idx[conns[e, 1]]
        if ia >= 0 and ib < 0:
            rhs[ia] += c[e] * fixed_pressure[conns[e, 1]]
        elif ib >= 0 and ia < 0:
            rhs[ib] += c[e] * fixed_pressure[conns[e, 0]]
    return rhs


@numba.njit(cache=True)
def apply_fluxes(conns, conductance, p, fixed, mass, dt, density, bulk_modulus):
    """Move ``dt rho(p_mean) C (p_a - p_b)`` from ``conns[:, 0]`` to ``conns[:, 1]`` (reservoirs untouched).

    ``mass`` is updated in place: each free domain gains its inflows minus its
    outflows, summed in throat order. Returns the net mass the reservoirs gave to
    the free domains. O(M).
    """
    t = mass.shape[0]
    gain = np.zeros(t)
    loss = np.zeros(t)
    into = 0.0
    for e in range(conns.shape[0]):
        a = conns[e, 0]
        b = conns[e, 1]
        f = dt * density * math.exp(0.5 * (p[a] + p[b]) / bulk_modulus) * conductance[e] * (p[a] - p[b])
        gain[b] += f
        loss[a] += f
        if fixed[a] and not fixed[b]:
            into += f
        elif fixed[b] and not fixed[a]:
            into -= f
    for i in range(t):
        if not fixed[i]:
            mass[i] += gain[i] - loss[i]
    return into


@numba.njit(cache=True)
def face_tangent_gaps(fpos, frad):
    """Inscribed-circle diameter of each 3D throat face where the circle tangent to its three grains decides it.

    For face e (vertices ``fpos[e]``, radii ``frad[e]``) the circle of radius rho in the
    face plane tangent to the three grain circles (Apollonius: ``|P - X_i| = r_i + rho``,
    two linear equations in the face's barycentric coordinates and a quadratic in rho) is
    found; a root whose centre is in the closed triangle is a candidate, valued by the
    clearance ``min_i |P - X_i| - r_i``. The face's inscribed circle is the best candidate
    when every edge's half surface gap is at most its value (no point of an edge can then
    do better): ``gap[e] = 2 rho`` and ``ok[e] = True``. Otherwise ``ok[e] = False`` and the
    caller takes the general routine (:func:`poregas.network.geometry.throat_inscribed_circle`,
    the same rule with the edge candidates). Serial, O(M), about 50 ns a face.
    """
    m = fpos.shape[0]
    gap = np.zeros(m)
    ok = np.zeros(m, np.bool_)
    tol = 1e-12
    for e in range(m):
        x0 = fpos[e, 0, 0]
        y0 = fpos[e, 0, 1]
        z0 = fpos[e, 0, 2]
        ax = fpos[e, 1, 0] - x0
        ay = fpos[e, 1, 1] - y0
        az = fpos[e, 1, 2] - z0
        bx = fpos[e, 2, 0] - x0
        by = fpos[e, 2, 1] - y0
        bz = fpos[e, 2, 2] - z0
        r0 = frad[e, 0]
        r1 = frad[e, 1]
        r2 = frad[e, 2]
        g11 = ax * ax + ay * ay + az * az
        g12 = ax * bx + ay * by + az * bz
        g22 = bx * bx + by * by + bz * bz
        det = g11 * g22 - g12 * g12
        if det <= 0.0:
            continue
        # G l = h - rho c  (differences of the tangency conditions)
        h1 = 0.5 * (g11 - r1 * r1 + r0 * r0)
        h2 = 0.5 * (g22 - r2 * r2 + r0 * r0)
        c1 = r1 - r0
        c2 = r2 - r0
        p1 = (g22 * h1 - g12 * h2) / det
        p2 = (g11 * h2 - g12 * h1) / det
        q1 = -(g22 * c1 - g12 * c2) / det
        q2 = -(g11 * c2 - g12 * c1) / det
        # |w|^2 = (r0 + rho)^2 with w = (p + rho q) in the (a, b) basis
        ux = p1 * ax + p2 * bx
        uy = p1 * ay + p2 * by
        uz = p1 * az + p2 * bz
        vx = q1 * ax + q2 * bx
        vy = q1 * ay + q2 * by
        vz = q1 * az + q2 * bz
        qa = vx * vx + vy * vy + vz * vz - 1.0
        qb = 2.0 * (ux * vx + uy * vy + uz * vz - r0)
        qc = ux * ux + uy * uy + uz * uz - r0 * r0
        n = 0
        rt0 = 0.0
        rt1 = 0.0
        if abs(qa) <= 1e-14 * (abs(qb) + abs(qc) + 1e-300):
            if qb != 0.0:
                rt0 = -qc / qb
                n = 1
        else:
            sq = math.sqrt(max(qb * qb - 4.0 * qa * qc, 0.0))
            q = -0.5 * (qb + sq) if qb >= 0.0 else -0.5 * (qb - sq)
            n = 1
            if q != 0.0:
                rt0 = q / qa
                rt1 = qc / q
                n = 2
        best = -math.inf
        for k in range(n):
            rho = rt0 if k == 0 else rt1
            l1 = p1 + q1 * rho
            l2 = p2 + q2 * rho
            if l1 < -tol or l2 < -tol or l1 + l2 > 1.0 + tol:
                continue
            wx = ux + vx * rho
            wy = uy + vy * rho
            wz = uz + vz * rho
            f = math.sqrt(wx * wx + wy * wy + wz * wz) - r0
            f = min(f, math.sqrt((wx - ax) ** 2 + (wy - ay) ** 2 + (wz - az) ** 2) - r1)
            f = min(f, math.sqrt((wx - bx) ** 2 + (wy - by) ** 2 + (wz - bz) ** 2) - r2)
            if best == -math.inf or f > best + 1e-12 * abs(best):
                best = f
        if best == -math.inf:
            continue
        dab = 0.5 * (math.sqrt(g11) - r0 - r1)
        dac = 0.5 * (math.sqrt(g22) - r0 - r2)
        dbc = 0.5 * (math.sqrt((bx - ax) ** 2 + (by - ay) ** 2 + (bz - az) ** 2) - r1 - r2)
        if dab <= best and dac <= best and dbc <= best:
            gap[e] = 2.0 * best
            ok[e] = True
    return gap, ok
