"""Steps 1-4: the gas-wetted fraction, force direction, move size and the overlap rule."""

import numpy as np
import pytest

from poregas.coupled import apply_moves, gas_forces, surface_normals
from poregas.levelset.grid import Grid
from poregas.packing.box import Box


def _disk_phi(grid, centre, radius, phi_fluid):
    x, y = grid.coords()
    psi = radius - np.hypot(x - centre[0], y - centre[1])
    return np.maximum(phi_fluid(x, y), psi)


@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0])
def test_half_wetted_disk_moves_by_c_along_the_gas_outward_normal(angle):
    # gas on one side of a plane through the centre: r = 1/2 to one quadrature point (1/M), so
    # 4 r (1 - r) = 1 - (2r - 1)^2 >= 1 - 4/M^2 and |s| = C to 1e-3; the direction is the plane's normal
    g = Grid(shape=(100, 100), dx=0.04)
    c, R, C = np.array([2.0, 2.0]), 1.0, 0.05
    n = np.array([np.cos(angle), np.sin(angle)])
    phi = _disk_phi(g, c, R, lambda x, y: (x - c[0]) * n[0] + (y - c[1]) * n[1])  # gas where (x - c).n < 0
    f = gas_forces(phi, g, c[None], np.array([R]), C)
    assert abs(f.wetted_fraction[0] - 0.5) <= 2.0 / 64
    assert np.linalg.norm(f.displacement[0]) == pytest.approx(C, rel=1e-3)
    assert f.direction[0] @ n > 0.9995  # within 1.8 degrees of the normal
    # the force integral of a half circle is its chord: 2 R along n
    assert np.linalg.norm(f.force[0]) == pytest.approx(2.0 * R, rel=0.02)


def test_half_wetted_sphere_moves_by_c_along_the_gas_outward_normal():
    g = Grid(shape=(40, 40, 40), dx=0.1)
    c, R, C = np.array([2.0, 2.0, 2.0]), 1.0, 0.05
    x, y, z = g.coords()
    psi = R - np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2)
    phi = np.maximum(z - c[2], psi)
    f = gas_forces(phi, g, c[None], np.array([R]), C)
    assert abs(f.wetted_fraction[0] - 0.5) < 0.01
    assert np.linalg.norm(f.displacement[0]) == pytest.approx(C, rel=1e-3)
    assert f.direction[0] @ [0, 0, 1] > 0.999
    assert np.linalg.norm(f.force[0]) == pytest.approx(np.pi * R**2, rel=0.02)  # projected area


@pytest.mark.parametrize("fluid, r", [(lambda x, y: np.ones_like(x), 0.0), (lambda x, y: -np.ones_like(x), 1.0)])
def test_fully_wetted_or_dry_disk_does_not_move(fluid, r):
    g = Grid(shape=(100, 100), dx=0.04)
    c = np.array([2.0, 2.0])
    phi = _disk_phi(g, c, 1.0, fluid)
    f = gas_forces(phi, g, c[None], np.array([1.0]), 0.1)
    assert f.wetted_fraction[0] == r
    assert np.all(f.displacement == 0)
    x, moved = apply_moves(c[None], np.array([1.0]), f.displacement, Box([4.0, 4.0], periodic=False))
    assert not moved.any() and np.array_equal(x, c[None])


def test_overlap_rule_stops_a_move_that_brings_centres_below_0_8_of_the_radii_sum():
    box = Box([10.0, 10.0], periodic=False)
    x = np.array([[2.0, 5.0], [4.1, 5.0]])
    r = np.array([1.0, 1.0])
    ok = np.array([[0.49, 0.0], [0.0, 0.0]])  # distance 1.61 >= 1.6
    bad = np.array([[0.51, 0.0], [0.0, 0.0]])  # 1.59 < 1.6
    x1, m1 = apply_moves(x, r, ok, box)
    x2, m2 = apply_moves(x, r, bad, box)
    assert m1.tolist() == [True, False] and x1[0, 0] == pytest.approx(2.49)
    assert m2.tolist() == [False, False] and np.array_equal(x2, x)


def test_overlap_rule_uses_the_minimum_image_on_periodic_axes():
    box = Box([10.0, 10.0], periodic=True)
    x = np.array([[0.5, 5.0], [8.7, 5.0]])  # 1.8 apart through the face
    _, moved = apply_moves(x, np.ones(2), np.array([[-0.3, 0.0], [0.0, 0.0]]), box)
    assert not moved.any()


def test_surface_normals_are_unit_and_sum_to_nearly_zero():
    for dim, m in ((2, 64), (3, 2000)):
        n = surface_normals(dim, m)
        assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
        assert np.linalg.norm(n.mean(axis=0)) < 1e-3
