"""Pendular-ring geometry: closed forms against direct quadrature, inversion, bridge rupture."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from poregas.analysis.rings import BETA_MAX, pendular_ring, ring_geometry, ring_tables


def _quadrature(beta: float, d: float) -> tuple[float, float, float]:
    """Volume and area of the ring by numerical integration of its meridian (independent of the closed forms)."""
    r1 = (1 + d) / np.cos(beta) - 1
    rho_c = (1 + d) * np.tan(beta)
    z0 = r1 * np.cos(beta)
    meniscus = lambda z: rho_c - np.sqrt(r1**2 - z**2)  # noqa: E731
    sphere = lambda z: np.sqrt(np.maximum(1 - (abs(z) - (1 + d)) ** 2, 0.0))  # noqa: E731 (either sphere)
    vol = quad(lambda z: np.pi * (meniscus(z) ** 2 - sphere(z) ** 2 * (abs(z) >= d)), -z0, z0, points=[-d, d], limit=200)[0]
    # area of revolution: 2 pi rho ds along the meridian circle
    area = quad(lambda z: 2 * np.pi * meniscus(z) * r1 / np.sqrt(r1**2 - z**2), -z0, z0, limit=200)[0]
    r2 = rho_c - r1
    return 1 / r1 - 1 / r2, vol, area


@pytest.mark.parametrize("beta", [0.05, 0.2, 0.4, np.pi / 6])
@pytest.mark.parametrize("d", [0.0, 0.01, 0.05])
def test_ring_volume_and_area_match_quadrature(beta, d):
    kq, vq, aq = _quadrature(beta, d)
    k, v, a = ring_geometry(np.array(beta), d)
    assert k == pytest.approx(kq, rel=1e-12)
    assert v == pytest.approx(vq, rel=1e-7)
    assert a == pytest.approx(aq, rel=1e-7)


def test_small_touching_ring_has_the_textbook_asymptotes():
    # beta -> 0: kappa R -> 2 / beta^2, V / R^3 -> pi beta^4 / 2
    b = 1e-3
    k, v, _ = ring_geometry(np.array(b), 0.0)
    assert k * b**2 / 2 == pytest.approx(1.0, rel=2e-3)
    assert v / (np.pi * b**4 / 2) == pytest.approx(1.0, rel=2e-3)


def test_tables_invert_the_curvature_and_cap_the_filling_angle():
    betas = np.array([0.05, 0.2, 0.45])
    k, v, a = ring_geometry(betas, 0.0)
    tv, ta = ring_tables(k, np.array([0.0]))
    np.testing.assert_allclose(tv[0], v, rtol=1e-4)
    np.testing.assert_allclose(ta[0], a, rtol=1e-4)
    kc, vc, _ = ring_geometry(np.array(BETA_MAX), 0.0)
    low, _ = ring_tables(np.array([0.5 * kc]), np.array([0.0]))
    assert low[0, 0] == pytest.approx(vc)


def test_bridge_across_a_gap_snaps_above_its_largest_curvature():
    beta = np.geomspace(1e-3, 0.5, 2000)
    d = 0.05
    r1 = (1 + d) / np.cos(beta) - 1
    neck = (1 + d) * np.tan(beta) - r1
    k, _, _ = ring_geometry(beta, d)
    kmax = k[neck > 0].max()
    v, _ = ring_tables(np.array([0.98 * kmax, 1.02 * kmax]), np.array([d]))
    assert v[0, 0] > 0 and v[0, 1] == 0


def test_unequal_grains_use_the_harmonic_mean_radius():
    v1, a1 = pendular_ring(5.0, np.array([1.0]), np.array([1.0]), np.array([0.0]))
    v2, a2 = pendular_ring(5.0 / 2, np.array([1.0]), np.array([3.0]), np.array([0.0]))  # R_h = 1.5 -> kappa R_h = 3.75
    v3, _ = pendular_ring(3.75, np.array([1.0]), np.array([1.0]), np.array([0.0]))
    assert v2[0] == pytest.approx(v3[0] * 1.5**3, rel=1e-9)
    assert v1[0] > 0 and a1[0] > 0
