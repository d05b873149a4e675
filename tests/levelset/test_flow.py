"""The Eq. 2 kernel (``phi_t + (a - b kappa) |grad phi| = 0``) against exact rates, one Euler step."""

import numpy as np
import pytest

from poregas.levelset import _kernels
from poregas.levelset.grid import as3d


def _rate(phi, dx, a, b, cells):
    """``(phi - phi_new) / dt`` after one step on ``cells`` (flat indices): the kernel's ``(a - b kappa)|grad phi|``."""
    p3 = np.ascontiguousarray(as3d(phi))
    psi = np.full(p3.shape, -1e9)  # no grain
    band = np.sort(cells).astype(np.int64)
    coords = np.stack(np.unravel_index(band, p3.shape), axis=1).astype(np.int32)
    dt = 1e-6
    before = p3.ravel()[band].copy()
    _kernels.evolve(p3, psi, band, coords, a, b, dx, dt, 1, 1.0 / dx, np.empty(band.size))
    return band, (before - p3.ravel()[band]) / dt


def _near_face(shape, band, reach=2):
    """Which of the flat indices ``band`` lie within ``reach`` cells of a box face (the mirrored stencils)."""
    ijk = np.unravel_index(band, shape)
    return np.any([(c < reach) | (c >= n - reach) for c, n in zip(ijk, shape) if n > 1], axis=0)


@pytest.mark.parametrize("dim", [2, 3])
def test_curvature_term_moves_a_circle_or_sphere_at_its_exact_curvature_inside_and_at_the_faces(dim):
    # the centre lies on the x = 0 face, so the mirror ghost cells there are exact images
    n, dx, R = (160, 40)[dim - 2], (1 / 160, 1 / 40)[dim - 2], 0.4
    x = (np.arange(n) + 0.5) * dx
    grids = np.meshgrid(*([x] + [x - 0.5] * (dim - 1)), indexing="ij")
    r = np.sqrt(sum(g**2 for g in grids))
    phi = r - R
    band = np.flatnonzero((np.abs(phi) < 2.5 * dx).ravel())
    band, rate = _rate(phi, dx, 0.0, 1.0, band)
    exact = -(dim - 1) / r.ravel()[band]  # (a - b kappa)|grad phi| with kappa = (d - 1)/r, |grad phi| = 1
    face = _near_face(phi.shape, band)
    assert face.sum() > 10 and (~face).sum() > 100
    err = np.abs(rate - exact) / np.abs(exact)
    # measured (second order in dx / r): 2-D 6.6e-5 inside and at the faces (r >= 64 dx);
    # 3-D 1.8e-3 inside, 1.4e-3 at the faces (r >= 16 dx)
    tol = (1e-4, 2.5e-3)[dim - 2]
    assert err[~face].max() < tol
    assert err[face].max() < tol


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("a", [1.7, -0.6])
def test_upwind_term_moves_a_tilted_plane_at_its_speed_exactly(dim, a):
    n, dx = 24, 0.1
    x = (np.arange(n) + 0.5) * dx
    grids = np.meshgrid(*([x] * dim), indexing="ij")
    normal = np.array([0.36, -0.48, 0.8])[:dim]
    normal /= np.linalg.norm(normal)
    phi = sum(c * (g - 1.2) for c, g in zip(normal, grids))
    band = np.flatnonzero((np.abs(phi) < 2.5 * dx).ravel())
    band, rate = _rate(phi, dx, a, 1.0, band)
    inside = ~_near_face(phi.shape, band)
    # ENO2 differences are exact on a linear field and a plane has no curvature: the rate is a
    np.testing.assert_allclose(rate[inside], a, rtol=1e-6)
