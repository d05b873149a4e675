"""Numba kernels of the network's topology and measures.

Topology (called from :mod:`poregas.network.topology`): canonical keys of the faces / edges of periodic
cells, their pairing, and the cyclic ordering of the cells around each edge. Measures (called from
:mod:`poregas.network.geometry` and :mod:`poregas.network.tessellation`): cell and pore volumes, open face
areas and circumcentres, one independent row per cell or face. The callers validate inputs and own the
documentation; the largest clearance circles and spheres are in :mod:`poregas.network._kernels_clearance`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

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
