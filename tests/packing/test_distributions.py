import numpy as np
import pytest

from poregas.packing import make_distribution, sorting_of, trask_sorting


@pytest.mark.parametrize("kind", ["normal", "lognormal"])
def test_mean_and_std_are_those_asked_for(kind):
    d = make_distribution(kind, mean_radius=2.01, std=0.66)
    assert d.mean == pytest.approx(2.01, rel=1e-8)
    assert d.std == pytest.approx(0.66, rel=1e-8)


@pytest.mark.parametrize(
    "mean, std, s0",
    # Table 1 of the paper (mean, std, sorting), truncated normal, number basis
    [(2.19, 0.07, 1.02), (2.01, 0.66, 1.25), (1.86, 0.89, 1.40), (1.71, 1.05, 1.64), (1.77, 1.00, 1.53)],
)
def test_truncated_normal_reproduces_table_1_sorting(mean, std, s0):
    # Table 1's packs are finite samples: packs 56 and 57 share mean and std yet differ by 0.02 in S0,
    # and S0 is rounded to 0.01; our exact quartiles sit at most 0.035 above the table.
    assert sorting_of(make_distribution("normal", mean_radius=mean, std=std)) == pytest.approx(s0, abs=0.04)


@pytest.mark.parametrize("kind", ["normal", "lognormal"])
@pytest.mark.parametrize("s0", [1.05, 1.25, 1.6])
def test_a_target_sorting_is_met_exactly_and_by_a_large_sample(kind, s0, seed):
    d = make_distribution(kind, mean_radius=1.0, sorting=s0)
    assert sorting_of(d) == pytest.approx(s0, rel=1e-9)
    # quartiles of 200,000 draws: relative sd 0.011-0.125 % (30 seeds; the widest, normal S0 1.6, the
    # largest), so 1 % is 8 sd or more
    assert trask_sorting(d.sample(200_000, np.random.default_rng(seed(0)))) == pytest.approx(s0, rel=0.01)


def test_lognormal_sorting_has_the_closed_form():
    sigma = 0.4
    d = make_distribution("lognormal", mean_radius=1.0, sorting=np.exp(0.6744897501960817 * sigma))
    assert d.sigma == pytest.approx(sigma, rel=1e-9)


def test_samples_are_deterministic_for_a_seed(seed):
    d = make_distribution("lognormal", mean_radius=1.0, std=0.3)
    assert np.array_equal(d.sample(10, seed(7)), d.sample(10, seed(7)))
    assert not np.array_equal(d.sample(10, seed(7)), d.sample(10, seed(8)))


def test_mixture_holds_exact_number_fractions(seed):
    d = make_distribution("mixture", radii=[1.0, 1.4], fractions=[0.5, 0.5])
    r = d.sample(1001, seed(3))
    assert abs((r == 1.0).sum() - 500.5) <= 0.5
    assert d.mean == pytest.approx(1.2)


def test_mass_based_sieve_table_is_converted_to_number_basis():
    # two equal-mass bins: the fine bin holds (ratio of volumes)^-1 times more grains
    d = make_distribution("table", radii=[0.5, 1.0, 2.0], cdf=[0.0, 0.5, 1.0], basis="mass")
    frac_fine = np.interp(np.log(1.0), np.log(d.radii), d.cdf)
    assert frac_fine == pytest.approx(8 / 9, rel=1e-12)


def test_normal_is_truncated_at_positive_radius(seed):
    d = make_distribution("normal", mean_radius=1.0, std=0.8)
    assert d.sample(100_000, seed(1)).min() > 0


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(kind="weibull"), "unknown distribution"),
        (dict(kind="normal"), "exactly one of std or sorting"),
        (dict(kind="normal", std=0.1, sorting=1.1), "exactly one"),
        (dict(kind="lognormal", sorting=0.9), "S0"),
        (dict(kind="mono", mean_radius=-1.0), "mean_radius"),
        (dict(kind="table", radii=[1, 2], cdf=[0.2, 1.0]), "rise from 0 to 1"),
        (dict(kind="mixture", radii=[1, 2], fractions=[1]), "as many fractions"),
    ],
)
def test_bad_parameters_are_refused_by_name(kwargs, msg):
    with pytest.raises(ValueError, match=msg):
        make_distribution(**kwargs)
