import numpy as np
import pytest

from poregas.packing import Box, Packing


def _cubic_lattice(n=4, r=0.5):
    g = (np.arange(n) + 0.5) * 1.0
    c = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    return Packing(c, np.full(len(c), r), Box([n * 1.0] * 3))


def test_simple_cubic_lattice_has_the_exact_porosity():
    pack = _cubic_lattice()
    assert pack.porosity == pytest.approx(1 - np.pi / 6, rel=1e-12)


def test_touching_lattice_has_no_overlap_and_six_contacts_per_grain():
    pack = _cubic_lattice()
    pairs, sep = pack.pairs_within(1e-9)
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
