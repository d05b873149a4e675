"""Numba kernels of the DEM contact law: pair and wall stiffness, the pair and grain-wall forces, bond breaks.

Private, inlined into the time loop of :mod:`poregas.dem._kernels` (which documents
the array layout: ``pint``, ``pflt``, the wall arrays). The law is YADE's
FrictMat/CundallStrack in 3D (:mod:`poregas.dem.material` states it): linear
normal spring, incremental shear spring turned with the contact frame and capped
by Coulomb, optional viscous normal damping, rolling resistance, contact bonds
that break for good in tension or shear.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..packing._kernels import minimum_image
from .material import DISK_THICKNESS as THICKNESS


#: columns of ``pflt``
NPF = 11
#: bond break modes
TENSILE = 1
SHEAR = 2
#: ``mp`` (material parameters) slots
E_, RATIO_, MU_, ALPHA_, ZETA_, ROLL_, TENS_, SHEAR_, WMU_ = range(9)


@njit(cache=True, inline="always")
def pair_stiffness(E, ri, rj, d):
    """Normal stiffness of a grain pair: 3D ``2 E ri rj / (ri + rj)`` (YADE), 2D ``2 E t min(ri, rj) / (ri + rj)``.

    The 2D rule is PFC2D's linear deformability ``kn = A E / L``, ``A = 2 min(ri, rj) t``,
    ``L = ri + rj``, for disks of thickness ``t`` = :data:`poregas.dem.material.DISK_THICKNESS` (``E t`` for equal disks). O(1).
    """
    if d == 3:
        return 2.0 * E * ri * rj / (ri + rj)
    return 2.0 * E * THICKNESS * min(ri, rj) / (ri + rj)


@njit(cache=True, inline="always")
def wall_stiffness(E, r, d):
    """Normal stiffness of a grain and a wall: the pair rule with the wall a grain of the same radius.

    3D ``E r`` (YADE's wall rule), 2D ``E t``. O(1).
    """
    if d == 3:
        return E * r
    return E * THICKNESS


@njit(cache=True, inline="always")
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(cache=True, inline="always")
def _shear_step(fx, fy, fz, ux, uy, uz, nx, ny, nz, sx, sy, sz, ks, dt):
    """The incremental shear spring of a contact, one step: returns the new shear force and the normal speed.

    ``(fx, fy, fz)`` is last step's shear force, already in the current frame for
    a pair (a wall's normal does not turn); ``u`` the relative velocity of the
    contact points, ``n`` the unit normal, ``s`` the spin summed over the contact's
    grains (its twist ``dt/2 s.n`` about the normal turns the force, YADE's
    ScGeom::rotate); the tangential part of ``u`` adds ``-ks u_t dt``. O(1).
    """
    un = ux * nx + uy * ny + uz * nz
    tx = ux - un * nx
    ty = uy - un * ny
    tz = uz - un * nz
    tw = 0.5 * dt * (sx * nx + sy * ny + sz * nz)
    qx, qy, qz = _cross(fx, fy, fz, tw * nx, tw * ny, tw * nz)
    fx -= qx + ks * tx * dt
    fy -= qy + ks * ty * dt
    fz -= qz + ks * tz * dt
    return fx, fy, fz, un


@njit(cache=True, inline="always")
def _coulomb(fx, fy, fz, cap):
    """The shear force capped at ``cap`` (>= 0) in magnitude, direction kept. O(1)."""
    fs2 = fx * fx + fy * fy + fz * fz
    if fs2 > cap * cap:
        sc = cap / np.sqrt(fs2)
        fx *= sc
        fy *= sc
        fz *= sc
    return fx, fy, fz


@njit(cache=True, inline="always")
def _pair(p, x, v, w, r, mass, pint, pflt, lengths, periodic, drate, mp, dt, bstate, bfloat, step, time):
    """Contact law of pair ``p``: updates its history row, returns (force on j, torque on i, torque on j, bad).

    ``bstate (nb, 3)`` int64 = intact, break step, mode; ``bfloat (nb, 5)`` =
    break time, contact point (3), force at break.
    """
    d = x.shape[1]
    i = pint[p, 0]
    j = pint[p, 1]
    b = pint[p, 2]
    bonded = b >= 0 and bstate[b, 0] == 1
    dx = minimum_image(x[j, 0] - x[i, 0], lengths[0], periodic[0])
    dy = minimum_image(x[j, 1] - x[i, 1], lengths[1], periodic[1])
    dz = 0.0
    if d == 3:
        dz = minimum_image(x[j, 2] - x[i, 2], lengths[2], periodic[2])
    ri = r[i]
    rj = r[j]
    cut = ri + rj
    s2 = dx * dx + dy * dy + dz * dz
    dist = np.sqrt(s2)
    if dist > 0.0:
        nx = dx / dist
        ny = dy / dist
        nz = dz / dist
    else:
        nx = 1.0
        ny = 0.0
        nz = 0.0
    ov = cut - dist
    if ov <= 0.0 and not bonded:
        if pflt[p, 10] > 0.0 or b >= 0:  # the contact just ended: forget its history (a new one starts at zero)
            for c in range(10):
                pflt[p, c] = 0.0
        pflt[p, 10] = ov
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    pflt[p, 10] = ov
    bad = 1 if ov > min(ri, rj) else 0
    kn = pair_stiffness(mp[E_], ri, rj, d)
    ks = mp[RATIO_] * kn
    ai = ri - 0.5 * ov
    aj = rj - 0.5 * ov
    # relative velocity of j's contact point with respect to i's (affine part on periodic axes)
    vix = v[i, 0]
    viy = v[i, 1]
    vjx = v[j, 0]
    vjy = v[j, 1]
    viz = 0.0
    vjz = 0.0
    if d == 3:
        viz = v[i, 2]
        vjz = v[j, 2]
    wx = aj * w[j, 0] + ai * w[i, 0]
    wy = aj * w[j, 1] + ai * w[i, 1]
    wz = aj * w[j, 2] + ai * w[i, 2]
    cx, cy, cz = _cross(wx, wy, wz, nx, ny, nz)
    ux = vjx - vix + drate[0] * dx - cx
    uy = vjy - viy + drate[1] * dy - cy
    uz = vjz - viz - cz
    if d == 3:
        uz += drate[2] * dz
    # the shear force of the last step, turned with the contact frame (YADE ScGeom::rotate), then the step
    fx = pflt[p, 0]
    fy = pflt[p, 1]
    fz = pflt[p, 2]
    ox, oy, oz = _cross(pflt[p, 3], pflt[p, 4], pflt[p, 5], nx, ny, nz)
    qx, qy, qz = _cross(fx, fy, fz, ox, oy, oz)
    fx, fy, fz, un = _shear_step(fx - qx, fy - qy, fz - qz, ux, uy, uz, nx, ny, nz, w[i, 0] + w[j, 0],
                                 w[i, 1] + w[j, 1], w[i, 2] + w[j, 2], ks, dt)
    fel = kn * ov
    fnv = fel
    zeta = mp[ZETA_]
    if zeta > 0.0:
        meff = mass[i] * mass[j] / (mass[i] + mass[j])
        fnv -= 2.0 * zeta * np.sqrt(meff * kn) * un
    tens = mp[TENS_]
    shear_s = mp[SHEAR_]
    if bonded:
        fs2 = fx * fx + fy * fy + fz * fz
        mode = 0
        if tens >= 0.0 and -fel >= tens:
            mode = TENSILE
        elif shear_s >= 0.0 and fs2 >= shear_s * shear_s:
            mode = SHEAR
        if mode != 0:
            bstate[b, 0] = 0
            bstate[b, 1] = step
            bstate[b, 2] = mode
            bfloat[b, 0] = time
            bfloat[b, 1] = x[i, 0] + ai * nx
            bfloat[b, 2] = x[i, 1] + ai * ny
            bfloat[b, 3] = (x[i, 2] + ai * nz) if d == 3 else 0.0
            bfloat[b, 4] = -fel if mode == TENSILE else np.sqrt(fs2)
            bonded = False
            if ov <= 0.0:
                for c in range(10):
                    pflt[p, c] = 0.0
                pflt[p, 3] = nx
                pflt[p, 4] = ny
                pflt[p, 5] = nz
                return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, bad
    if bonded:
        if tens < 0.0:  # no tensile strength: the bond carries no tension
            if fel < 0.0:
                fel = 0.0
            if fnv < 0.0:
                fnv = 0.0
        cap = -1.0 if shear_s >= 0.0 else mp[MU_] * max(fel, 0.0)
    else:
        cap = mp[MU_] * fel
    if cap >= 0.0:
        fx, fy, fz = _coulomb(fx, fy, fz, cap)
    pflt[p, 0] = fx
    pflt[p, 1] = fy
    pflt[p, 2] = fz
    pflt[p, 3] = nx
    pflt[p, 4] = ny
    pflt[p, 5] = nz
    pflt[p, 9] = fnv
    # torques of the shear force: -a (n x fs) on both grains
    qx, qy, qz = _cross(nx, ny, nz, fx, fy, fz)
    tix = -ai * qx
    tiy = -ai * qy
    tiz = -ai * qz
    tjx = -aj * qx
    tjy = -aj * qy
    tjz = -aj * qz
    roll = mp[ROLL_]
    if roll > 0.0:
        reff = ri * rj / cut
        kr = ks * reff * reff
        # rolling: relative angular velocity less its twist part; the moment turned with the frame
        mx = pflt[p, 6]
        my = pflt[p, 7]
        mz = pflt[p, 8]
        qx, qy, qz = _cross(mx, my, mz, ox, oy, oz)
        mx -= qx
        my -= qy
        mz -= qz
        gx = w[j, 0] - w[i, 0]
        gy = w[j, 1] - w[i, 1]
        gz = w[j, 2] - w[i, 2]
        gn = gx * nx + gy * ny + gz * nz
        mx -= kr * (gx - gn * nx) * dt
        my -= kr * (gy - gn * ny) * dt
        mz -= kr * (gz - gn * nz) * dt
        mcap = roll * reff * max(fel, 0.0)
        m2 = mx * mx + my * my + mz * mz
        if m2 > mcap * mcap:
            sc = mcap / np.sqrt(m2) if m2 > 0.0 else 0.0
            mx *= sc
            my *= sc
            mz *= sc
        pflt[p, 6] = mx
        pflt[p, 7] = my
        pflt[p, 8] = mz
        tix -= mx
        tiy -= my
        tiz -= mz
        tjx += mx
        tjy += my
        tjz += mz
    return (fnv * nx + fx, fnv * ny + fy, fnv * nz + fz, tix, tiy, tiz, tjx, tjy, tjz, bad)



@njit(cache=True, inline="always")
def _wall(g, k, s, face, x, v, w, r, mass, mp, dt, wpos, wvel, wfs, wfn, wov, f, t):
    """Contact of grain ``g`` with the wall on axis ``k``, side ``s``: adds its force and torque to the grain."""
    d = x.shape[1]
    ov = r[g] - (x[g, k] - wpos[k, 0] if s == 0 else wpos[k, 1] - x[g, k])
    wov[g, face] = ov
    if ov <= 0.0:
        wfs[g, face, 0] = 0.0
        wfs[g, face, 1] = 0.0
        wfs[g, face, 2] = 0.0
        wfn[g, face] = 0.0
        return 0
    sign = -1.0 if s == 0 else 1.0  # the normal from the grain to the wall is sign * e_k
    nx = sign if k == 0 else 0.0
    ny = sign if k == 1 else 0.0
    nz = sign if k == 2 else 0.0
    kn = wall_stiffness(mp[E_], r[g], d)
    ks = mp[RATIO_] * kn
    a = r[g] - 0.5 * ov
    # velocity of the wall's contact point relative to the grain's: wall (inward speed) - grain - w x (a n)
    uw = -sign * wvel[k, s]
    cx, cy, cz = _cross(w[g, 0], w[g, 1], w[g, 2], a * nx, a * ny, a * nz)
    ux = uw * abs(nx) - v[g, 0] - cx
    uy = uw * abs(ny) - v[g, 1] - cy
    uz = uw * abs(nz) - cz
    if d == 3:
        uz -= v[g, 2]
    fx, fy, fz, un = _shear_step(wfs[g, face, 0], wfs[g, face, 1], wfs[g, face, 2], ux, uy, uz, nx, ny, nz,
                                 w[g, 0], w[g, 1], w[g, 2], ks, dt)
    fel = kn * ov
    fnv = fel
    if mp[ZETA_] > 0.0:
        fnv -= 2.0 * mp[ZETA_] * np.sqrt(mass[g] * kn) * un
    fx, fy, fz = _coulomb(fx, fy, fz, mp[WMU_] * fel)
    wfs[g, face, 0] = fx
    wfs[g, face, 1] = fy
    wfs[g, face, 2] = fz
    wfn[g, face] = fnv
    # force on the grain: -(fn n + fs), at lever a n
    gx = -(fnv * nx + fx)
    gy = -(fnv * ny + fy)
    gz = -(fnv * nz + fz)
    f[g, 0] = f[g, 0] + gx
    f[g, 1] = f[g, 1] + gy
    if d == 3:
        f[g, 2] = f[g, 2] + gz
    qx, qy, qz = _cross(a * nx, a * ny, a * nz, gx, gy, gz)
    t[g, 0] = t[g, 0] + qx
    t[g, 1] = t[g, 1] + qy
    t[g, 2] = t[g, 2] + qz
    return 1 if ov > r[g] else 0
