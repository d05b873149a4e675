"""Eq. 2 in the narrow band: ``phi_t + (a - b kappa) |grad phi| = 0``."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .stencil import _clamp, _minmod_select, _on_interface


@njit(cache=True, inline="always")
def _eno_axis(vm2, vm1, v0, vp1, vp2, upwind_plus, inv):
    """Godunov/ENO2 squared-gradient part, central first and second derivative from five values on a line.

    ``upwind_plus``: the speed ``a`` is >= 0 (the front moves towards +phi).
    """
    dm2 = v0 - 2.0 * vm1 + vm2
    d0 = vp1 - 2.0 * v0 + vm1
    dp2 = vp2 - 2.0 * vp1 + v0
    dminus = (v0 - vm1 + 0.5 * _minmod_select(dm2, d0)) * inv
    dplus = (vp1 - v0 - 0.5 * _minmod_select(d0, dp2)) * inv
    if upwind_plus:
        lo = max(dminus, 0.0)
        hi = min(dplus, 0.0)
    else:
        lo = min(dminus, 0.0)
        hi = max(dplus, 0.0)
    return max(lo * lo, hi * hi), 0.5 * (vp1 - vm1) * inv, d0 * inv * inv


@njit(cache=True, inline="always")
def _axis_terms(pf, c, stride, p, n, upwind_plus, inv):
    """:func:`_eno_axis` along one axis at a cell near a face (mirror ghost cells); zeros if ``n == 1``."""
    if n == 1:
        return 0.0, 0.0, 0.0
    return _eno_axis(pf[c + (_clamp(p - 2, n) - p) * stride], pf[c + (_clamp(p - 1, n) - p) * stride], pf[c],
                     pf[c + (_clamp(p + 1, n) - p) * stride], pf[c + (_clamp(p + 2, n) - p) * stride],
                     upwind_plus, inv)


@njit(cache=True, inline="always")
def _mixed(pf, c, sa, sb, pa, na, pb, nb_, q4):
    """Central mixed second derivative over two axes near a face (mirror ghost cells); ``q4 = 1 / (4 dx^2)``."""
    if na == 1 or nb_ == 1:
        return 0.0
    ap = (_clamp(pa + 1, na) - pa) * sa
    am = (_clamp(pa - 1, na) - pa) * sa
    bp = (_clamp(pb + 1, nb_) - pb) * sb
    bm = (_clamp(pb - 1, nb_) - pb) * sb
    return q4 * (pf[c + ap + bp] - pf[c + ap + bm] - pf[c + am + bp] + pf[c + am + bm])


@njit(cache=True, inline="always")
def _rate(pf, c, i, j, k, nx, ny, nz, a, b, inv, kcap):
    """``(a - b kappa) |grad phi|`` at cell c: Godunov/ENO2 for ``a``, central differences for kappa.

    Cells two or more cells from every face read their stencil at fixed
    offsets (no ghost cells, no branches but the upwind choice); the others
    take the same stencil with mirrored values at the faces.
    """
    sx = ny * nz
    up = a >= 0.0
    inv2 = inv * inv
    q4 = 0.25 * inv2
    flat = nz == 1
    if 2 <= i < nx - 2 and 2 <= j < ny - 2 and (flat or 2 <= k < nz - 2):
        g0, px, xx = _eno_axis(pf[c - 2 * sx], pf[c - sx], pf[c], pf[c + sx], pf[c + 2 * sx], up, inv)
        g1, py, yy = _eno_axis(pf[c - 2 * nz], pf[c - nz], pf[c], pf[c + nz], pf[c + 2 * nz], up, inv)
        dxy = q4 * (pf[c + sx + nz] - pf[c + sx - nz] - pf[c - sx + nz] + pf[c - sx - nz])
        if flat:  # runtime zeros, as on the face path: the same arithmetic in 2-D as in 3-D
            g2 = pz = zz = dxz = dyz = 0.0
        else:
            g2, pz, zz = _eno_axis(pf[c - 2], pf[c - 1], pf[c], pf[c + 1], pf[c + 2], up, inv)
            dxz = q4 * (pf[c + sx + 1] - pf[c + sx - 1] - pf[c - sx + 1] + pf[c - sx - 1])
            dyz = q4 * (pf[c + nz + 1] - pf[c + nz - 1] - pf[c - nz + 1] + pf[c - nz - 1])
    else:
        g0, px, xx = _axis_terms(pf, c, sx, i, nx, up, inv)
        g1, py, yy = _axis_terms(pf, c, nz, j, ny, up, inv)
        g2, pz, zz = _axis_terms(pf, c, 1, k, nz, up, inv)
        dxy = _mixed(pf, c, sx, nz, i, nx, j, ny, q4)
        dxz = _mixed(pf, c, sx, 1, i, nx, k, nz, q4)
        dyz = _mixed(pf, c, nz, 1, j, ny, k, nz, q4)
    gc2 = px * px + py * py + pz * pz
    curv = 0.0
    if gc2 > 1e-12:
        num = (xx * (py * py + pz * pz) + yy * (px * px + pz * pz) + zz * (px * px + py * py)
               - 2.0 * (px * py * dxy + px * pz * dxz + py * pz * dyz))
        gc = np.sqrt(gc2)
        kap = min(max(num / (gc2 * gc), -kcap), kcap)
        curv = b * kap * gc
    return a * np.sqrt(g0 + g1 + g2) - curv


@njit(cache=True, parallel=True, fastmath=True)
def _euler_step(pf, band, coords, nx, ny, nz, a, b, dx, dt, kcap, work):
    """``work[q]``: phi at band cell q after one explicit Euler step (both cores)."""
    inv = 1.0 / dx
    for q in prange(band.size):
        c = band[q]
        work[q] = pf[c] - dt * _rate(pf, c, coords[q, 0], coords[q, 1], coords[q, 2], nx, ny, nz, a, b, inv, kcap)


@njit(cache=True, parallel=True)
def _store(pf, sf, band, work):
    """``phi = max(work, psi)`` on the band cells (a separate loop: the step reads neighbours)."""
    for q in prange(band.size):
        c = band[q]
        v = work[q]
        s = sf[c]
        pf[c] = v if v > s else s


@njit(cache=True)
def evolve(phi, psi, band, coords, a, b, dx, dt, n_iter, kcap, work):
    """``n_iter`` explicit Euler steps of Eq. 2 on the cells ``band``.

    Godunov upwinding of ``a |grad phi|`` with ENO2 one-sided differences,
    central differences for ``b kappa |grad phi|`` (kappa capped at ``kcap``),
    mirror (zero-gradient) ghost cells at the box faces, then the grain
    constraint ``phi = max(phi, psi)``. ``coords`` holds the ``(i, j, k)`` of
    each band cell; ``work`` has at least ``band.size`` entries. Each step is a
    Jacobi update spread over the cores, so the result does not depend on the
    number of threads.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sf = psi.ravel()
    for _ in range(n_iter):
        _euler_step(pf, band, coords, nx, ny, nz, a, b, dx, dt, kcap, work)
        _store(pf, sf, band, work)


@njit(cache=True, parallel=True)
def _mark_band(pf, sf, af, band_all, limit, grain_depth, mark, nx, ny, nz):
    for qq in prange(band_all.size):
        c = band_all[np.int64(qq)]
        if not (af[c] and sf[c] < grain_depth):
            continue
        if abs(pf[c]) < limit:
            mark[c] = 1
            continue
        if _on_interface(pf, c, nx, ny, nz, pf[c] < 0.0):
            mark[c] = 1


@njit(cache=True)
def build_band(phi, psi, band_all, active, limit, grain_depth, mark):
    """Cells of ``band_all`` with ``|phi| < limit`` or a face neighbour of the other sign, ``psi < grain_depth``
    and the ``active`` flag.

    An interface cell always evolves: one whose value the front outran (a cell at
    the band's edge that the interface reached within one rebuild interval) would
    otherwise keep its sign for good and wall the phase behind it off.

    Returns the flat indices in grid order (for memory locality) and their
    ``(i, j, k)`` as int32 rows. ``mark`` is an all-zero uint8 scratch of the
    grid's size, left so.
    """
    nx, ny, nz = phi.shape
    mf = mark.ravel()
    _mark_band(phi.ravel(), psi.ravel(), active.ravel(), band_all, limit, grain_depth, mf, nx, ny, nz)
    band = np.flatnonzero(mf)
    m = band.size
    coords = np.empty((m, 3), np.int32)
    for q in range(m):
        c = band[q]
        mf[c] = 0
        coords[q, 0] = c // (ny * nz)
        coords[q, 1] = (c // nz) % ny
        coords[q, 2] = c % nz
    return band, coords
