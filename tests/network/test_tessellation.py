"""Periodic Delaunay and regular tessellations: emptiness, uniqueness, tiling, degeneracy."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from poregas.network.geometry import tetra_volume
from poregas.network.tessellation import TessellationError, _codes, _sphere_centres, finite_cells, periodic_cells
from poregas.network.topology import _canonical


def _all_images(pack):
    L = pack.box.lengths
    shifts = np.array(list(itertools.product((-1, 0, 1), repeat=3)))
    pts = (pack.centers[None, :, :] + shifts[:, None, :] * L).reshape(-1, 3)
    rad = np.tile(pack.radii, len(shifts))
    return pts, rad


@pytest.fixture(scope="module")
def small_poly(make_pack, seed):
    return make_pack(80, std=0.5, seed=seed(5))


def test_periodic_delaunay_cells_have_empty_circumspheres(small_poly):
    cells = periodic_cells(small_poly.centers, small_poly.radii, small_poly.box.lengths)
    centre, r2 = _sphere_centres(cells.positions, None)
    pts, _ = _all_images(small_poly)
    d2 = ((centre[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
    # no centre of any image lies strictly inside any circumsphere
    assert np.all(d2 >= r2[:, None] * (1 - 1e-9))


def test_periodic_regular_cells_have_empty_orthospheres(small_poly):
    cells = periodic_cells(small_poly.centers, small_poly.radii, small_poly.box.lengths, regular=True)
    centre, p2 = _sphere_centres(cells.positions, small_poly.radii[cells.grains])
    pts, rad = _all_images(small_poly)
    power = ((centre[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2) - rad[None, :] ** 2
    # every weighted point has power >= the cell's own (orthogonal) power
    assert np.all(power >= p2[:, None] - 1e-9 * np.abs(p2).max())


@pytest.mark.parametrize("regular", [False, True])
def test_periodic_cells_tile_the_box_once(small_poly, regular):
    cells = periodic_cells(small_poly.centers, small_poly.radii, small_poly.box.lengths, regular=regular)
    assert tetra_volume(cells.positions).sum() == pytest.approx(small_poly.box.volume, rel=1e-12)
    key, _, _ = _canonical(cells.grains, cells.shifts)
    assert len(np.unique(key, axis=0)) == len(key), "a cell is kept in two images"
    # each cell is expressed in the image whose centroid lies in the box
    c = cells.positions.mean(axis=1)
    assert np.all((c >= -1e-9) & (c < small_poly.box.lengths + 1e-9))
    # vertex positions are the grain centres in the recorded images
    L = small_poly.box.lengths
    np.testing.assert_allclose(cells.positions, small_poly.centers[cells.grains] + cells.shifts * L, atol=1e-9)


def test_regular_equals_delaunay_for_equal_radii(make_pack, seed):
    pack = make_pack(60, seed=seed(9))
    a = periodic_cells(pack.centers, pack.radii, pack.box.lengths)
    b = periodic_cells(pack.centers, pack.radii, pack.box.lengths, regular=True)
    ka, _, _ = _canonical(a.grains, a.shifts)
    kb, _, _ = _canonical(b.grains, b.shifts)
    assert {tuple(k) for k in ka} == {tuple(k) for k in kb}


def test_thin_initial_shell_is_widened_until_proven():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 3, (6, 3))
    cells = periodic_cells(x, np.full(6, 0.3), np.array([3.0, 3.0, 3.0]), margin=0.05)
    assert cells.margin > 0.05
    assert tetra_volume(cells.positions).sum() == pytest.approx(27.0, rel=1e-12)


def test_exact_lattice_is_refused_with_a_hint():
    g = np.stack(np.meshgrid(*[np.arange(4)] * 3, indexing="ij"), -1).reshape(-1, 3) * 2.0 + 0.5
    with pytest.raises(TessellationError, match="jitter"):
        periodic_cells(g, np.full(len(g), 0.9), np.array([8.0, 8.0, 8.0]))


def test_too_few_grains_are_refused():
    with pytest.raises(TessellationError, match="at least 4"):
        periodic_cells(np.zeros((3, 3)), np.ones(3), np.array([5.0, 5.0, 5.0]))


def test_finite_cells_keep_centroids_in_the_box_and_find_outside_neighbours():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 10, (300, 3))
    bounds = np.array([[2.0, 8.0], [2.0, 8.0], [2.0, 8.0]])
    cells = finite_cells(x, np.full(300, 0.2), np.arange(300), np.zeros((300, 3), int), bounds)
    c = cells.positions.mean(axis=1)
    assert np.all((c >= 2.0) & (c <= 8.0))
    boundary = cells.neighbors < 0
    ext = cells.exterior[boundary]
    assert np.all(np.isfinite(ext))
    assert np.all(np.any((ext < 2.0) | (ext > 8.0), axis=1)), "exterior points must lie outside the box"
    assert np.all(np.isnan(cells.exterior[~boundary]))


def test_codes_sort_like_grain_then_image():
    g = np.array([0, 0, 1, 1])
    s = np.array([[1, 0, 0], [-1, 1, 1], [-1, -1, -1], [0, 0, 0]])
    c = _codes(g, s, 1)
    assert list(np.argsort(c)) == [1, 0, 2, 3]
