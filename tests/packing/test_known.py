import numpy as np
import pytest

from poregas.packing import central_spheres, cross_section, cubic_sub_box, finney_pack, triangular_disks


def test_finney_pack_ships_with_its_4021_unit_spheres():
    pack = finney_pack()
    assert pack.n == 4021 and not pack.periodic
    assert np.all(pack.radii == 1.0)
    # measured data: nearest centre distance 1.9656 (README), i.e. overlap 1.7 % of R
    assert pack.max_overlap == pytest.approx(2 - 1.9656, abs=2e-4)


def test_finney_interior_is_a_dense_random_packing():
    sub = cubic_sub_box(finney_pack(), 16.0)
    # solid fraction of grain centres counted in the box ~ Finney's 0.6366; boundary count noise ~1 %
    assert 1 - sub.porosity == pytest.approx(0.637, abs=0.02)


def test_central_spheres_picks_the_nearest():
    sub = central_spheres(finney_pack(), 75)
    assert sub.n == 75
    # 75 unit spheres at solid fraction 0.64 fill a ball of radius (75 / 0.64)^(1/3) = 4.89
    reach = np.linalg.norm(sub.centers - finney_pack().centers.mean(0), axis=1).max()
    assert 4.4 < reach < 5.3


def test_triangular_pack_has_the_lattice_gap_and_one_offset_disk():
    pack = triangular_disks(6, 5, gap=0.2, offset_disk=None)
    pairs, sep = pack.pairs_within(0.3)
    assert np.allclose(sep, 0.2)
    moved = triangular_disks(6, 5, gap=0.2, offset_disk=2, offset=(0.1, 0.0))
    diff = np.linalg.norm(moved.centers - pack.centers, axis=1)
    assert np.count_nonzero(diff) == 1 and diff.max() == pytest.approx(0.1)


def test_cross_section_disks_are_no_larger_than_spheres():
    sec = cross_section(finney_pack(), axis=2, position=0.0)
    assert sec.dim == 2 and np.all(sec.radii <= 1.0) and sec.n > 100


def test_cross_section_of_a_periodic_axis_cuts_the_spheres_across_the_face():
    from poregas.packing import Box, Packing

    box = Box([4.0, 4.0, 4.0], periodic=[True, True, True])
    pack = Packing([[1.0, 1.0, 3.9], [3.0, 3.0, 0.3], [2.0, 2.0, 2.0]], [0.5, 0.5, 0.5], box)
    sec = cross_section(pack, axis=2, position=0.05)  # the first sphere lies 0.15 below the plane, through z = 0
    assert sec.n == 2 and sec.box.is_periodic
    np.testing.assert_allclose(sec.radii, np.sqrt(0.25 - np.array([0.15, 0.25]) ** 2), rtol=0, atol=1e-15)
    walls = Packing(pack.centers, pack.radii, Box([4.0, 4.0, 4.0], periodic=[True, True, False]))
    assert cross_section(walls, axis=2, position=0.05).n == 1  # no wrap along the wall axis z
