"""Eq. 2 in the narrow band by second-order Runge-Kutta-Legendre super-time-stepping (RKL2).

Meyer, Balsara & Aslam (2014, J. Comput. Phys. 257, 594): ``s`` evaluations of
the rate reach a super step ``tau = dt_fe (s^2 + s - 2) / 4`` stably for a
parabolic operator whose forward-Euler limit is ``dt_fe``, at second order in
time. Each stage is the Jacobi update of :mod:`.flow` (the same rate, the same
grain constraint), so the result does not depend on the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .flow import _rate


@njit(cache=True)
def rkl2_coefficients(s):
    """``(mu, nu, mu_t, gamma_t)`` of the ``s`` RKL2 stages (index j = 1..s; entry 0 unused).

    ``Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + (1 - mu_j - nu_j) Y_0 + mu_t_j tau L(Y_{j-1}) + gamma_t_j tau L(Y_0)``;
    stage 1 is ``Y_1 = Y_0 + mu_t_1 tau L(Y_0)``.
    """
    bj = np.empty(s + 1)
    for j in range(s + 1):
        bj[j] = 1.0 / 3.0 if j < 3 else (j * j + j - 2.0) / (2.0 * j * (j + 1.0))
    w1 = 4.0 / (s * s + s - 2.0)
    mu = np.zeros(s + 1)
    nu = np.zeros(s + 1)
    mu_t = np.zeros(s + 1)
    gamma_t = np.zeros(s + 1)
    mu_t[1] = bj[1] * w1
    for j in range(2, s + 1):
        mu[j] = (2.0 * j - 1.0) / j * bj[j] / bj[j - 1]
        nu[j] = -(j - 1.0) / j * bj[j] / bj[j - 2]
        mu_t[j] = mu[j] * w1
        gamma_t[j] = -(1.0 - bj[j - 1]) * mu_t[j]
    return mu, nu, mu_t, gamma_t


@njit(cache=True, parallel=True, fastmath=True)
def _first_stage(pf, band, coords, nx, ny, nz, a, b, dx, kcap, ct, y0, l0, work):
    """Stage 1: record ``Y_0`` and ``L(Y_0)`` of each band cell; ``work = Y_0 + ct L(Y_0)``."""
    inv = 1.0 / dx
    for q in prange(band.size):
        c = band[q]
        v = pf[c]
        lv = -_rate(pf, c, coords[q, 0], coords[q, 1], coords[q, 2], nx, ny, nz, a, b, inv, kcap)
        y0[q] = v
        l0[q] = lv
        work[q] = v + ct * lv


@njit(cache=True, parallel=True, fastmath=True)
def _stage(pf, band, coords, nx, ny, nz, a, b, dx, kcap, mu, nu, ct, gt, y0, l0, prev, work):
    """Stage j >= 2 into ``work`` from ``Y_{j-1}`` (in ``pf``), ``Y_{j-2}`` (``prev``), ``Y_0`` and ``L(Y_0)``."""
    inv = 1.0 / dx
    r = 1.0 - mu - nu
    for q in prange(band.size):
        c = band[q]
        lv = -_rate(pf, c, coords[q, 0], coords[q, 1], coords[q, 2], nx, ny, nz, a, b, inv, kcap)
        work[q] = mu * pf[c] + nu * prev[q] + r * y0[q] + ct * lv + gt * l0[q]


@njit(cache=True, parallel=True)
def _store_keep(pf, sf, band, work, prev):
    """``prev = phi`` (``Y_{j-1}``), then ``phi = max(work, psi)`` on the band cells.

    The grain constraint at every stage keeps the explicit scheme's fixed points (a pinned contact line stays
    pinned through the stages); applied only after the last stage, the stages let the gas see through the wall
    (finney75 at dx 0.16: Sw at C = 1.5 0.8907-0.8942 against the Euler steps' 0.8966).
    """
    for q in prange(band.size):
        c = band[q]
        prev[q] = pf[c]
        v = work[q]
        s = sf[c]
        pf[c] = max(s, v)


@njit(cache=True)
def evolve_rkl2(phi, psi, band, coords, a, b, dx, tau, stages, n_super, kcap, scratch):
    """``n_super`` RKL2 super steps of ``tau`` with ``stages`` stages each of Eq. 2 on the cells ``band``.

    The rate is :mod:`.flow`'s (Godunov/ENO2 for ``a``, central curvature capped at ``kcap``, mirror faces) and
    every stage ends with ``phi = max(phi, psi)``. ``scratch`` has at least ``4 * band.size`` entries.
    Cost: ``stages * n_super`` rate sweeps over the band.
    """
    nx, ny, nz = phi.shape
    pf = phi.ravel()
    sf = psi.ravel()
    m = band.size
    y0 = scratch[:m]
    l0 = scratch[m : 2 * m]
    prev = scratch[2 * m : 3 * m]
    work = scratch[3 * m : 4 * m]
    mu, nu, mu_t, gamma_t = rkl2_coefficients(stages)
    for _ in range(n_super):
        _first_stage(pf, band, coords, nx, ny, nz, a, b, dx, kcap, mu_t[1] * tau, y0, l0, work)
        _store_keep(pf, sf, band, work, prev)
        for j in range(2, stages + 1):
            _stage(
                pf,
                band,
                coords,
                nx,
                ny,
                nz,
                a,
                b,
                dx,
                kcap,
                mu[j],
                nu[j],
                mu_t[j] * tau,
                gamma_t[j] * tau,
                y0,
                l0,
                prev,
                work,
            )
            _store_keep(pf, sf, band, work, prev)
