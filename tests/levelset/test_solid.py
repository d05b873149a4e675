import numpy as np
import pytest

from poregas.levelset import Grid, grain_levelset, image_levelset
from poregas.packing.box import Box
from poregas.packing.packing import Packing


def _brute(centers, radii, pts):
    d = np.linalg.norm(pts[:, None, :] - centers[None, :, :], axis=2)
    return (radii[None, :] - d).max(axis=1)


@pytest.mark.parametrize("dim", [2, 3])
def test_finite_pack_matches_a_scan_over_every_grain(dim):
    rng = np.random.default_rng(1)
    n = 12
    centers = rng.uniform(0, 4, (n, dim))
    radii = rng.uniform(0.3, 0.6, n)
    pack = Packing.finite(centers, radii)
    grid = Grid(shape=(24,) * dim, dx=4.0 / 24, origin=(0.0,) * dim)
    psi = grain_levelset(pack, grid)
    pts = np.stack([c.ravel() for c in grid.coords()], axis=1)
    np.testing.assert_allclose(psi.ravel(), _brute(pack.centers, radii, pts), atol=1e-12)


def test_far_cells_get_exact_distances_too():
    pack = Packing.finite([[0.5, 0.5]], [0.25])
    grid = Grid(shape=(80, 80), dx=0.1)          # most cells farther than 2r from the disk
    X, Y = grid.coords()
    psi = grain_levelset(pack, grid)
    np.testing.assert_allclose(psi, 0.25 - np.hypot(X - 0.5, Y - 0.5), atol=1e-12)


def test_periodic_images_reach_across_the_faces():
    box = Box([4.0, 4.0, 4.0], periodic=True)
    pack = Packing(np.array([[0.1, 2.0, 2.0]]), np.array([0.5]), box)
    grid = Grid(shape=(20, 20, 20), dx=0.2)
    psi = grain_levelset(pack, grid)
    X, Y, Z = grid.coords()
    d = np.minimum(np.abs(X - 0.1), 4.0 - np.abs(X - 0.1))
    np.testing.assert_allclose(psi, 0.5 - np.sqrt(d**2 + (Y - 2) ** 2 + (Z - 2) ** 2), atol=1e-12)
    assert psi[-1, 10, 10] > 0          # cell at x = 3.9 lies inside the image of the grain at x = 0.1


def _brute_min_image(pack, pts):
    """max_i (r_i - |x - c_i|) with the minimum image on the box's periodic axes only."""
    d = np.linalg.norm(pack.box.minimum_image(pts[:, None, :] - pack.centers[None, :, :]), axis=2)
    return (pack.radii[None, :] - d).max(axis=1)


@pytest.mark.parametrize("periodic, origin", [([True, False, True], (-1.0, -1.5, 0.5)), ([False, True], (-2.0, 4.0)),
                                              ([True, True, True], (30.0, -41.0, 12.5))])
def test_a_mixed_box_contributes_copies_along_its_periodic_axes_only(periodic, origin, seed):
    """Grids straddling the cell or far from it (30 periods away): every cell gets the nearest copy of each grain."""
    rng = np.random.default_rng(seed(7))
    d = len(periodic)
    box = Box([4.0, 3.0, 5.0][:d], periodic=periodic)
    n = 10
    pack = Packing(rng.uniform(0, 1, (n, d)) * box.lengths, rng.uniform(0.2, 0.5, n), box)
    grid = Grid(shape=(24, 20, 18)[:d], dx=0.3, origin=origin)
    psi = grain_levelset(pack, grid)
    pts = np.stack([c.ravel() for c in grid.coords()], axis=1)
    np.testing.assert_allclose(psi.ravel(), _brute_min_image(pack, pts), rtol=0, atol=1e-12)


def test_touching_grains_have_exact_depth_inside():
    pack = Packing.finite([[1.0, 1.0], [2.0, 1.0]], [0.5, 0.5])
    grid = Grid(shape=(60, 40), dx=0.05)
    psi = grain_levelset(pack, grid)
    assert psi.max() == pytest.approx(0.5 - np.hypot(0.025, 0.025), abs=1e-12)
    assert grain_levelset(pack, grid).shape == (60, 40)


def test_dimension_mismatch_is_refused():
    with pytest.raises(ValueError, match="2-D"):
        grain_levelset(Packing.finite([[0.0, 0.0]], [1.0]), Grid(shape=(4, 4, 4), dx=1.0))


def test_image_surface_lies_half_way_between_voxel_centres():
    mask = np.zeros((20, 20, 20), bool)
    mask[:, :, :8] = True                    # grain slab, surface at z = 8 voxels
    psi = image_levelset(mask, dx=0.5)
    z = (np.arange(20) + 0.5) * 0.5          # voxel centres
    np.testing.assert_allclose(psi[3, 4, :], 4.0 - z)


def test_image_accepts_zero_one_integers():
    m = np.zeros((6, 6), np.uint8)
    m[2:4, 2:4] = 1
    assert (image_levelset(m) > 0).sum() == 4


@pytest.mark.parametrize("mask, word", [
    (np.array([[0, 1], [2, 0]]), "not binary"),
    (np.ones((4, 4), bool), "no pore"),
    (np.zeros(5, bool), "2-D or 3-D"),
])
def test_image_errors_say_what_is_wrong(mask, word):
    with pytest.raises(ValueError, match=word):
        image_levelset(mask)


def test_image_with_no_grain_is_all_pore():
    psi = image_levelset(np.zeros((4, 5), bool))
    assert (psi < 0).all()
