"""The public boundary of ``generate_packing``: types, ranges, memory, progress bar."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.packing import _kernels
from poregas.packing import generate as generate_module
from poregas.packing.generate import check_memory, generate_packing, memory_estimate


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(n=100, mean_radius="1"), TypeError, "mean_radius must be a number, got str"),
        (dict(n=100, mean_radius=float("nan")), ValueError, "mean_radius must be finite and > 0"),
        (dict(n=100, mean_radius=None), TypeError, "mean_radius must be a number"),
        (dict(n="100"), TypeError, "n must be an integer, got str"),
        (dict(n=True), TypeError, "n must be an integer"),
        (dict(n=100, dim=3.0), ValueError, "dim must be 2 or 3"),
        (dict(n=100, distribution="normal", std="0.3"), TypeError, "std must be a number"),
        (dict(n=100, distribution="normal", std=-0.3), ValueError, "std must be finite and >= 0"),
        (dict(n=100, distribution="normal", sorting=0.9), ValueError, "sorting must be finite and >= 1"),
        (dict(n=100, seed=-1), ValueError, "seed must be >= 0, got -1"),
        (dict(n=100, seed=1.5), TypeError, "seed must be an integer >= 0, a numpy Generator or None"),
        (dict(n=100, seed="a"), TypeError, "seed must be an integer"),
        (dict(n=100, porosity=1.0), ValueError, "porosity must be finite and > 0 and < 1"),
        (dict(n=100, porosity=0.0), ValueError, "porosity must be"),
        (dict(n=100, porosity="0.4"), TypeError, "porosity must be a number"),
        (dict(n=100, porosity=0.4, target_fraction=0.6), ValueError, "porosity or target_fraction"),
        (dict(n=100, force_tol="a"), TypeError, "force_tol must be a number"),
        (dict(n=100, overlap_tol=-1.0), ValueError, "overlap_tol must be finite and > 0"),
        (dict(n=100, max_steps=0), ValueError, "max_steps must be >= 1"),
        (dict(n=100, max_steps=10.5), ValueError, "max_steps must be an integer"),
        (dict(n=100, progress="yes"), TypeError, "progress must be True or False"),
        (dict(n=100, distribution="mixture", distribution_options=[1, 2]), TypeError, "distribution_options must be a dict"),
        (dict(radii=["a", "b"]), TypeError, "radii must be an array of numbers"),
    ],
)
def test_a_bad_argument_is_refused_with_a_message_naming_it(kwargs, error, message):
    with pytest.raises(error, match=message):
        generate_packing(**kwargs)


def test_more_grains_than_the_machine_holds_are_refused_before_allocating():
    # 10^12 grains need ~2 PB; the refusal comes from the estimate, not from a failed allocation
    with pytest.raises(ValueError, match=r"n = 1000000000000: a pack of 1,000,000,000,000 grains needs about .* GiB, "
                                         r"more than this machine's .* GiB of memory"):
        generate_packing(10**12)


def test_memory_estimate_covers_the_measured_peak_with_a_margin():
    # measured peak above the interpreter: 1.06 kB/grain (10^4 equal spheres), 1.10 kB/grain (10^5)
    for n, measured in ((10_000, 1.06e3), (100_000, 1.10e3)):
        assert memory_estimate(n) - memory_estimate(0) >= 1.5 * measured * n
    check_memory(100_000)  # a 10^5 pack fits any machine that runs the tests


def test_progress_bar_counts_to_100_percent(capsys):
    generate_packing(200, seed=0, progress=True)
    err = capsys.readouterr().err
    assert "packing" in err and "100%" in err and "FIRE steps" in err


def test_a_numpy_integer_n_and_generator_seed_are_accepted():
    pack = generate_packing(np.int64(150), seed=np.random.default_rng(1))
    assert pack.n == 150
