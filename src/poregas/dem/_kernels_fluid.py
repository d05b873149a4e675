"""Numba kernels of the fluid network: the sector weights of the fluid forces (called by dem.fluid_forces only)."""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _face_normal(pos, t, j, out):
    """Outward unit normal of the face of simplex t opposite its vertex j, written into ``out`` (d,)."""
    d = pos.shape[2]
    if d == 2:
        a = (j + 1) % 3
        b = (j + 2) % 3
        ex = pos[t, b, 0] - pos[t, a, 0]
        ey = pos[t, b, 1] - pos[t, a, 1]
        nx, ny = -ey, ex
        s = nx * (pos[t, a, 0] - pos[t, j, 0]) + ny * (pos[t, a, 1] - pos[t, j, 1])
        nrm = math.sqrt(nx * nx + ny * ny)
        if s < 0:
            nrm = -nrm
        out[0] = nx / nrm
        out[1] = ny / nrm
        return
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
    if s < 0:
        nrm = -nrm
    out[0] = nx / nrm
    out[1] = ny / nrm
    out[2] = nz / nrm


@numba.njit(cache=True)
def sector_weights(pos, radii):
    """W[t, i] = sum over faces f of simplex t through vertex i of A_{i,f} m_f; see fluid_forces.sector_face_weights."""
    nt, k, d = pos.shape
    w = np.zeros((nt, k, d))
    m = np.empty((k, d))
    for t in range(nt):
        for j in range(k):
            _face_normal(pos, t, j, m[j])
        for i in range(k):
            for j in range(k):
                if j == i:
                    continue
                if d == 2:
                    area = radii[t, i]
                else:
                    # the two vertices other than i and j
                    p = -1
                    q = -1
                    for v in range(4):
                        if v != i and v != j:
                            if p < 0:
                                p = v
                            else:
                                q = v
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
                    cosang = min(1.0, max(-1.0, cosang))
                    area = 0.5 * math.acos(cosang) * radii[t, i] ** 2
                for c in range(d):
                    w[t, i, c] += area * m[j, c]
    return w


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
