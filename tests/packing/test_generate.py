"""Tests of the dense random packing generator (poregas.packing.generate).

N = 1000 is enough for the thresholds. Measured over 20 seeds (0-19, mean +- sd;
issue 16's schedule, ``force_tol`` 3e-2): packing fraction 0.6433 +- 0.0010
(min 0.6421) for 1000 equal spheres, so the bound 0.639 is 4.3 sd below the
mean; porosity 0.3274 +- 0.0015 (truncated normal, max 0.3299) and 0.3073 +- 0.0034
(lognormal, max 0.3121) at std/mean 0.5, against the bound 0.34 (8 sd); 2-D bidisperse
disks 0.8434 +- 0.0010 (the inertia-weighted jamming test; the plain rms force gave
0.3269 +- 0.0016, 0.3072 +- 0.0037 and 0.8434 +- 0.0010). (Before issue 16: 0.6450 +- 0.0013, 0.3258 +- 0.0014,
0.3054 +- 0.0035, 0.8447 +- 0.0009 at twice the CPU time.) The spread of the jamming
fraction only narrows with N (roughly as N^-1/2, O'Hern et al. 2003); the
benchmark and the slow tests run N = 5000-7000. Seeds go through the ``seed``
fixture (tests/conftest.py), so the suite can run on other realisations.
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.packing import Box, _kernels
from poregas.packing.distributions import make_distribution
from poregas.packing.generate import generate_packing


def _packing_fraction(pack) -> float:
    return 1.0 - pack.porosity


def _non_rattler_contacts(pack, gap: float) -> tuple[float, float]:
    """Mean contact number of grains with >= dim + 1 contacts (rattlers removed iteratively)."""
    pairs, _ = pack.pairs_within(gap)
    keep = np.ones(pack.n, bool)
    for _ in range(50):
        live = keep[pairs[:, 0]] & keep[pairs[:, 1]]
        z = np.bincount(pairs[live].ravel(), minlength=pack.n)
        new = z >= pack.dim + 1
        if np.array_equal(new, keep):
            break
        keep = new
    return float(z[keep].mean()), float(1.0 - keep.mean())


def _random_grains(rng, dim: int, n: int, spread: float):
    r = rng.lognormal(0.0, spread, n)
    r /= r.mean()
    low = 2.0 * (np.sort(r)[-2:].sum() + 0.3) + 0.01
    box = rng.uniform(low, max(low, 25.0), size=dim)
    return rng.random((n, dim)) * box, r, box


def _reference_separations(x, r, box):
    d = x[None, :, :] - x[:, None, :]
    d -= box * np.round(d / box)
    dist = np.sqrt((d**2).sum(-1))
    return d, dist, r[None, :] + r[:, None]


@pytest.mark.parametrize("dim", [2, 3])
def test_cell_list_pairs_equal_a_brute_force_search(dim, seed):
    rng = np.random.default_rng(seed(dim))
    for _ in range(10):
        x, r, box = _random_grains(rng, dim, int(rng.integers(2, 300)), 0.6)
        pi = np.empty(40 * r.size, np.int64)
        pj = np.empty_like(pi)
        m = _kernels.build_pairs(x, r, 0.3, *Box(box).kernel_form(), pi, pj)
        assert m <= pi.size
        got = np.sort(np.column_stack([pi[:m], pj[:m]]), axis=1)
        assert len({tuple(p) for p in got}) == m  # no pair twice
        _, dist, sig = _reference_separations(x, r, box)
        ii, jj = np.nonzero(np.triu(dist < sig + 0.3, 1))
        assert {tuple(p) for p in got} == set(zip(ii.tolist(), jj.tolist()))


@pytest.mark.parametrize("dim", [2, 3])
def test_overlap_forces_and_energy_equal_the_direct_sums(dim, seed):
    rng = np.random.default_rng(seed(10 + dim))
    x, r, box = _random_grains(rng, dim, 200, 0.3)
    r = r * 1.6  # dense enough to overlap
    box = np.maximum(box, 2.0 * (np.sort(r)[-2:].sum() + 0.3) + 0.01)
    pi = np.empty(40 * r.size, np.int64)
    pj = np.empty_like(pi)
    m = _kernels.build_pairs(x, r, 0.3, *Box(box).kernel_form(), pi, pj)
    f = np.zeros_like(x)
    u, nco, sov = _kernels.forces(x, r, box, np.ones(dim, bool), pi, pj, m, f)
    d, dist, sig = _reference_separations(x, r, box)
    ov = np.triu(np.where(dist < sig, sig - dist, 0.0), 1)
    assert nco == np.count_nonzero(ov) > 0
    assert u == pytest.approx(0.5 * (ov**2).sum(), rel=1e-12)
    assert sov == pytest.approx(ov.sum(), rel=1e-12)
    ov = ov + ov.T
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(dist[..., None] > 0, d / dist[..., None], 0.0)
    f_ref = -(ov[..., None] * unit).sum(axis=1)  # pushed away from each overlapping neighbour
    assert np.allclose(f, f_ref, atol=1e-12)


@pytest.fixture(scope="module")
def mono3d(seed):
    return generate_packing(1000, seed=seed(3))


def test_monodisperse_spheres_reach_porosity_below_037_and_fraction_064(mono3d):
    assert mono3d.periodic and mono3d.dim == 3 and mono3d.n == 1000
    assert mono3d.porosity <= 0.37
    assert _packing_fraction(mono3d) >= 0.639  # 0.6433 +- 0.0010 over 20 seeds: 4.3 sd margin


def test_monodisperse_pack_is_isostatic_jammed(mono3d):
    # frictionless spheres jam with z = 2d = 6 contacts per non-rattler (O'Hern et al. 2003);
    # contacts are gaps below 2e-3 R, twice the largest overlap the final relaxation removes.
    # Over 20 seeds: z = 6.106 +- 0.014 (the excess over 6 is near-contacts inside that gap),
    # rattlers 0.021 +- 0.005; 6 +- 0.2 and 0.06 hold the mean + 6 sd and + 8 sd
    z, rattlers = _non_rattler_contacts(mono3d, 2e-3)
    assert z == pytest.approx(6.0, abs=0.2)
    assert rattlers < 0.06


def test_largest_overlap_is_below_a_thousandth_of_the_mean_radius(mono3d):
    assert mono3d.max_overlap < 1e-3
    _, sep = mono3d.pairs_within(0.0)
    assert sep.size == 0 or sep.min() > -1e-9 * mono3d.mean_radius


@pytest.mark.parametrize("kind", ["normal", "lognormal"])
def test_std_half_the_mean_reaches_porosity_below_034(kind, seed):
    # the lognormal's long tail: 0.8 % of 1000-grain samples (none of 4000 at 2000 grains) hold two
    # grains too large for the periodic cell, which the generator refuses; the truncated normal never
    n = 2000 if kind == "lognormal" else 1000
    pack = generate_packing(n, distribution=kind, mean_radius=2.0, std=1.0, seed=seed(2))
    assert pack.porosity <= 0.34
    assert pack.max_overlap < 1e-3


def test_same_seed_gives_the_same_pack_bit_for_bit(seed):
    a = generate_packing(200, distribution="lognormal", std=0.3, seed=seed(11))
    b = generate_packing(200, distribution="lognormal", std=0.3, seed=seed(11))
    assert np.array_equal(a.centers, b.centers)
    assert np.array_equal(a.radii, b.radii)
    assert np.array_equal(a.box.lengths, b.box.lengths)


def test_different_seeds_give_different_packs(seed):
    a = generate_packing(200, seed=seed(1))
    b = generate_packing(200, seed=seed(2))
    assert not np.allclose(a.centers, b.centers)


def test_radii_are_exactly_the_distribution_sample_so_trask_sorting_is_preserved(seed):
    dist = make_distribution("normal", mean_radius=2.01, std=0.66)
    expected = dist.sample(500, np.random.default_rng(seed(5)))
    pack = generate_packing(500, distribution="normal", mean_radius=2.01, std=0.66, seed=seed(5))
    assert np.array_equal(pack.radii, expected)
    assert pack.trask_sorting == pytest.approx(float(np.sqrt(np.percentile(expected, 75) / np.percentile(expected, 25))))
    assert pack.mean_radius == pytest.approx(expected.mean())


def test_given_radii_are_used_and_the_box_is_a_periodic_cube_at_origin(seed):
    radii = np.random.default_rng(seed(0)).uniform(0.5, 1.5, 300)
    pack = generate_packing(radii=radii, seed=seed(0))
    assert np.array_equal(pack.radii, radii)
    assert np.all(pack.box.origin == 0) and pack.box.is_periodic
    assert np.allclose(pack.box.lengths, pack.box.lengths[0])
    assert np.all((pack.centers >= 0) & (pack.centers < pack.box.lengths))


def test_a_distribution_object_or_a_named_mixture_gives_the_same_radii(seed):
    mix = make_distribution("mixture", radii=(1.0, 2.0), fractions=(0.25, 0.75))
    a = generate_packing(200, distribution=mix, seed=seed(7))
    b = generate_packing(200, distribution="mixture", distribution_options={"radii": (1.0, 2.0), "fractions": (1, 3)},
                         seed=seed(7))
    assert np.array_equal(a.radii, b.radii)
    assert np.count_nonzero(a.radii == 1.0) == 50 and np.count_nonzero(a.radii == 2.0) == 150


def test_two_dimensional_default_is_bidisperse_and_jams_near_084(seed):
    pack = generate_packing(1000, dim=2, mean_radius=1.5, seed=seed(4))
    assert pack.dim == 2 and pack.periodic
    assert pack.mean_radius == pytest.approx(1.5)
    assert np.allclose(np.unique(pack.radii), [1.5 / 1.2, 1.5 * 1.4 / 1.2])
    # 50:50 disks of ratio 1.4 jam at 0.84 (O'Hern et al. 2003); here 0.8447 +- 0.0009 over 20 seeds
    assert _packing_fraction(pack) == pytest.approx(0.842, abs=0.012)
    assert pack.max_overlap < 1e-3


def test_target_fraction_gives_a_looser_pack_at_that_fraction(seed):
    pack = generate_packing(400, seed=seed(0), target_fraction=0.60)
    assert _packing_fraction(pack) == pytest.approx(0.60, rel=1e-6)
    assert pack.max_overlap < 1e-3
    tight = generate_packing(400, seed=seed(0), target_fraction=0.64)
    assert _packing_fraction(tight) == pytest.approx(0.64, rel=1e-6)


def test_progress_bar_is_shown_on_request(capsys):
    generate_packing(200, seed=0, progress=True)
    assert "packing" in capsys.readouterr().err


def test_target_fraction_above_jamming_is_refused():
    with pytest.raises(ValueError, match="target_fraction"):
        generate_packing(200, seed=0, target_fraction=0.70)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"n": 0}, "n must be >= 1"),
        ({"n": -5}, "n must be >= 1"),
        ({"n": 2.5}, "n must be an integer"),
        ({"radii": [1.0, -0.5, 1.0] * 20}, r"radii\[1\]"),
        ({"n": 100, "distribution": "gaussian"}, "unknown distribution 'gaussian'"),
        ({"n": 100, "dim": 4}, "dim must be 2 or 3"),
        ({"n": 3}, "too few"),
        ({"n": 100, "std": 0.3}, "distribution"),
        ({"n": 10, "radii": np.ones(20)}, "n = 10 but 20 radii"),
        ({"n": 100, "force_tol": 0.0}, "force_tol"),
        ({"n": 100, "distribution": make_distribution("mono"), "std": 0.2}, "not to an object"),
        ({"n": 100, "distribution": 3.0}, "distribution must be a name"),
        ({"n": 100, "target_fraction": 1.2}, "target_fraction"),
    ],
)
def test_bad_arguments_are_refused_with_a_message_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        generate_packing(**kwargs)


@pytest.mark.slow  # paper-size pack: 5,000 spheres
def test_five_thousand_equal_spheres_reach_064(seed):
    # 0.6450 +- 0.0013 at N = 1000; the spread narrows with N (about 0.0006 at 5000): 8 sd margin
    pack = generate_packing(5000, seed=seed(0))
    assert _packing_fraction(pack) >= 0.64
    assert pack.max_overlap < 1e-3


@pytest.mark.slow  # paper-size pack: 7,000 spheres of Table 1's pack 56
def test_seven_thousand_spheres_like_paper_pack_56_reach_its_porosity(seed):
    # Table 1, pack 56: mean 1.71, std 1.05, porosity 0.31
    pack = generate_packing(7000, distribution="normal", mean_radius=1.71, std=1.05, seed=seed(0))
    assert pack.porosity <= 0.34


def test_target_fraction_below_jamming_of_a_wide_pack_is_reached(seed):
    # a loose target relaxes force-free; removing its residual overlaps loses < 0.1 % of the fraction
    pack = generate_packing(3000, distribution="lognormal", sorting=1.4, seed=seed(1), target_fraction=0.65)
    assert 1 - pack.porosity == pytest.approx(0.65, rel=1e-3)
    assert pack.max_overlap < 1e-9
