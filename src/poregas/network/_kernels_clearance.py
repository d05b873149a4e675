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
