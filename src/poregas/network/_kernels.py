"""Numba kernels: the largest clearance circle of a face and sphere of a cell.

Called only from :mod:`poregas.network.geometry`, which validates inputs and owns
the documentation. Both kernels maximise the clearance function

    f(P) = min_i ( |P - X_i| - r_i )

over a closed simplex (a triangle for throats, a tetrahedron for pores) by
enumerating every point that can be a local maximum of ``f`` and evaluating ``f``
there. On the relative interior of a k-face of the simplex, ``f`` can only have a
local maximum where the in-face gradients of the active distance functions have
zero in their convex hull; for sites that lie in the face this means k + 1
active sites (the additively weighted Voronoi vertex of those sites in the face's
affine hull, an Apollonius problem solved exactly as a linear system plus one
quadratic). On a tetrahedron face the opposite vertex is off the plane, which adds
the case of two active sites, the in-plane vertex i and the off-plane vertex o,
whose in-plane gradients are antiparallel: P then lies on the line through X_i and
the projection of X_o. On an edge, ``f`` is the minimum of functions convex along
the line, so its maximum is at a crossing of two of them; since f is at most the
clearance of either end, no point of edge ab beats half the a-b surface gap, and
edges that cannot beat the best candidate so far are skipped. Every candidate is
evaluated with the full ``f``, so a spurious root can never give a wrong answer:
the result is the maximum of ``f`` over the simplex.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

_TOL = 1e-12


@njit(cache=True)
def _clearance(px, py, pz, sites, radii, k):
    best = np.inf
    for i in range(k):
        dx = px - sites[i, 0]
        dy = py - sites[i, 1]
        dz = pz - sites[i, 2]
        v = np.sqrt(dx * dx + dy * dy + dz * dz) - radii[i]
        if v < best:
            best = v
    return best


@njit(cache=True)
def _half_gap(X, r, a, b):
    """Half the surface gap between sites a and b: the largest min(clearance a, clearance b) on segment ab."""
    d = np.sqrt((X[a, 0] - X[b, 0]) ** 2 + (X[a, 1] - X[b, 1]) ** 2 + (X[a, 2] - X[b, 2]) ** 2)
    return 0.5 * (d - r[a] - r[b])


@njit(cache=True)
def _solve(M, rhs, m, out):
    """Solve the m x m system M x = rhs (m <= 3) by Cramer's rule; False if singular."""
    if m == 1:
        if abs(M[0, 0]) < 1e-300:
            return False
        out[0] = rhs[0] / M[0, 0]
        return True
    if m == 2:
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        scale = abs(M[0, 0] * M[1, 1]) + abs(M[0, 1] * M[1, 0])
        if abs(det) <= 1e-13 * scale or scale == 0.0:
            return False
        out[0] = (rhs[0] * M[1, 1] - M[0, 1] * rhs[1]) / det
        out[1] = (M[0, 0] * rhs[1] - rhs[0] * M[1, 0]) / det
        return True
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    scale = abs(M[0, 0] * c00) + abs(M[0, 1] * c01) + abs(M[0, 2] * c02)
    if abs(det) <= 1e-13 * scale or scale == 0.0:
        return False
    out[0] = (rhs[0] * c00 + rhs[1] * (M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2])
              + rhs[2] * (M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1])) / det
    out[1] = (rhs[0] * c01 + rhs[1] * (M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0])
              + rhs[2] * (M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2])) / det
    out[2] = (rhs[0] * c02 + rhs[1] * (M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1])
              + rhs[2] * (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0])) / det
    return True


@njit(cache=True)
def _equal_clearance(V, X, r, m, lam, P, ws):
    """Points of the affine hull of V[0..m] equidistant (clearance) from sites X[0..m].

    Solves |P - X_i| = r_i + rho for i = 0..m with P = V_0 + sum_j lam_j (V_j - V_0):
    m linear equations (differences) give lam = lam0 + lam1 * rho, then a quadratic
    in rho. Writes up to two solutions into ``lam`` (2, m) and ``P`` (2, 3); returns
    how many.
    """
    E = ws[0:3, :]  # E[j] = V[j+1] - V[0]
    M = ws[3:6, :]
    for j in range(m):
        for a in range(3):
            E[j, a] = V[j + 1, a] - V[0, a]
    b = ws[6, :]
    c = ws[7, :]
    d0 = 0.0  # |V0 - X0|^2
    for a in range(3):
        d0 += (V[0, a] - X[0, a]) ** 2
    for i in range(1, m + 1):
        di = 0.0
        for a in range(3):
            di += (V[0, a] - X[i, a]) ** 2
        for j in range(m):
            s = 0.0
            for a in range(3):
                s += E[j, a] * (X[0, a] - X[i, a])
            M[i - 1, j] = 2.0 * s
        b[i - 1] = r[i] ** 2 - r[0] ** 2 - di + d0
        c[i - 1] = 2.0 * (r[i] - r[0])
    lam0 = ws[8, :]
    lam1 = ws[9, :]
    if not _solve(M, b, m, lam0):
        return 0
    if not _solve(M, c, m, lam1):
        return 0
    # quadratic for rho from |V0 + E^T lam - X0|^2 = (r0 + rho)^2
    u0 = ws[10, :]  # V0 - X0 + E^T lam0
    u1 = ws[11, :]  # E^T lam1
    for a in range(3):
        u0[a] = V[0, a] - X[0, a]
        u1[a] = 0.0
        for j in range(m):
            u0[a] += E[j, a] * lam0[j]
            u1[a] += E[j, a] * lam1[j]
    qa = u1[0] ** 2 + u1[1] ** 2 + u1[2] ** 2 - 1.0
    qb = 2.0 * (u0[0] * u1[0] + u0[1] * u1[1] + u0[2] * u1[2] - r[0])
    qc = u0[0] ** 2 + u0[1] ** 2 + u0[2] ** 2 - r[0] ** 2
    roots = ws[12, :]
    n = 0
    if abs(qa) <= 1e-14 * (abs(qb) + abs(qc) + 1e-300):
        if qb != 0.0:
            roots[0] = -qc / qb
            n = 1
    else:
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0.0:
            disc = 0.0  # tangency within round-off; the candidate is checked by f anyway
        sq = np.sqrt(disc)
        q = -0.5 * (qb + sq) if qb >= 0.0 else -0.5 * (qb - sq)
        if q != 0.0:
            roots[0] = q / qa
            roots[1] = qc / q
            n = 2
        else:
            roots[0] = 0.0
            n = 1
    for k in range(n):
        rho = roots[k]
        for j in range(m):
            lam[k, j] = lam0[j] + lam1[j] * rho
        for a in range(3):
            # P = V0 + E^T lam = X0 + u0 + u1 rho (u0 already holds V0 - X0)
            P[k, a] = X[0, a] + u0[a] + u1[a] * rho
    return n


@njit(cache=True)
def _bary_triangle(p, A, B, C, out):
    """Barycentric coordinates (of B and C) of the projection of p onto triangle ABC's plane."""
    e1x, e1y, e1z = B[0] - A[0], B[1] - A[1], B[2] - A[2]
    e2x, e2y, e2z = C[0] - A[0], C[1] - A[1], C[2] - A[2]
    wx, wy, wz = p[0] - A[0], p[1] - A[1], p[2] - A[2]
    g11 = e1x * e1x + e1y * e1y + e1z * e1z
    g12 = e1x * e2x + e1y * e2y + e1z * e2z
    g22 = e2x * e2x + e2y * e2y + e2z * e2z
    h1 = e1x * wx + e1y * wy + e1z * wz
    h2 = e2x * wx + e2y * wy + e2z * wz
    det = g11 * g22 - g12 * g12
    if det <= 0.0:
        out[0] = -1.0
        out[1] = -1.0
        return
    out[0] = (h1 * g22 - g12 * h2) / det
    out[1] = (g11 * h2 - g12 * h1) / det


@njit(cache=True)
def _inside(lam, m):
    s = 0.0
    for j in range(m):
        if lam[j] < -_TOL:
            return False
        s += lam[j]
    return s <= 1.0 + _TOL


@njit(cache=True)
def _consider(P, sites, radii, best, center, nsites):
    v = _clearance(P[0], P[1], P[2], sites, radii, nsites)
    # a later candidate must beat the current one by more than round-off to replace it
    if best[0] == -np.inf or v > best[0] + 1e-12 * abs(best[0]):
        best[0] = v
        center[0] = P[0]
        center[1] = P[1]
        center[2] = P[2]
        return True
    return False


_EDGES3 = np.array([[0, 1], [1, 2], [2, 0]], dtype=np.int64)
_PAIRS3 = np.array([[0, 1], [0, 2], [1, 2]], dtype=np.int64)
_EDGES4 = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]], dtype=np.int64)
_FACES4 = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]], dtype=np.int64)


@njit(cache=True)
def _face_clearance(X, r, V, Xs, rs, lam, P, ws, best, center, edges, pairs):
    """Max clearance over triangle X[0..2] (sites = its vertices); returns True if interior wins."""
    best[0] = -np.inf
    interior = False
    # 1. Apollonius point of the three grain circles inside the triangle
    n = _equal_clearance(X, X, r, 2, lam, P, ws)
    for k in range(n):
        if _inside(lam[k], 2):
            if _consider(P[k], X, r, best, center, 3):
                interior = True
    # 2. crossings of two clearance functions on each edge
    for e in range(3):
        a, bb = edges[e, 0], edges[e, 1]
        # on edge ab, f <= min(clearance to a, to b) <= half the a-b gap: skip hopeless edges
        if _half_gap(X, r, a, bb) <= best[0]:
            continue
        for a_ in range(3):
            V[0, a_] = X[a, a_]
            V[1, a_] = X[bb, a_]
        for q in range(3):
            i, j = pairs[q, 0], pairs[q, 1]
            for a_ in range(3):
                Xs[0, a_] = X[i, a_]
                Xs[1, a_] = X[j, a_]
            rs[0] = r[i]
            rs[1] = r[j]
            n = _equal_clearance(V, Xs, rs, 1, lam, P, ws)
            for k in range(n):
                if _inside(lam[k], 1):
                    if _consider(P[k], X, r, best, center, 3):
                        interior = False
    return interior


@njit(cache=True, parallel=True)
def face_max_clearance(X, r):
    """X (n, 3, 3) face vertices, r (n, 3) radii -> (rho (n,), center (n, 3), interior (n,))."""
    n = X.shape[0]
    rho = np.empty(n)
    center = np.empty((n, 3))
    interior = np.zeros(n, dtype=np.bool_)
    nchunk = max(1, min(n, 256))
    for ch in prange(nchunk):
        V = np.empty((4, 3))
        Xs = np.empty((4, 3))
        rs = np.empty(4)
        lam = np.empty((2, 3))
        P = np.empty((2, 3))
        ws = np.zeros((13, 3))
        best = np.empty(1)
        c = np.empty(3)
        for t in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            interior[t] = _face_clearance(X[t], r[t], V, Xs, rs, lam, P, ws, best, c, _EDGES3, _PAIRS3)
            rho[t] = best[0]
            center[t, 0] = c[0]
            center[t, 1] = c[1]
            center[t, 2] = c[2]
    return rho, center, interior


@njit(cache=True)
def _cell_clearance(Xt, rt, V, Xs, rs, lam, P, ws, bary, best, c, L, bound):
    """Max clearance over tetrahedron Xt[0..3]; returns True if the four-sphere tangent point wins.

    ``bound[f]`` is an upper bound of the clearance to the three vertices of face f
    over that face (its throat radius; +inf if unknown): a face whose bound cannot
    beat the best candidate so far (with a margin of 1e-6 of the largest radius for
    round-off) is skipped, which cannot change the result.
    """
    best[0] = -np.inf
    inner = False
    # 1. the sphere tangent to all four grains, if its centre is inside the cell
    m = _equal_clearance(Xt, Xt, rt, 3, lam, P, ws)
    for k in range(m):
        if _inside(lam[k], 3):
            if _consider(P[k], Xt, rt, best, c, 4):
                inner = True
    rmax = max(max(rt[0], rt[1]), max(rt[2], rt[3]))
    for f in range(4):
        # every candidate of steps 2-3 lies in face f, where f(P) <= clearance to the face's grains
        if bound[f] + 1e-6 * rmax <= best[0]:
            continue
        fa, fb, fc = _FACES4[f, 0], _FACES4[f, 1], _FACES4[f, 2]
        o = f  # the vertex opposite face f
        for a_ in range(3):
            V[0, a_] = Xt[fa, a_]
            V[1, a_] = Xt[fb, a_]
            V[2, a_] = Xt[fc, a_]
        # 2. three active sites in the face plane: the face's own three, or two + the opposite vertex
        for drop in range(4):
            # site triples drawn from (fa, fb, fc, o) omitting one of the face vertices or o
            cnt = 0
            for s_ in range(4):
                if s_ == drop:
                    continue
                g = fa if s_ == 0 else (fb if s_ == 1 else (fc if s_ == 2 else o))
                for a_ in range(3):
                    Xs[cnt, a_] = Xt[g, a_]
                rs[cnt] = rt[g]
                cnt += 1
            m = _equal_clearance(V, Xs, rs, 2, lam, P, ws)
            for k in range(m):
                if _inside(lam[k], 2):
                    if _consider(P[k], Xt, rt, best, c, 4):
                        inner = False
        # 3. two active sites, face vertex i and opposite vertex o, on the line X_i -> proj(X_o)
        nx = (V[1, 1] - V[0, 1]) * (V[2, 2] - V[0, 2]) - (V[1, 2] - V[0, 2]) * (V[2, 1] - V[0, 1])
        ny = (V[1, 2] - V[0, 2]) * (V[2, 0] - V[0, 0]) - (V[1, 0] - V[0, 0]) * (V[2, 2] - V[0, 2])
        nz = (V[1, 0] - V[0, 0]) * (V[2, 1] - V[0, 1]) - (V[1, 1] - V[0, 1]) * (V[2, 0] - V[0, 0])
        nn = nx * nx + ny * ny + nz * nz
        if nn <= 0.0:
            continue
        h = ((Xt[o, 0] - V[0, 0]) * nx + (Xt[o, 1] - V[0, 1]) * ny + (Xt[o, 2] - V[0, 2]) * nz) / nn
        qx = Xt[o, 0] - h * nx
        qy = Xt[o, 1] - h * ny
        qz = Xt[o, 2] - h * nz
        for s_ in range(3):
            g = fa if s_ == 0 else (fb if s_ == 1 else fc)
            L[0, 0], L[0, 1], L[0, 2] = Xt[g, 0], Xt[g, 1], Xt[g, 2]
            L[1, 0], L[1, 1], L[1, 2] = qx, qy, qz
            if (qx - Xt[g, 0]) ** 2 + (qy - Xt[g, 1]) ** 2 + (qz - Xt[g, 2]) ** 2 <= 1e-24 * nn:
                continue
            for a_ in range(3):
                Xs[0, a_] = Xt[g, a_]
                Xs[1, a_] = Xt[o, a_]
            rs[0] = rt[g]
            rs[1] = rt[o]
            m = _equal_clearance(L, Xs, rs, 1, lam, P, ws)
            for k in range(m):
                _bary_triangle(P[k], V[0], V[1], V[2], bary)
                if _inside(bary, 2):
                    if _consider(P[k], Xt, rt, best, c, 4):
                        inner = False
    # 4. crossings of two clearance functions on each edge
    for e in range(6):
        a, bb = _EDGES4[e, 0], _EDGES4[e, 1]
        if _half_gap(Xt, rt, a, bb) <= best[0]:
            continue
        for a_ in range(3):
            V[0, a_] = Xt[a, a_]
            V[1, a_] = Xt[bb, a_]
        for q in range(6):
            i, j = _EDGES4[q, 0], _EDGES4[q, 1]
            for a_ in range(3):
                Xs[0, a_] = Xt[i, a_]
                Xs[1, a_] = Xt[j, a_]
            rs[0] = rt[i]
            rs[1] = rt[j]
            m = _equal_clearance(V, Xs, rs, 1, lam, P, ws)
            for k in range(m):
                if _inside(lam[k], 1):
                    if _consider(P[k], Xt, rt, best, c, 4):
                        inner = False
    return inner


@njit(cache=True, parallel=True)
def cell_max_clearance(X, r, bound):
    """X (n, 4, 3) tetrahedron vertices, r (n, 4) radii, bound (n, 4) face bounds -> (rho (n,), center (n, 3), interior (n,))."""
    n = X.shape[0]
    rho = np.empty(n)
    center = np.empty((n, 3))
    interior = np.zeros(n, dtype=np.bool_)
    nchunk = max(1, min(n, 256))
    for ch in prange(nchunk):
        V = np.empty((4, 3))
        Xs = np.empty((4, 3))
        rs = np.empty(4)
        lam = np.empty((2, 3))
        P = np.empty((2, 3))
        ws = np.zeros((13, 3))
        bary = np.empty(2)
        best = np.empty(1)
        c = np.empty(3)
        L = np.empty((2, 3))
        for t in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            interior[t] = _cell_clearance(X[t], r[t], V, Xs, rs, lam, P, ws, bary, best, c, L, bound[t])
            rho[t] = best[0]
            center[t, 0] = c[0]
            center[t, 1] = c[1]
            center[t, 2] = c[2]
    return rho, center, interior


# --------------------------------------------------------------------------------------
# Topology kernels (called from :mod:`poregas.network.topology`): canonical keys of the
# faces / edges of periodic cells and the cyclic ordering of the cells around each edge.
# They reproduce the former NumPy formulation operation for operation, without its
# (T, m, q, 3) int64 temporaries.


@njit(cache=True, parallel=True)
def simplex_keys(grains, shifts, local, k):
    """Sorted relative ``(grain, image)`` codes of the sub-simplices ``local`` of every cell.

    grains (T, 4) int64, shifts (T, 4, 3) int8, local (m, q) local vertex indices,
    k >= max |shift|. Returns key (T*m, q) int64 (ascending codes of the vertices
    relative to the canonical one, code base 4k + 1), c (T*m,) int8 (position in
    ``local`` of the canonical vertex: smallest code in base 2k + 1, first on ties)
    and sc (T*m, 3) int8 (its shift).
    """
    T = grains.shape[0]
    m, q = local.shape
    base = 2 * k + 1
    k2 = 2 * k
    base2 = 2 * k2 + 1
    key = np.empty((T * m, q), dtype=np.int64)
    c = np.empty(T * m, dtype=np.int8)
    sc = np.empty((T * m, 3), dtype=np.int8)
    for t in prange(T):
        for f in range(m):
            o = t * m + f
            best = 0
            bcode = np.int64(0)
            for v in range(q):
                lv = local[f, v]
                code = ((grains[t, lv] * base + (np.int64(shifts[t, lv, 0]) + k)) * base
                        + (np.int64(shifts[t, lv, 1]) + k)) * base + (np.int64(shifts[t, lv, 2]) + k)
                if v == 0 or code < bcode:
                    best = v
                    bcode = code
            lb = local[f, best]
            c[o] = best
            s0 = np.int64(shifts[t, lb, 0])
            s1 = np.int64(shifts[t, lb, 1])
            s2 = np.int64(shifts[t, lb, 2])
            sc[o, 0] = shifts[t, lb, 0]
            sc[o, 1] = shifts[t, lb, 1]
            sc[o, 2] = shifts[t, lb, 2]
            for v in range(q):
                lv = local[f, v]
                code = ((grains[t, lv] * base2 + (np.int64(shifts[t, lv, 0]) - s0 + k2)) * base2
                        + (np.int64(shifts[t, lv, 1]) - s1 + k2)) * base2 + (np.int64(shifts[t, lv, 2]) - s2 + k2)
                # insertion into the ascending row
                j = v
                while j > 0 and key[o, j - 1] > code:
                    key[o, j] = key[o, j - 1]
                    j -= 1
                key[o, j] = code
    return key, c, sc


@njit(cache=True)
def faces_pair_up(key, order):
    """True if the sorted face keys come in equal pairs and no key occurs more than twice."""
    n = order.shape[0]
    q = key.shape[1]
    if n % 2:
        return False
    for i in range(0, n, 2):
        a, b = order[i], order[i + 1]
        for j in range(q):
            if key[a, j] != key[b, j]:
                return False
        if i + 2 < n:
            cnext = order[i + 2]
            same = True
            for j in range(q):
                if key[b, j] != key[cnext, j]:
                    same = False
                    break
            if same:
                return False
    return True


@njit(cache=True, parallel=True)
def ring_angles(positions, p, va, edge_of, e1, e2):
    """Angle of each cell's centroid about its edge: arctan2(d.e2, d.e1), d = centroid - edge vertex."""
    n = p.shape[0]
    out = np.empty(n)
    for i in prange(n):
        t = p[i]
        v = va[i]
        e = edge_of[i]
        d0 = (positions[t, 0, 0] + positions[t, 1, 0] + positions[t, 2, 0] + positions[t, 3, 0]) / 4.0 - positions[t, v, 0]
        d1 = (positions[t, 0, 1] + positions[t, 1, 1] + positions[t, 2, 1] + positions[t, 3, 1]) / 4.0 - positions[t, v, 1]
        d2 = (positions[t, 0, 2] + positions[t, 1, 2] + positions[t, 2, 2] + positions[t, 3, 2]) / 4.0 - positions[t, v, 2]
        y = d0 * e2[e, 0] + d1 * e2[e, 1] + d2 * e2[e, 2]
        x = d0 * e1[e, 0] + d1 * e1[e, 1] + d2 * e1[e, 2]
        out[i] = np.arctan2(y, x)
    return out


@njit(cache=True)
def _before(a, b):
    # ascending order with NaN last, as NumPy sorts
    return a < b or (b != b and a == a)


@njit(cache=True, parallel=True)
def order_rings(ptr, angle, pore, neighbors):
    """Cyclic order of the occurrences of each edge (contiguous: ``ptr``).

    Within each edge the occurrences are stably sorted by angle (NaN last), then
    rotated to start after the widest angular gap (first on ties). With finite
    ``neighbors`` (T, 4) a gap between two ring members that are not neighbours
    (a missing cell) gets 4 pi more, so the ring is cut there; pass an empty
    (0, 4) array for periodic cells. Returns the permutation of occurrences.
    """
    ne = ptr.shape[0] - 1
    ring = np.empty(ptr[ne], dtype=np.int64)
    two_pi = 2.0 * np.pi
    four_pi = 4.0 * np.pi
    finite = neighbors.shape[0] > 0
    for e in prange(ne):
        a, b = ptr[e], ptr[e + 1]
        size = b - a
        tmp = np.empty(size, dtype=np.int64)
        for i in range(size):
            x = angle[a + i]
            j = i
            while j > 0 and _before(x, angle[tmp[j - 1]]):
                tmp[j] = tmp[j - 1]
                j -= 1
            tmp[j] = a + i
        widest = 0
        wgap = 0.0
        for i in range(size):
            nx = i + 1 if i + 1 < size else 0
            g = angle[tmp[nx]] - angle[tmp[i]]
            if i == size - 1:
                g += two_pi
            if finite:
                pn = pore[tmp[nx]]
                pi_ = pore[tmp[i]]
                linked = False
                for j in range(4):
                    if neighbors[pi_, j] == pn:
                        linked = True
                if not linked:
                    g += four_pi
            # the widest gap, NaN never, first on ties
            if i == 0 or (g > wgap) or (wgap != wgap and g == g):
                widest = i
                wgap = g
        start = (widest + 1) % size
        for i in range(size):
            ring[a + i] = tmp[(start + i) % size]
    return ring


@njit(cache=True)
def new_rows(key, order):
    """Flags of the rows of ``key[order]`` that differ from the row before (the first is new)."""
    n = order.shape[0]
    q = key.shape[1]
    out = np.empty(n, dtype=np.bool_)
    if n:
        out[0] = True
    for i in range(1, n):
        a, b = order[i - 1], order[i]
        d = False
        for j in range(q):
            if key[a, j] != key[b, j]:
                d = True
                break
        out[i] = d
    return out


# --------------------------------------------------------------------------------------
# Volumes and areas (called from :mod:`poregas.network.geometry`): one pass per cell or
# face, rows independent (the same bits for any thread count), no (n, 4, 3) temporaries.


@njit(cache=True, inline="always")
def _triple(ax, ay, az, bx, by, bz, cx, cy, cz):
    """a . (b x c), in the operation order of ``np.einsum("ij,ij->i", a, np.cross(b, c))``."""
    return _dot(ax, ay, az, by * cz - bz * cy, bz * cx - bx * cz, bx * cy - by * cx)


@njit(cache=True, inline="always")
def _dot(ax, ay, az, bx, by, bz):
    """a . b as NumPy's ``einsum("ij,ij->i")`` sums three terms: (x + z) + y."""
    return (ax * bx + az * bz) + ay * by


@njit(cache=True, parallel=True)
def cell_volumes(X, r):
    """X (n, 4, 3) tetrahedra, r (n, 4) radii -> (tetrahedron volume (n,), pore volume (n,)).

    Pore volume = volume minus the four sectors ``Omega_i r_i^3 / 3``, with the
    solid angle ``Omega`` of Van Oosterom and Strackee at each vertex.
    """
    n = X.shape[0]
    vol = np.empty(n)
    pore = np.empty(n)
    for t in prange(n):
        ax, ay, az = X[t, 1, 0] - X[t, 0, 0], X[t, 1, 1] - X[t, 0, 1], X[t, 1, 2] - X[t, 0, 2]
        bx, by, bz = X[t, 2, 0] - X[t, 0, 0], X[t, 2, 1] - X[t, 0, 1], X[t, 2, 2] - X[t, 0, 2]
        cx, cy, cz = X[t, 3, 0] - X[t, 0, 0], X[t, 3, 1] - X[t, 0, 1], X[t, 3, 2] - X[t, 0, 2]
        v = abs(_triple(ax, ay, az, bx, by, bz, cx, cy, cz)) / 6.0
        sectors = 0.0
        for k in range(4):
            i = 1 if k == 0 else 0
            j = 2 if k <= 1 else 1
            m = 3 if k <= 2 else 2
            ax, ay, az = X[t, i, 0] - X[t, k, 0], X[t, i, 1] - X[t, k, 1], X[t, i, 2] - X[t, k, 2]
            bx, by, bz = X[t, j, 0] - X[t, k, 0], X[t, j, 1] - X[t, k, 1], X[t, j, 2] - X[t, k, 2]
            cx, cy, cz = X[t, m, 0] - X[t, k, 0], X[t, m, 1] - X[t, k, 1], X[t, m, 2] - X[t, k, 2]
            la = np.sqrt(ax * ax + ay * ay + az * az)
            lb = np.sqrt(bx * bx + by * by + bz * bz)
            lc = np.sqrt(cx * cx + cy * cy + cz * cz)
            num = abs(_triple(ax, ay, az, bx, by, bz, cx, cy, cz))
            den = (la * lb * lc + _dot(ax, ay, az, bx, by, bz) * lc + _dot(ax, ay, az, cx, cy, cz) * lb
                   + _dot(bx, by, bz, cx, cy, cz) * la)
            sectors += 2.0 * np.arctan2(num, den) * r[t, k] ** 3.0
        vol[t] = v
        pore[t] = v - sectors / 3.0
    return vol, pore


@njit(cache=True, parallel=True)
def face_areas(X, r):
    """X (n, 3, 3) triangles, r (n, 3) radii -> triangle area minus the three sectors ``theta_i r_i^2 / 2`` (n,)."""
    n = X.shape[0]
    out = np.empty(n)
    for t in prange(n):
        ax, ay, az = X[t, 1, 0] - X[t, 0, 0], X[t, 1, 1] - X[t, 0, 1], X[t, 1, 2] - X[t, 0, 2]
        bx, by, bz = X[t, 2, 0] - X[t, 0, 0], X[t, 2, 1] - X[t, 0, 1], X[t, 2, 2] - X[t, 0, 2]
        nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        area = 0.5 * np.sqrt(nx * nx + ny * ny + nz * nz)
        sectors = 0.0
        for k in range(3):
            i = (k + 1) % 3
            j = (k + 2) % 3
            ux, uy, uz = X[t, i, 0] - X[t, k, 0], X[t, i, 1] - X[t, k, 1], X[t, i, 2] - X[t, k, 2]
            vx, vy, vz = X[t, j, 0] - X[t, k, 0], X[t, j, 1] - X[t, k, 1], X[t, j, 2] - X[t, k, 2]
            cosang = _dot(ux, uy, uz, vx, vy, vz) / (np.sqrt(ux * ux + uy * uy + uz * uz)
                                                      * np.sqrt(vx * vx + vy * vy + vz * vz))
            cosang = min(max(cosang, -1.0), 1.0)
            sectors += 0.5 * np.arccos(cosang) * (r[t, k] * r[t, k])
        out[t] = area - sectors
    return out


@njit(cache=True, parallel=True)
def tetra_volumes(X):
    """X (n, 4, 3) tetrahedra -> unsigned volumes (n,)."""
    n = X.shape[0]
    vol = np.empty(n)
    for t in prange(n):
        ax, ay, az = X[t, 1, 0] - X[t, 0, 0], X[t, 1, 1] - X[t, 0, 1], X[t, 1, 2] - X[t, 0, 2]
        bx, by, bz = X[t, 2, 0] - X[t, 0, 0], X[t, 2, 1] - X[t, 0, 1], X[t, 2, 2] - X[t, 0, 2]
        cx, cy, cz = X[t, 3, 0] - X[t, 0, 0], X[t, 3, 1] - X[t, 0, 1], X[t, 3, 2] - X[t, 0, 2]
        vol[t] = abs(_triple(ax, ay, az, bx, by, bz, cx, cy, cz)) / 6.0
    return vol


@njit(cache=True, parallel=True)
def sphere_centres(X, w, weighted):
    """Circumcentres (orthocentres with ``weighted``, weights = radii ``w``) and squared radii of tetrahedra.

    X (n, 4, 3), w (n, 4). Solves ``2 A x = b`` (rows ``A_i = X_i - X_0``,
    ``b_i = |A_i|^2 - (w_i^2 - w_0^2)``) by Cramer's rule; the centre is
    ``X_0 + x`` and the squared radius ``|x|^2 - w_0^2``. A flat cell
    (``|det A| <= 1e-300``) gives NaN.
    """
    n = X.shape[0]
    centre = np.empty((n, 3))
    r2 = np.empty(n)
    for t in prange(n):
        a00, a01, a02 = X[t, 1, 0] - X[t, 0, 0], X[t, 1, 1] - X[t, 0, 1], X[t, 1, 2] - X[t, 0, 2]
        a10, a11, a12 = X[t, 2, 0] - X[t, 0, 0], X[t, 2, 1] - X[t, 0, 1], X[t, 2, 2] - X[t, 0, 2]
        a20, a21, a22 = X[t, 3, 0] - X[t, 0, 0], X[t, 3, 1] - X[t, 0, 1], X[t, 3, 2] - X[t, 0, 2]
        b0 = a00 * a00 + a01 * a01 + a02 * a02
        b1 = a10 * a10 + a11 * a11 + a12 * a12
        b2 = a20 * a20 + a21 * a21 + a22 * a22
        if weighted:
            w0 = w[t, 0] * w[t, 0]
            b0 -= w[t, 1] * w[t, 1] - w0
            b1 -= w[t, 2] * w[t, 2] - w0
            b2 -= w[t, 3] * w[t, 3] - w0
        c00 = a11 * a22 - a12 * a21
        c01 = a12 * a20 - a10 * a22
        c02 = a10 * a21 - a11 * a20
        det = a00 * c00 + a01 * c01 + a02 * c02
        if not abs(det) > 1e-300:
            centre[t, 0] = centre[t, 1] = centre[t, 2] = np.nan
            r2[t] = np.nan
            continue
        inv = 0.5 / det
        x0 = (b0 * c00 + b1 * (a02 * a21 - a01 * a22) + b2 * (a01 * a12 - a02 * a11)) * inv
        x1 = (b0 * c01 + b1 * (a00 * a22 - a02 * a20) + b2 * (a02 * a10 - a00 * a12)) * inv
        x2 = (b0 * c02 + b1 * (a01 * a20 - a00 * a21) + b2 * (a00 * a11 - a01 * a10)) * inv
        centre[t, 0] = X[t, 0, 0] + x0
        centre[t, 1] = X[t, 0, 1] + x1
        centre[t, 2] = X[t, 0, 2] + x2
        r2[t] = x0 * x0 + x1 * x1 + x2 * x2 - (w[t, 0] * w[t, 0] if weighted else 0.0)
    return centre, r2


@njit(cache=True, parallel=True)
def pair_faces(order, local, grains, positions, sc):
    """Throats from the sorted face occurrences: consecutive pairs of ``order`` (cell * m + local face).

    ``local`` (m, q) local vertices of each face, ``grains`` (T, m), ``positions``
    (T, m, d), ``sc`` (T, m, d) int8 canonical shifts. Returns conns (Nt, 2),
    shift (Nt, d) = sc of the first minus sc of the second, the face grains
    (Nt, q) and vertex positions (Nt, q, d) in the first cell's frame, and
    pore_throats (T, m). Each throat is one independent row.
    """
    T, m = grains.shape
    q = local.shape[1]
    dim = positions.shape[2]
    nt = order.shape[0] // 2
    conns = np.empty((nt, 2), np.int64)
    shift = np.empty((nt, dim), np.int64)
    fgrains = np.empty((nt, q), grains.dtype)
    fpos = np.empty((nt, q, dim))
    pore_throats = np.empty((T, m), np.int64)
    for i in prange(nt):
        ia = order[2 * i]
        ib = order[2 * i + 1]
        pa, ja = ia // m, ia % m
        pb, jb = ib // m, ib % m
        conns[i, 0] = pa
        conns[i, 1] = pb
        pore_throats[pa, ja] = i
        pore_throats[pb, jb] = i
        for a in range(dim):
            shift[i, a] = np.int64(sc[pa, ja, a]) - np.int64(sc[pb, jb, a])
        for v in range(q):
            lv = local[ja, v]
            fgrains[i, v] = grains[pa, lv]
            for a in range(dim):
                fpos[i, v, a] = positions[pa, lv, a]
    return conns, shift, fgrains, fpos, pore_throats
