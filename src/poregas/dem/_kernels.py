"""Numba kernels of the DEM: one record interval of time steps (forces, walls, cell, bonds, integration).

Private: :mod:`poregas.dem.simulation` validates every input and documents the
model; this module only implements it (the contact law itself is in
:mod:`poregas.dem._kernels_contact`). Layout shared with the wrapper:

* grains: ``x (n, d)`` positions, ``v (n, d)`` velocities (on periodic axes the
  fluctuation about the cell's affine field), ``w (n, 3)`` angular velocities
  (2D: only ``w[:, 2]``), ``f (n, d)`` / ``t (n, 3)`` the force and torque of the
  current time (velocity Verlet keeps them), ``r``, ``inv_m``, ``inv_i``,
  ``held`` (fixed or driven: velocity kept), ``ext (n, d)`` an external force.
* pairs (sorted by ``(i, j)``, ``i < j``): ``pint (m, 3)`` = ``i, j, bond``
  (bond index or -1) and ``pflt (m, NPF)`` = shear force on ``j`` (0:3),
  unit normal ``i -> j`` (3:6), rolling moment on ``j`` (6:9), normal force
  (9, compression positive, negative only in a bond in tension) and overlap
  (10, negative = gap).
* walls, per axis ``k`` and side ``s`` (0 lower, 1 upper), face ``2 k + s``:
  ``wmode`` 0 fixed / 1 prescribed inward velocity / 2 servo to ``wtarget``;
  ``wpos`` plane positions, ``wvel`` inward velocities, ``wforce`` summed
  normal force, ``wstiff`` summed normal stiffness; per grain and face the
  shear force on the wall ``wfs (n, 2d, 3)``, normal force ``wfn`` and
  overlap ``wov``.
* cell, per periodic axis: ``cmode`` 0 fixed / 1 strain rate / 2 servo to
  ``ctarget`` (compressive true strain rate ``crate``, so ``dL/dt = -crate L``).

The pair pass writes per-pair rows (prange over pairs), then each grain sums
its rows in pair order over a grain -> pairs CSR built at each rebuild (prange
over grains): Jacobi-style, so the bytes do not depend on the number of
threads. Each pass is compiled twice, with prange and as a plain loop (no
threading layer; the form for one thread); both give the same bytes. (A serial
scatter of the pair forces into the grains was measured 2.5x slower on one
thread than rows + gather: 0.7 against 1.6-1.9 M particle-steps/s CPU at 10,000
spheres.)
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..packing._kernels import build_pairs, minimum_image, wrap
from ._kernels_contact import ALPHA_, E_, RATIO_, _pair, _wall, pair_stiffness, wall_stiffness
from ._kernels_contact import MU_, NPF, WMU_  # noqa: F401  (pflt's width, the friction slots of mp: the wrapper's)


#: status codes of :func:`run_steps`
OK = 0
NONFINITE = 1
OVERLAP = 2
OUTSIDE = 3


def _pairs_py(x, v, w, r, mass, pint, pflt, lengths, periodic, drate, mp, dt, bstate, bfloat, step, time,
              rows, off, ent, f, t):
    """All pairs into per-pair ``rows`` (prange), then per grain the sum over its pairs in pair order."""
    n, d = x.shape
    m = pint.shape[0]
    nbad = 0
    for p in prange(m):
        fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz, bad = _pair(p, x, v, w, r, mass, pint, pflt, lengths, periodic,
                                                              drate, mp, dt, bstate, bfloat, step, time)
        nbad += bad
        rows[p, 0] = fx
        rows[p, 1] = fy
        rows[p, 2] = fz
        rows[p, 3] = tix
        rows[p, 4] = tiy
        rows[p, 5] = tiz
        rows[p, 6] = tjx
        rows[p, 7] = tjy
        rows[p, 8] = tjz
    for g in prange(n):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        ax = 0.0
        ay = 0.0
        az = 0.0
        for e in range(off[g], off[g + 1]):
            q = ent[e]
            p = q >> 1
            if q & 1:
                sx = sx + rows[p, 0]
                sy = sy + rows[p, 1]
                sz = sz + rows[p, 2]
                ax = ax + rows[p, 6]
                ay = ay + rows[p, 7]
                az = az + rows[p, 8]
            else:
                sx = sx - rows[p, 0]
                sy = sy - rows[p, 1]
                sz = sz - rows[p, 2]
                ax = ax + rows[p, 3]
                ay = ay + rows[p, 4]
                az = az + rows[p, 5]
        f[g, 0] = sx
        f[g, 1] = sy
        if d == 3:
            f[g, 2] = sz
        t[g, 0] = ax
        t[g, 1] = ay
        t[g, 2] = az
    return nbad



@njit(cache=True, inline="always")
def _finish_grain(g, x, v, w, r, mass, inv_m, inv_i, held, ext, grav, mp, dt, half, periodic, wpos, wvel, wfs,
                  wfn, wov, f, t, has_walls):
    """Walls, gravity, external force, local damping and the closing half kick of grain ``g``; returns bad."""
    d = x.shape[1]
    bad = 0
    if has_walls:
        for k in range(d):
            if not periodic[k]:
                bad += _wall(g, k, 0, 2 * k, x, v, w, r, mass, mp, dt, wpos, wvel, wfs, wfn, wov, f, t)
                bad += _wall(g, k, 1, 2 * k + 1, x, v, w, r, mass, mp, dt, wpos, wvel, wfs, wfn, wov, f, t)
    for k in range(d):
        f[g, k] = f[g, k] + mass[g] * grav[k] + ext[g, k]
    alpha = mp[ALPHA_]
    if alpha > 0.0:
        for k in range(d):
            fk = f[g, k]
            vk = v[g, k] + half * fk * inv_m[g]
            if vk > 0.0:  # F - alpha |F| sign(v)
                f[g, k] = fk - alpha * abs(fk)
            elif vk < 0.0:
                f[g, k] = fk + alpha * abs(fk)
        for k in range(3):
            tk = t[g, k]
            wk = w[g, k] + half * tk * inv_i[g]
            if wk > 0.0:
                t[g, k] = tk - alpha * abs(tk)
            elif wk < 0.0:
                t[g, k] = tk + alpha * abs(tk)
    if not held[g]:
        for k in range(d):
            v[g, k] += half * f[g, k] * inv_m[g]
        for k in range(3):
            w[g, k] += half * t[g, k] * inv_i[g]
    for k in range(d):
        if not np.isfinite(x[g, k]) or not np.isfinite(v[g, k]):
            bad += 1_000_000
    return bad


def _grains_py(x, v, w, r, mass, inv_m, inv_i, held, ext, grav, mp, dt, half, periodic, wpos, wvel, wfs, wfn, wov,
               f, t, has_walls):
    """Walls, body forces, damping and the closing half kick of every grain (prange); returns the bad count."""
    nbad = 0
    for g in prange(x.shape[0]):
        nbad += _finish_grain(g, x, v, w, r, mass, inv_m, inv_i, held, ext, grav, mp, dt, half, periodic, wpos, wvel,
                              wfs, wfn, wov, f, t, has_walls)
    return nbad


# One body, two compilations: with threads (prange) and without (a plain loop, no threading layer). The rows and
# the per-grain sums in pair order are the same arithmetic in both, so the bytes are the same.
_pairs_parallel = njit(cache=True, parallel=True)(_pairs_py)
_pairs_serial = njit(cache=True)(_pairs_py)
_grains_parallel = njit(cache=True, parallel=True)(_grains_py)
_grains_serial = njit(cache=True)(_grains_py)


@njit(cache=True)
def _drift(x, v, w, f, t, inv_m, inv_i, held, dt, lengths, periodic, origin, scale, xref, half2):
    """Opening half kick and drift (and the affine map of the cell by ``scale``); returns True if a rebuild is due."""
    n, d = x.shape
    half = 0.5 * dt
    moved = False
    for g in range(n):
        if not held[g]:
            for k in range(d):
                v[g, k] += half * f[g, k] * inv_m[g]
            for k in range(3):
                w[g, k] += half * t[g, k] * inv_i[g]
        s = 0.0
        for k in range(d):
            xk = x[g, k] + dt * v[g, k]
            if periodic[k] and scale[k] != 1.0:
                xk = origin[k] + (xk - origin[k]) * scale[k]
            x[g, k] = xk
            e = minimum_image(xk - xref[g, k], lengths[k], periodic[k])
            s += e * e
        if s > half2:
            moved = True
    return moved


@njit(cache=True)
def grain_csr(pint, n):
    """Grain -> pairs CSR: ``off (n + 1)`` and ``ent`` (``2 p`` for side i, ``2 p + 1`` for side j), pair order."""
    m = pint.shape[0]
    off = np.zeros(n + 1, np.int64)
    for p in range(m):
        off[pint[p, 0] + 1] += 1
        off[pint[p, 1] + 1] += 1
    for g in range(n):
        off[g + 1] += off[g]
    fill = off[:-1].copy()
    ent = np.empty(2 * m, np.int64)
    for p in range(m):
        i = pint[p, 0]
        j = pint[p, 1]
        ent[fill[i]] = 2 * p
        fill[i] += 1
        ent[fill[j]] = 2 * p + 1
        fill[j] += 1
    return off, ent


@njit(cache=True)
def rebuild(x, r, skin, lengths, periodic, origin, pint, pflt, bij, bstate, cap):
    """New pair list: the neighbour-list pairs plus the intact bonds, sorted by ``(i, j)``, history carried over.

    Returns ``(status, pint, pflt, cap)``; status ``-1 - g`` when grain ``g``
    lies outside the walls or is not finite (then the old arrays come back).
    Positions are wrapped into the cell first. O(n + m log m).
    """
    n = x.shape[0]
    wrap(x, lengths, periodic, origin)
    while True:
        ci = np.empty(cap, np.int64)
        cj = np.empty(cap, np.int64)
        mc = build_pairs(x, r, skin, lengths, periodic, origin, ci, cj)
        if mc < 0:
            return mc, pint, pflt, cap
        if mc <= cap:
            break
        cap = int(mc * 1.25) + 64
    nb = bij.shape[0]
    keys = np.empty(mc + nb, np.int64)
    for q in range(mc):
        a = ci[q]
        b = cj[q]
        keys[q] = a * n + b if a < b else b * n + a
    nk = mc
    for q in range(nb):
        if bstate[q, 0] == 1:
            keys[nk] = bij[q, 0] * n + bij[q, 1]
            nk += 1
    keys = np.sort(keys[:nk])
    mu = 0
    for q in range(nk):
        if q == 0 or keys[q] != keys[q - 1]:
            keys[mu] = keys[q]
            mu += 1
    npi = np.empty((mu, 3), np.int64)
    npf = np.zeros((mu, pflt.shape[1]))
    old = 0
    mo = pint.shape[0]
    bq = 0
    for q in range(mu):
        key = keys[q]
        i = key // n
        j = key - i * n
        npi[q, 0] = i
        npi[q, 1] = j
        while bq < nb and bij[bq, 0] * n + bij[bq, 1] < key:
            bq += 1
        npi[q, 2] = bq if (bq < nb and bij[bq, 0] * n + bij[bq, 1] == key) else -1
        while old < mo and pint[old, 0] * n + pint[old, 1] < key:
            old += 1
        if old < mo and pint[old, 0] * n + pint[old, 1] == key:
            for c in range(pflt.shape[1]):
                npf[q, c] = pflt[old, c]
        else:
            npf[q, 10] = -1.0
    return 0, npi, npf, cap


@njit(cache=True)
def _cell_servo(pint, pflt, r, mp, vol, d, periodic, cmode, ctarget, crate, sp, dt, rmean):
    """Next compressive strain rate of each stress-controlled periodic axis from the contact stress (serial)."""
    alpha = sp[0]
    rate_max = sp[2]
    for k in range(d):
        if not periodic[k] or cmode[k] != 2:
            continue
        sig = 0.0
        mod = 0.0
        for p in range(pint.shape[0]):
            ov = pflt[p, 10]
            if ov <= 0.0 and pflt[p, 9] == 0.0:
                continue
            i = pint[p, 0]
            j = pint[p, 1]
            dist = r[i] + r[j] - ov
            nk = pflt[p, 3 + k]
            fk = pflt[p, 9] * nk + pflt[p, k]
            sig += fk * nk * dist
            kn = pair_stiffness(mp[E_], r[i], r[j], d)
            mod += kn * dist * dist * nk * nk * nk * nk
        sig /= vol
        mod = max(mod / vol, wall_stiffness(mp[E_], rmean, d) * 4.0 * rmean * rmean / vol)
        rate = min(max(alpha * (ctarget[k] - sig) / (mod * dt), -rate_max), rate_max)
        if sp[3] != 0.0:  # as the walls: the demand capped, then the memory added
            rate += sp[3] * crate[k]
        crate[k] = rate


@njit(cache=True)
def _wall_servo(wfn, r, mp, d, periodic, wmode, wtarget, wpos, wvel, wforce, wstiff, lengths, sp, dt, rmean):
    """Wall force sums (grain order) and the next inward velocity of each servo wall.

    ``sp = (gain, speed cap, strain-rate cap, memory)``: PFC's servo capped, plus ``memory`` times the last
    velocity (YADE's TriaxialStressController with memory 0.8; :mod:`poregas.dem.control`).
    """
    n = wfn.shape[0]
    for k in range(d):
        if periodic[k]:
            continue
        area = 1.0
        for c in range(d):
            if c != k:
                area *= lengths[c]
        for s in range(2):
            face = 2 * k + s
            ftot = 0.0
            ktot = 0.0
            for g in range(n):
                fn = wfn[g, face]
                if fn != 0.0:
                    ftot += fn
                    ktot += wall_stiffness(mp[E_], r[g], d)
            wforce[k, s] = ftot
            wstiff[k, s] = ktot
            if wmode[k, s] == 2:
                kk = max(ktot, wall_stiffness(mp[E_], rmean, d))
                u = min(max(sp[0] * area * (wtarget[k, s] - ftot / area) / (kk * dt), -sp[1]), sp[1])
                if sp[3] != 0.0:  # YADE's order: the demand capped, then the memory of the last velocity added
                    u += sp[3] * wvel[k, s]
                wvel[k, s] = u


@njit(cache=True)
def run_steps(x, v, w, f, t, r, mass, inv_m, inv_i, held, ext, grav, mp, dt, n_steps, step0, time0,
              lengths, periodic, origin, wmode, wtarget, wpos, wvel, wforce, wstiff, wfs, wfn, wov,
              cmode, ctarget, crate, sp, pint, pflt, xref, skin, bij, bstate, bfloat, parallel, init, cap):
    """``n_steps`` velocity-Verlet time steps (or, with ``init``, only the forces of the current state).

    Every array is updated in place except the pair arrays, which a rebuild
    replaces: returns ``(status, info, done, pint, pflt, cap)``, ``status`` OK
    or the failure (NONFINITE, OVERLAP: a grain passed into another or a wall
    by more than its radius, OUTSIDE: ``info`` is the grain), ``done`` the steps
    completed before it.
    """
    n, d = x.shape
    rmean = r.mean()
    has_walls = False
    for k in range(d):
        if not periodic[k]:
            has_walls = True
            lengths[k] = wpos[k, 1] - wpos[k, 0]
            origin[k] = wpos[k, 0]
    half2 = 0.25 * skin * skin
    scale = np.ones(d)
    drate = np.zeros(3)
    off, ent = grain_csr(pint, n)
    rows = np.empty((pint.shape[0], 9))
    total = 1 if init else n_steps
    for s in range(total):
        step = step0 + s + 1
        time = step * dt
        h = dt
        if init:
            step = step0
            time = time0
            h = 0.0
        rebuild_due = init
        if not init:
            for k in range(d):
                drate[k] = 0.0
                scale[k] = 1.0
                if periodic[k] and cmode[k] != 0:
                    drate[k] = -crate[k]
                    scale[k] = 1.0 + drate[k] * dt
            rebuild_due = _drift(x, v, w, f, t, inv_m, inv_i, held, dt, lengths, periodic, origin, scale, xref,
                                 half2)
            for k in range(d):
                if periodic[k]:
                    lengths[k] *= scale[k]
                else:
                    wpos[k, 0] += dt * wvel[k, 0]
                    wpos[k, 1] -= dt * wvel[k, 1]
                    lengths[k] = wpos[k, 1] - wpos[k, 0]
                    origin[k] = wpos[k, 0]
        if rebuild_due:
            st, pint, pflt, cap = rebuild(x, r, skin, lengths, periodic, origin, pint, pflt, bij, bstate, cap)
            if st < 0:
                return OUTSIDE, -1 - st, s, pint, pflt, cap
            for g in range(n):
                for k in range(d):
                    xref[g, k] = x[g, k]
            off, ent = grain_csr(pint, n)
            rows = np.empty((pint.shape[0], 9))
        if parallel:
            nbad = _pairs_parallel(x, v, w, r, mass, pint, pflt, lengths, periodic, drate, mp, h, bstate, bfloat,
                                   step, time, rows, off, ent, f, t)
            nbad += _grains_parallel(x, v, w, r, mass, inv_m, inv_i, held, ext, grav, mp, h, 0.5 * h, periodic,
                                     wpos, wvel, wfs, wfn, wov, f, t, has_walls)
        else:
            nbad = _pairs_serial(x, v, w, r, mass, pint, pflt, lengths, periodic, drate, mp, h, bstate, bfloat,
                                 step, time, rows, off, ent, f, t)
            nbad += _grains_serial(x, v, w, r, mass, inv_m, inv_i, held, ext, grav, mp, h, 0.5 * h, periodic,
                                   wpos, wvel, wfs, wfn, wov, f, t, has_walls)
        if nbad >= 1_000_000:
            return NONFINITE, 0, s, pint, pflt, cap
        if nbad > 0:
            return OVERLAP, 0, s, pint, pflt, cap
        if has_walls:
            _wall_servo(wfn, r, mp, d, periodic, wmode, wtarget, wpos, wvel, wforce, wstiff, lengths, sp, dt, rmean)
        vol = 1.0
        for k in range(d):
            vol *= lengths[k]
        _cell_servo(pint, pflt, r, mp, vol, d, periodic, cmode, ctarget, crate, sp, dt, rmean)
    return OK, 0, 0 if init else n_steps, pint, pflt, cap


@njit(cache=True)
def energies(v, w, mass, inertia, r, pint, pflt, bstate, wfs, wov, mp):
    """(kinetic translational, kinetic rotational, elastic) energy; serial sums in grain and pair order.

    Elastic: ``kn overlap^2 / 2 + |fs|^2 / (2 ks)`` per touching or bonded pair and grain-wall contact. O(n + m).
    """
    n, d = v.shape
    ekt = 0.0
    ekr = 0.0
    for g in range(n):
        s = 0.0
        for k in range(d):
            s += v[g, k] * v[g, k]
        ekt += 0.5 * mass[g] * s
        s = 0.0
        for k in range(3):
            s += w[g, k] * w[g, k]
        ekr += 0.5 * inertia[g] * s
    el = 0.0
    E = mp[E_]
    ratio = mp[RATIO_]
    for p in range(pint.shape[0]):
        ov = pflt[p, 10]
        i = pint[p, 0]
        j = pint[p, 1]
        b = pint[p, 2]
        if ov > 0.0 or (b >= 0 and bstate[b, 0] == 1):
            kn = pair_stiffness(E, r[i], r[j], d)
            el += 0.5 * kn * ov * ov
            if ratio > 0.0:
                fs2 = pflt[p, 0] ** 2 + pflt[p, 1] ** 2 + pflt[p, 2] ** 2
                el += 0.5 * fs2 / (ratio * kn)
    for g in range(n):
        for face in range(wov.shape[1]):
            ov = wov[g, face]
            if ov > 0.0:
                kn = wall_stiffness(E, r[g], d)
                el += 0.5 * kn * ov * ov
                if ratio > 0.0:
                    fs2 = wfs[g, face, 0] ** 2 + wfs[g, face, 1] ** 2 + wfs[g, face, 2] ** 2
                    el += 0.5 * fs2 / (ratio * kn)
    return ekt, ekr, el
