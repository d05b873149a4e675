"""poregas.packing.job: ``poregas pack`` as a picklable job with the command's validation."""

from __future__ import annotations

import functools
import math
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from poregas.packing import generate_packing, make_distribution
from poregas.packing.job import PackConfig, PackJobResult, pack_job


def _same_pack(a, b) -> bool:
    """Bit-for-bit equal packs (centres, radii, box lengths and periodicity)."""
    return (np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)
            and np.array_equal(a.box.lengths, b.box.lengths) and np.array_equal(a.box.periodic, b.box.periodic))


def test_pack_job_makes_the_generator_s_pack_for_the_options(seed):
    config = PackConfig(n=120, distribution="normal", std=0.2, seed=seed(3))
    res = pack_job(config)
    want = generate_packing(120, distribution=make_distribution("normal", std=0.2), seed=seed(3))
    assert _same_pack(res.packing, want)
    assert res.config is config and res.jammed


def test_pack_job_pickles_and_its_result_round_trips(seed):
    config = PackConfig(n=80, porosity=0.45, seed=seed(1))
    job = pickle.loads(pickle.dumps(functools.partial(pack_job, config)))
    assert job.args[0] == config
    res = job()
    back = pickle.loads(pickle.dumps(res))
    assert isinstance(back, PackJobResult) and back.config == config
    assert _same_pack(back.packing, res.packing) and back.summary() == res.summary()


def test_pack_job_in_a_worker_process_gives_the_in_process_pack(seed):
    config = PackConfig(n=100, distribution="lognormal", std=0.3, seed=seed(7))
    # "spawn": a fresh interpreter, as a Dask worker is (no state inherited by fork)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(functools.partial(pack_job, config)).result(timeout=300)
    local = pack_job(config)
    assert _same_pack(remote.packing, local.packing)
    assert remote.summary() == local.summary()


def test_pack_summary_holds_the_stats_and_the_job_s_parameters(seed):
    res = pack_job(PackConfig(n=60, porosity=0.5, seed=seed(2)))
    s = res.summary()
    assert s == res.packing.stats() | {"distribution": "mono", "seed": seed(2),
                                        "box": list(res.packing.box.lengths), "jammed": False,
                                        "porosity_target": 0.5, "method": "jam", "coordination": None}
    assert s["porosity"] == pytest.approx(0.5, abs=1e-12)  # a porosity target is met to round-off


def test_pack_summary_names_the_2d_default_distribution(seed):
    assert pack_job(PackConfig(n=40, dim=2, seed=seed(0))).summary()["distribution"] == "bidisperse 1:1.4"


def test_pack_config_from_options_takes_toml_spellings_and_lists():
    a = PackConfig.from_options({"n": 50, "distribution": "mixture", "radii": [1, 2], "fractions": [0.5, 0.5]})
    b = PackConfig.from_options({"n": 50, "distribution": "mixture", "radii": (1.0, 2.0), "fractions": (0.5, 0.5)})
    assert a == b and a.radii == (1.0, 2.0) and hash(a) == hash(b)
    assert PackConfig.from_options({"mean-radius": 2}).mean_radius == 2.0


def test_pack_config_from_options_takes_a_namespace_s_fields_and_ignores_its_other_attributes():
    import argparse

    ns = argparse.Namespace(n=70, dim=2, seed=3, out="x", quiet=True, func=print)
    assert PackConfig.from_options(ns) == PackConfig(n=70, dim=2, seed=3)


def test_pack_config_from_options_refuses_an_unknown_option_naming_the_known_ones():
    with pytest.raises(ValueError, match=r"pack: unknown option 'grains' \(known: aspect, basis, dim, distribution"):
        PackConfig.from_options({"grains": 10})


def test_pack_job_takes_a_mapping(seed):
    assert _same_pack(pack_job({"n": 50, "seed": seed(4)}).packing, pack_job(PackConfig(n=50, seed=seed(4))).packing)


@pytest.mark.parametrize(
    "options, error, message",
    [
        ({"n": 0}, ValueError, "--n: must be >= 1, got 0"),
        ({"n": 2.5}, TypeError, "--n: must be an integer, got float 2.5"),
        ({"n": True}, TypeError, "--n: must be an integer, got bool"),
        ({"seed": -1}, ValueError, "--seed: must be >= 0 (seeds are non-negative integers), got -1"),
        ({"dim": 4}, ValueError, "--dim: must be 2 or 3, got 4"),
        ({"distribution": "gamma"}, ValueError, "--distribution: must be one of mono, normal, lognormal"),
        ({"distribution": "normal", "std": -0.1}, ValueError, "--std: must be a number >= 0, got -0.1"),
        ({"distribution": "normal", "std": "0.1"}, TypeError, "--std: must be a number, got str '0.1'"),
        ({"distribution": "normal", "sorting": math.nan}, ValueError, "--sorting: must be finite, got nan"),
        ({"distribution": "normal", "std": 0.1, "sorting": 1.2}, ValueError, "--sorting: not allowed with --std"),
        ({"distribution": "normal"}, ValueError, "exactly one of std or sorting"),
        ({"distribution": "lognormal", "sorting": 0.9}, ValueError, "S0"),
        ({"mean_radius": 0}, ValueError, "--mean-radius: must be a positive number, got 0"),
        ({"porosity": 1.2}, ValueError, "--porosity: must be between 0 and 1, got 1.2"),
        ({"porosity": 0}, ValueError, "--porosity: must be a positive number, got 0"),
        ({"std": 0.2}, ValueError, "--std given without --distribution: need --distribution normal or lognormal"),
        ({"distribution": "mono", "std": 0.2}, ValueError, "--std does not apply to --distribution mono"),
        ({"distribution": "mixture", "radii": [1, 2], "fractions": [0.5, 0.6]}, ValueError,
         "--fractions must sum to 1 (number fractions of --radii), they sum to 1.1"),
        ({"distribution": "mixture", "radii": [1, 2], "fractions": [1]}, ValueError,
         "--radii has 2 values but --fractions has 1"),
        ({"distribution": "mixture", "radii": [1, 2]}, ValueError, "--distribution mixture needs --radii and --fractions"),
        ({"distribution": "mixture", "radii": [], "fractions": []}, ValueError, "--radii: must list at least one number"),
        ({"distribution": "mixture", "radii": [1, -2], "fractions": [0.5, 0.5]}, ValueError,
         "--radii: must be a positive number, got -2"),
        ({"distribution": "table"}, ValueError, "--distribution table needs --table CSV"),
        ({"distribution": "table", "table": "no-such-file.csv"}, ValueError, "--table: file not found: no-such-file.csv"),
        ({"n": 10**12}, ValueError, "--n = 1000000000000: a pack of"),
    ],
)
def test_pack_config_refuses_what_the_command_refuses_in_one_line(options, error, message):
    with pytest.raises(error) as info:
        PackConfig(**options)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_pack_config_refuses_a_table_that_is_a_folder_naming_the_option(tmp_path):
    with pytest.raises(ValueError, match=r"^--table .*: cannot read it: Is a directory$"):
        PackConfig(distribution="table", table=str(tmp_path))


def test_pack_config_refuses_a_table_that_is_not_text_naming_the_option(tmp_path):
    path = tmp_path / "sieve.csv"
    path.write_bytes(b"radius,cdf\n1,0\n\xff\xfe,1\n")
    with pytest.raises(ValueError, match=r"^--table .*sieve.csv: not a text file \(not UTF-8\)$"):
        PackConfig(distribution="table", table=str(path))


def test_pack_job_names_porosity_below_jamming_by_its_option(seed):
    with pytest.raises(ValueError, match=r"^--porosity 0.3 is below what this pack jams at \(0\.3"):
        pack_job(PackConfig(n=100, porosity=0.3, seed=seed(0)))
