import numpy as np
import pytest

from poregas.packing import Box, Packing
from poregas.packing.overlaps import cell_list_candidates


def _cubic_lattice(n=4, r=0.5):
    g = (np.arange(n) + 0.5) * 1.0
    c = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    return Packing(c, np.full(len(c), r), Box([n * 1.0] * 3))


def test_simple_cubic_lattice_has_the_exact_porosity():
    pack = _cubic_lattice()
    assert pack.porosity == pytest.approx(1 - np.pi / 6, rel=1e-12)


def test_touching_lattice_has_no_overlap_and_six_contacts_per_grain():
    pack = _cubic_lattice()
    pairs, _sep = pack.pairs_within(1e-9)
    assert pack.max_overlap == pytest.approx(0.0, abs=1e-12)
    assert len(pairs) == 3 * pack.n  # 6 contacts per grain, each pair once


def test_overlap_is_measured_through_the_periodic_boundary():
    box = Box([4.0, 4.0, 4.0])
    pack = Packing([[0.05, 2, 2], [3.0, 2, 2]], [0.55, 0.55], box)
    # separation 1.05 through the boundary: overlap 0.05 = 10 % of R
    assert pack.max_overlap == pytest.approx(0.05 / 0.55, rel=1e-9)


def test_centres_are_wrapped_into_a_periodic_box():
    pack = Packing([[-0.5, 4.5, 1.0]], [0.1], Box([4.0, 4.0, 4.0]))
    assert np.allclose(pack.centers, [[3.5, 0.5, 1.0]])


def test_translation_keeps_the_grains_in_the_box():
    pack = _cubic_lattice().translated([0.7, -1.3, 10.1])
    assert np.all((pack.centers >= 0) & (pack.centers < 4.0))


def test_sub_box_keeps_only_centres_inside_and_is_finite():
    sub = _cubic_lattice().sub_box((0, 2, 0, 2, 0, 2))
    assert sub.n == 8 and not sub.periodic
    assert np.allclose(sub.box.lengths, 2.0)


@pytest.mark.parametrize(
    "centers, radii, msg",
    [
        ([[0, 0, 0]], [-1.0], "radii must be > 0"),
        ([[0, 0, np.nan]], [1.0], "finite"),
        ([[0, 0]], [1.0], "shape"),
        ([[1, 1, 1]], [3.0], "larger than the periodic box"),
    ],
)
def test_bad_grains_are_refused(centers, radii, msg):
    with pytest.raises(ValueError, match=msg):
        Packing(centers, radii, Box([4.0, 4.0, 4.0]))


def test_stats_hold_the_columns_of_table_1():
    s = _cubic_lattice().stats()
    assert set(s) >= {"n", "mean_radius", "std_radius", "porosity", "trask_sorting", "max_overlap"}
    assert s["trask_sorting"] == 1.0 and s["std_radius"] == 0.0


def _brute_pairs(pack, gap):
    """Every pair i < j whose minimum-image surface separation is at most ``gap``, by a double loop."""
    d = pack.box.minimum_image(pack.centers[None, :, :] - pack.centers[:, None, :])
    sep = np.linalg.norm(d, axis=2) - pack.radii[:, None] - pack.radii[None, :]
    i, j = np.nonzero(np.triu(sep <= gap, k=1))
    return {(int(a), int(b)): float(sep[a, b]) for a, b in zip(i, j)}


@pytest.mark.parametrize(
    "dim, periodic",
    [
        (3, [True, False, True]),
        (3, [False, True, False]),
        (2, [False, True]),
        (3, [True, True, True]),
        (2, [False, False]),
    ],
)
def test_pairs_and_overlaps_of_a_mixed_box_equal_a_brute_force_search(dim, periodic, seed):
    rng = np.random.default_rng(seed(31))
    box = Box([6.0, 5.0, 7.0][:dim], periodic=periodic, origin=[-1.0, 2.0, 0.5][:dim])
    n = 150 if dim == 3 else 60
    centers = box.origin + rng.uniform(0.0, 1.0, (n, dim)) * box.lengths
    pack = Packing(centers, rng.uniform(0.3, 0.8, n), box)
    for gap in (0.0, 0.4):
        pairs, sep = pack.pairs_within(gap)
        got = {tuple(p): s for p, s in zip(np.sort(pairs, axis=1).tolist(), sep)}
        want = _brute_pairs(pack, gap)
        assert set(got) == set(want) and len(got) == len(pairs)
        assert all(abs(got[k] - want[k]) <= 1e-12 for k in want)
    pairs, overlap = pack.overlapping_pairs()
    want = {k: -v for k, v in _brute_pairs(pack, 0.0).items() if v < 0}
    assert [tuple(p) for p in pairs.tolist()] == sorted(want)
    assert np.allclose(overlap, [want[k] for k in sorted(want)], rtol=0, atol=1e-12)


def test_a_pair_across_a_periodic_face_of_a_mixed_box_counts_and_one_across_a_wall_does_not():
    box = Box([4.0, 4.0, 4.0], periodic=[True, False, True])
    # grains 0-1 touch through the periodic x face; grains 2-3 would touch through y if it wrapped
    pack = Packing([[0.1, 1.0, 1.0], [3.9, 1.0, 1.0], [2.0, 0.1, 3.0], [2.0, 3.9, 3.0]], [0.15] * 4, box)
    pairs, overlap = pack.overlapping_pairs()
    assert pairs.tolist() == [[0, 1]] and overlap == pytest.approx([0.1], abs=1e-12)
    assert pack.pairs_within(0.0)[0].tolist() == [[0, 1]]


def test_a_sub_box_of_a_mixed_box_must_lie_inside_the_centres_along_its_wall_axes():
    """Periodic along x, walls along y and z: the hull that matters is that of the centres' (y, z)."""
    rng = np.random.default_rng(3)
    box = Box([4.0, 10.0, 10.0], periodic=[True, False, False])
    yz = rng.uniform(0, 1, (400, 2))
    disk = yz[np.hypot(yz[:, 0] - 0.5, yz[:, 1] - 0.5) < 0.5] * 10.0  # centres in a disk of radius 5 about (5, 5)
    x = rng.uniform(0, 4, len(disk))
    pack = Packing(np.column_stack([x, disk]), np.full(len(disk), 0.1), box)
    ok = pack.check_sub_box((-3, 9, 3, 7, 3, 7), "sub_box")  # x may reach beyond the cell: copies fill it
    assert ok.tolist() == [[-3, 9], [3, 7], [3, 7]]
    with pytest.raises(
        ValueError,
        match=r"corner \(-3, 1, 1\) lies .* outside the grain centres' extent along the "
        r"wall axes y, z",
    ):
        pack.check_sub_box((-3, 9, 1, 9, 1, 9), "sub_box")  # inside the bounding box, outside the disk
    with pytest.raises(ValueError, match=r"periodic along x only \(walls along y, z\) needs --sub-box"):
        pack.check_sub_box(None, "--sub-box")


@pytest.mark.parametrize("distribution, std, dim", [("normal", 0.5, 3), ("lognormal", 0.3, 3), ("mono", None, 2)])
def test_overlaps_from_the_cell_list_are_the_kd_trees_answer_bit_for_bit(distribution, std, dim, seed):
    from poregas.packing import generate_packing

    pack = generate_packing(400, distribution=distribution, std=std, dim=dim, seed=seed(5))
    grown = Packing(pack.centers, pack.radii * 1.02, pack.box)  # thousands of overlaps, many across the faces
    pairs, overlap = grown.overlapping_pairs()
    kd = grown._kd_candidates()
    d = grown.box.minimum_image(grown.centers[kd[:, 1]] - grown.centers[kd[:, 0]])
    ov = grown.radii[kd[:, 0]] + grown.radii[kd[:, 1]] - np.linalg.norm(d, axis=1)
    keep = ov > 0
    kd, ov = kd[keep], ov[keep]
    order = np.lexsort((kd[:, 1], kd[:, 0]))
    assert len(pairs) > pack.n and np.array_equal(pairs, kd[order]) and np.array_equal(overlap, ov[order])
    assert cell_list_candidates(grown.centers, grown.radii, grown.box) is not None


def test_a_periodic_box_too_small_for_the_cell_list_takes_the_kd_trees():
    box = Box([4.0, 4.0, 4.0], periodic=True)
    pack = Packing([[0.5, 1.0, 1.0], [3.0, 1.0, 1.0], [2.0, 3.0, 3.0]], [1.1, 1.0, 0.2], box)
    assert cell_list_candidates(pack.centers, pack.radii, pack.box) is None
    pairs, overlap = pack.overlapping_pairs()
    assert pairs.tolist() == [[0, 1]] and overlap == pytest.approx([0.6], abs=1e-12)
