"""Numba kernels of the fluid forces on the grains (called by :mod:`poregas.dem.fluid_forces`).

Per configuration of the grains: the sector weights of every domain and the open-face weights of every domain
face (:func:`force_weights`, one pass over the domains). Per pressure field: the sector pressure forces summed
over the domains and the throat drag summed over the throats (:func:`pressure_forces`, :func:`drag_sum`).

Every kernel is serial and sums in index order, so its bytes do not depend on the thread count.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _face_normal(pos, t, j, out):
    """Outward unit normal of the face of simplex t opposite its vertex j, written into ``out`` (d,).

    Returns the face's length (2D) or twice its area (3D).
    """
    d = pos.shape[2]
    if d == 2:
        a = (j + 1) % 3
        b = (j + 2) % 3
        ex = pos[t, b, 0] - pos[t, a, 0]
        ey = pos[t, b, 1] - pos[t, a, 1]
        nx, ny = -ey, ex
        s = nx * (pos[t, a, 0] - pos[t, j, 0]) + ny * (pos[t, a, 1] - pos[t, j, 1])
        nrm = math.sqrt(nx * nx + ny * ny)
        size = nrm
        if s < 0:
            nrm = -nrm
        out[0] = nx / nrm
        out[1] = ny / nrm
        return size
    a = (j + 1) % 4
    b = (j + 2) % 4
    c = (j + 3) % 4
    ux = pos[t, b, 0] - pos[t, a, 0]
    uy = pos[t, b, 1] - pos[t, a, 1]
    uz = pos[t, b, 2] - pos[t, a, 2]
    vx = pos[t, c, 0] - pos[t, a, 0]
    vy = pos[t, c, 1] - pos[t, a, 1]
    vz = pos[t, c, 2] - pos[t, a, 2]
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    s = nx * (pos[t, a, 0] - pos[t, j, 0]) + ny * (pos[t, a, 1] - pos[t, j, 1]) + nz * (pos[t, a, 2] - pos[t, j, 2])
    nrm = math.sqrt(nx * nx + ny * ny + nz * nz)
    size = nrm
    if s < 0:
        nrm = -nrm
    out[0] = nx / nrm
    out[1] = ny / nrm
    out[2] = nz / nrm
    return size


@numba.njit(cache=True, inline="always")
def _angle(pos, t, i, p, q):
    """Angle at vertex i of simplex t between its edges to vertices p and q."""
    uu = 0.0
    vv = 0.0
    uv = 0.0
    for c in range(3):
        u = pos[t, p, c] - pos[t, i, c]
        v = pos[t, q, c] - pos[t, i, c]
        uu += u * u
        vv += v * v
        uv += u * v
    cosang = uv / math.sqrt(uu * vv)
    return math.acos(min(1.0, max(-1.0, cosang)))


@numba.njit(cache=True, inline="always")
def _sector_areas(pos, radii, t, area):
    """``area[i, j] = A_{i,f}``, grain i's planar sector on the face f of simplex t opposite vertex j.

    2D ``r_i``; 3D ``theta r_i^2 / 2`` with theta the face's angle at i: two angles of each face by
    ``acos``, the third as pi minus them (8 inverse cosines a tetrahedron, not 12).
    """
    k = pos.shape[1]
    if pos.shape[2] == 2:
        for i in range(k):
            for j in range(k):
                area[i, j] = radii[t, i]
        return
    for j in range(4):
        a = 1 if j == 0 else 0
        b = 2 if j <= 1 else 1
        c = 3 if j <= 2 else 2
        ta = _angle(pos, t, a, b, c)
        tb = _angle(pos, t, b, a, c)
        tc = max(math.pi - ta - tb, 0.0)
        area[a, j] = 0.5 * ta * radii[t, a] ** 2
        area[b, j] = 0.5 * tb * radii[t, b] ** 2
        area[c, j] = 0.5 * tc * radii[t, c] ** 2


@numba.njit(cache=True)
def sector_weights(pos, radii):
    """W[t, i] = sum over faces f of simplex t through vertex i of A_{i,f} m_f; see fluid_forces.sector_face_weights.

    The same bytes as the W of :func:`force_weights`."""
    return force_weights(pos, radii)[0]


@numba.njit(cache=True)
def force_weights(pos, radii):
    """Sector weights W (T, k, d) as :func:`sector_weights` and open-face weights O (T, k, d) in one pass.

    ``O[t, j] = (|f| - sum_{i in f} A_{i,f}) m_f`` for the face f of simplex t opposite vertex j (``|f|`` its
    length or area): the drag of a unit pressure drop across it. Each sector area is computed once and serves
    both. O(T d^3).
    """
    nt, k, d = pos.shape
    w = np.zeros((nt, k, d))
    o = np.empty((nt, k, d))
    m = np.empty((k, d))
    size = np.empty(k)
    sec = np.empty(k)
    area = np.empty((k, k))
    for t in range(nt):
        for j in range(k):
            s = _face_normal(pos, t, j, m[j])
            size[j] = s if d == 2 else 0.5 * s
            sec[j] = 0.0
        _sector_areas(pos, radii, t, area)
        for i in range(k):
            for j in range(k):
                if j == i:
                    continue
                sec[j] += area[i, j]
                for c in range(d):
                    w[t, i, c] += area[i, j] * m[j, c]
        for j in range(k):
            open_area = size[j] - sec[j]
            for c in range(d):
                o[t, j, c] = open_area * m[j, c]
    return w, o


@numba.njit(cache=True)
def throat_weights(o, conns, local):
    """Open-face weights (M, d) of the throats: ``O[conns[e, 0], local[e]]``."""
    m = conns.shape[0]
    d = o.shape[2]
    out = np.empty((m, d))
    for e in range(m):
        a = conns[e, 0]
        j = local[e]
        for c in range(d):
            out[e, c] = o[a, j, c]
    return out


@numba.njit(cache=True)
def accumulate_forces(w, grains, pressure, n_grains):
    """out[g] = sum over (t, i) with grains[t, i] == g of pressure[t] W[t, i], domains in index order (serial)."""
    nt, k, d = w.shape
    out = np.zeros((n_grains, d))
    for t in range(nt):
        p = pressure[t]
        for i in range(k):
            g = grains[t, i]
            for c in range(d):
                out[g, c] += p * w[t, i, c]
    return out


@numba.njit(cache=True)
def drag_sum(weights, face_grains, real, count, conns, pressure, n_grains):
    """Drag (n_grains, d): ``(p_a - p_b) / count weights`` of every throat on each real grain of its face.

    Summed per grain in throat order (then face-vertex order), serial. O(M d).
    """
    m, d = weights.shape
    out = np.zeros((n_grains, d))
    for e in range(m):
        s = (pressure[conns[e, 0]] - pressure[conns[e, 1]]) / count[e]
        for v in range(face_grains.shape[1]):
            if real[e, v]:
                g = face_grains[e, v]
                for c in range(d):
                    out[g, c] += s * weights[e, c]
    return out


@numba.njit(cache=True)
def pressure_forces(w, grains, weights, face_grains, real, count, conns, pressure, n_grains):
    """Sector forces (:func:`accumulate_forces`) plus the throat drag (:func:`drag_sum`), each summed apart
    in index order and then added (the same bytes as the two kernels called one after the other)."""
    out = accumulate_forces(w, grains, pressure, n_grains)
    drag = drag_sum(weights, face_grains, real, count, conns, pressure, n_grains)
    for g in range(n_grains):
        for c in range(out.shape[1]):
            out[g, c] += drag[g, c]
    return out
