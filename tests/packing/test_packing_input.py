"""``Packing`` at the API boundary: argument checks, overlaps (search, refusal, lens volumes), the sub-box rule, repr."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.packing import Box, Packing
from poregas.packing.known import finney_pack
from poregas.packing.packing import lens_volume


def _lattice(n=4, spacing=2.0, r=1.02, jitter=0.0, periodic=True, seed=0):
    """Simple cubic lattice; r > spacing / 2 makes each of the 3n^3 neighbour pairs overlap by 2r - spacing."""
    g = np.arange(n) * spacing
    c = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    c = c + np.random.default_rng(seed).uniform(-jitter, jitter, c.shape) + (0.5 * spacing if periodic else 0.0)
    if periodic:
        return Packing(c, np.full(len(c), r), Box([n * spacing] * 3))
    return Packing.finite(c, np.full(len(c), r))


# -- constructor arguments ---------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"box": None}, TypeError, r"box must be a Box or 2-3 periodic box lengths, got NoneType \(use Packing\.finite"),
        ({"box": "10 10 10"}, TypeError, "box must be a Box or 2-3 periodic box lengths, got str"),
        ({"box": [10.0, -1.0, 10.0]}, ValueError, "box: lengths must be finite and > 0"),
        ({"centers": "abc"}, TypeError, "centers must be an array of numbers, got str"),
        ({"centers": [[0, 0, 0], [1, "x", 1]]}, TypeError, "centers must be an array of numbers"),
        ({"radii": None}, TypeError, "radii must be an array of numbers, got NoneType"),
        ({"radii": [1.0, 1.0, 1.0]}, ValueError, r"radii must have shape \(2,\) \(one per centre\), got \(3,\)"),
        ({"centers": [[0, 0], [1, 1]]}, ValueError, r"centers must have shape \(n, 3\) for a 3D box, got \(2, 2\)"),
        ({"radii": [1.0, np.inf]}, ValueError, r"must be finite \(grain 1 is not\)"),
    ],
)
def test_bad_constructor_arguments_give_one_clear_error(kwargs, error, message):
    args = {"centers": [[1.0, 1, 1], [5, 5, 5]], "radii": [1.0, 1.0], "box": Box([10.0] * 3)} | kwargs
    with pytest.raises(error, match=message):
        Packing(**args)


def test_plain_box_lengths_make_a_periodic_box():
    pack = Packing([[11.0, 1, 1]], [1.0], [10.0, 10.0, 10.0])
    assert pack.periodic and isinstance(pack.box, Box)
    assert np.allclose(pack.centers, [[1.0, 1, 1]])


def test_a_grain_wider_than_a_periodic_box_names_diameter_and_axis():
    with pytest.raises(ValueError, match=r"grain 1 of diameter 11 is larger than the periodic box length Ly 10"):
        Packing([[1.0, 1, 1], [5, 5, 5]], [1.0, 5.5], Box([12.0, 10.0, 12.0]))


def test_repr_is_one_short_line():
    text = repr(finney_pack())
    assert text == "Packing(4021 grains, 3D, finite box 38.688 x 37.684 x 38.4, mean radius 1, radii 1-1)"


# -- lens volumes and porosity -------------------------------------------------
def test_lens_volume_matches_two_spherical_caps_and_the_disk_formula():
    # equal spheres r = 1, d = 1.9: two caps of height h = 0.05, each pi h^2 (3r - h) / 3
    h = 0.05
    assert lens_volume(1.0, 1.0, 1.9) == pytest.approx(2 * np.pi * h**2 * (3 - h) / 3, rel=1e-12)
    # equal disks r = 1, d = 1: 2 (r^2 acos(d / 2r) - (d / 2) sqrt(r^2 - d^2 / 4))
    assert lens_volume(1.0, 1.0, 1.0, dim=2) == pytest.approx(2 * (np.arccos(0.5) - 0.5 * np.sqrt(0.75)), rel=1e-12)
    np.testing.assert_allclose(lens_volume([1.0, 1.0, 2.0], [1.0, 0.5, 0.5], [2.5, 0.0, 1.0]),
                               [0.0, 4 / 3 * np.pi * 0.125, 4 / 3 * np.pi * 0.125], rtol=1e-12)


def test_porosity_counts_each_overlap_once():
    pack = _lattice(r=1.02)  # each grain overlaps its 6 neighbours by 0.04 (3.9 % of r)
    lens = lens_volume(1.02, 1.02, 2.0)
    assert len(pack.overlapping_pairs()[0]) == 3 * pack.n
    solid = 4 / 3 * np.pi * 1.02**3 - 3 * lens  # per lattice cell of volume 8
    assert pack.porosity == pytest.approx(1 - solid / 8.0, rel=1e-12)
    assert pack.porosity > 1 - 4 / 3 * np.pi * 1.02**3 / 8.0 + 2.9 * lens / 8.0  # the double count is gone


def test_porosity_without_overlaps_is_the_plain_grain_sum_bit_for_bit():
    pack = _lattice(r=0.9)
    assert pack.porosity == float(1.0 - pack.grain_volumes().sum() / pack.box.volume)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("periodic", [True, False])
def test_overlapping_pairs_equal_a_brute_force_search(seed, periodic):
    rng = np.random.default_rng(seed)
    n, L = 300, 12.0
    radii = rng.lognormal(-0.5, 0.7, n).clip(0.05, 2.5)  # radius ratio up to 50: several radius bins
    box = Box([L] * 3, periodic=periodic)
    pack = Packing(rng.uniform(0, L, (n, 3)), radii, box) if periodic else Packing.finite(rng.uniform(0, L, (n, 3)), radii)
    d = pack.box.minimum_image(pack.centers[None, :, :] - pack.centers[:, None, :])
    over = radii[:, None] + radii[None, :] - np.linalg.norm(d, axis=2)
    i, j = np.nonzero(np.triu(over > 0, k=1))
    pairs, overlap = pack.overlapping_pairs()
    np.testing.assert_array_equal(pairs, np.column_stack([i, j]))
    np.testing.assert_allclose(overlap, over[i, j], rtol=1e-12)


def test_check_overlaps_names_the_worst_pair_by_index():
    pack = Packing([[1.0, 1, 1], [5, 5, 5], [1.5, 1, 1], [5, 5, 6.9]], [1.0, 1.0, 1.0, 1.0], Box([10.0] * 3))
    with pytest.raises(ValueError, match=r"api: grain 0 and grain 2 overlap by 150\.0% .* \(2 pairs overlap that much\)"):
        pack.check_overlaps(where="api")
    pack.check_overlaps(tolerance=2.0)  # both pairs are within 200 %


# -- the sub-box rule --------------------------------------------------------------
def test_periodic_sub_box_must_intersect_the_cell_and_may_reach_beyond_it():
    pack = _lattice(r=0.9)  # cell [0, 8)^3
    np.testing.assert_array_equal(pack.check_sub_box((-3, 2, 7, 12, 0, 8)), [[-3, 2], [7, 12], [0, 8]])
    assert pack.check_sub_box(None) is None
    with pytest.raises(ValueError, match=r"--sub-box 8 9 1 2 1 2 lies outside the periodic cell \[0, 8\) x \[0, 8\) x "
                                         r"\[0, 8\) \(axis x\); .* e\.g\. --sub-box 0 1 1 2 1 2"):
        pack.check_sub_box((8, 9, 1, 2, 1, 2), "--sub-box")
    with pytest.raises(ValueError, match=r"sub_box \(1, 2, 1, 2, -5, 0\) lies outside .* \(axis z\); .* e\.g\. sub_box=\(1, 2, 1, 2, 3, 8\)"):
        pack.check_sub_box((1, 2, 1, 2, -5, 0))


@pytest.mark.parametrize(
    "bounds, message",
    [
        ((0, 1, 0, 1), r"sub_box must be 6 finite numbers \(xmin xmax ymin ymax zmin zmax\)"),
        ((0, 1, 0, np.nan, 0, 1), "must be 6 finite numbers"),
        ((0, 1, 2, 1, 0, 1), "max must exceed min on every axis"),
        ("a b", "must be 6 numbers"),
    ],
)
def test_malformed_sub_boxes_are_refused_by_name(bounds, message):
    with pytest.raises(ValueError, match=message):
        _lattice(r=0.9).check_sub_box(bounds)


def test_a_finite_pack_needs_a_sub_box_inside_the_hull_of_its_centres():
    finney = finney_pack()
    with pytest.raises(ValueError, match=r"finite pack .* needs --sub-box inside it.* e\.g\. --sub-box -8\.19 8\.12 "
                                         r"-8 7\.74 -8\.12 8\.03 \(two mean diameters"):
        finney.check_sub_box(None, "--sub-box")
    with pytest.raises(ValueError, match=r"reaches outside the pack: its corner \(12, 12, -12\) lies 2\.9 outside"):
        finney.check_sub_box((-12, 12, -12, 12, -12, 12))
    np.testing.assert_array_equal(finney.check_sub_box((-10, 10, -10, 10, -10, 10)), [[-10, 10]] * 3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_interior_box_lies_two_mean_diameters_inside_the_hull(seed):
    # a ball of random centres: the suggestion is the cube inscribed in the hull shrunk by 4 R
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(3000, 3))
    x = x / np.linalg.norm(x, axis=1)[:, None] * 20 * rng.random(3000)[:, None] ** (1 / 3)
    pack = Packing.finite(x, np.full(3000, 0.5))
    b = pack.interior_box()
    corners = np.stack(np.meshgrid(*b, indexing="ij"), -1).reshape(-1, 3)
    eq = pack._hull
    assert np.all(corners @ eq[:, :3].T + eq[:, 3] <= -2.0 + 1e-9)  # 2 = two mean diameters
    assert np.all(b[:, 1] - b[:, 0] > 10)  # and it is not trivially small (the inscribed cube of r ~ 18 is ~ 21)


def test_degenerate_centres_give_one_line_with_qhull_s_first_line():
    rng = np.random.default_rng(0)
    flat = Packing.finite(np.column_stack([rng.uniform(0, 20, (30, 2)), np.zeros(30)]), np.full(30, 0.5))
    with pytest.raises(ValueError) as info:
        flat.check_sub_box((5, 15, 5, 15, -1, 1))
    msg = str(info.value)
    assert msg.startswith("the 30 grain centres are degenerate (all on a plane or a line, or too few); Qhull says: QH")
    assert "\n" not in msg and len(msg) < 250
