"""poregas.study.study_job: ``poregas study`` as a picklable job with the command's validation."""

from __future__ import annotations

import functools
import math
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from poregas.study import StudyConfig, StudyResult, default_sediments, study_job

# 400 grains a sediment: the quick set's widest distribution (packs 56/57) leaves its two largest grains room
# in the periodic cell for all but ~5 in 100,000 samples (0.16 % fail at 300 grains: too few for them)
N = 400


@pytest.fixture(scope="module")
def runs(seed):
    """The same study run in a fresh worker process (spawned, as a Dask worker is) and in this one."""
    config = StudyConfig(n=N, seed=seed(2), sources=3)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        future = pool.submit(functools.partial(study_job, config))  # runs beside the local one
        local = study_job(config)
        remote = future.result(timeout=600)
    return config, local, remote


def _same_array(x, y) -> bool:
    """Equal arrays, NaN equal to NaN in float ones."""
    x, y = np.asarray(x), np.asarray(y)
    return x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f")


def _same_curves(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(_same_array(a[c], b[c]) for c in a)


def _same_result(a: StudyResult, b: StudyResult) -> bool:
    """Equal studies: summaries (tables, comparisons, parameters) and every curve and throat array."""
    curves = all(_same_curves(a.curves[k], b.curves[k]) and _same_curves(a.curves_no_rings[k], b.curves_no_rings[k])
                 and _same_array(a.throat_radii[k], b.throat_radii[k]) for k in a.curves)
    finite = _same_curves(a.finite_curve, b.finite_curve)
    # repr: every float to full precision, NaN equal to NaN
    return (repr(a.summary()) == repr(b.summary()) and a.curves.keys() == b.curves.keys()
            and curves and finite and a.finite_summary == b.finite_summary)


def test_study_job_in_a_worker_process_gives_the_in_process_study(runs):
    _, local, remote = runs
    assert _same_result(local, remote)


def test_study_job_pickles_and_its_result_round_trips(runs):
    config, local, _ = runs
    job = pickle.loads(pickle.dumps(functools.partial(study_job, config)))
    assert job.func is study_job and job.args == (config,)
    back = pickle.loads(pickle.dumps(local))
    assert _same_result(back, local) and back.seconds == local.seconds


def test_study_result_records_the_config_s_sediments_seed_and_time(runs):
    config, local, _ = runs
    assert local.sediments == config.sediments() and [s.n for s in local.sediments] == [N] * 7
    assert local.seed == config.seed and local.full is False
    assert list(local.table["sediment"]) == [s.name for s in default_sediments()]
    assert 0 < local.seconds < 600


def test_study_summary_has_the_keys_of_summary_json(runs):
    summary = runs[1].summary()
    assert list(summary) == ["table", "columns", "comparisons", "porosity_effect", "paper_claims", "finite_subbox",
                             "sediments", "full", "seed", "realisations"]
    assert summary["sediments"][0] == {"name": "mono", "n": N, "distribution": "mono", "mean_radius": 1.0,
                                       "std": 0.0, "porosity": None, "paper_pack": None}


def test_study_config_gives_the_default_sizes_without_n():
    assert [s.n for s in StudyConfig().sediments()] == [s.n for s in default_sediments()]
    assert [s.n for s in StudyConfig(full=True).sediments()] == [s.n for s in default_sediments(True)]


def test_study_config_from_options_takes_toml_spellings_and_refuses_unknown_keys():
    assert StudyConfig.from_options({"n": 300, "dc": 0.1, "seed": 4}) == StudyConfig(n=300, dc=0.1, seed=4)
    assert StudyConfig.from_options({"dc": 1}).dc == 1.0
    with pytest.raises(ValueError, match=r"^study: unknown option 'grains' \(known: dc, full, n, realisations, seed, sources\)$"):
        StudyConfig.from_options({"grains": 300})


@pytest.mark.parametrize(
    "options, error, message",
    [
        ({"n": 10}, ValueError, "--n must be >= 100 for a meaningful network, got 10"),
        ({"n": 300.0}, TypeError, "--n must be an integer, got float 300.0"),
        ({"sources": 0}, ValueError, "--sources must be >= 1, got 0"),
        ({"seed": -2}, ValueError, "--seed must be >= 0 (seeds are non-negative integers), got -2"),
        ({"dc": 0.0}, ValueError, "--dc must be > 0 and finite, got 0.0"),
        ({"dc": math.inf}, ValueError, "--dc must be > 0 and finite, got inf"),
        ({"dc": math.nan}, ValueError, "--dc must be > 0 and finite, got nan"),
        ({"dc": "0.1"}, TypeError, "--dc must be a number, got str '0.1'"),
        ({"full": "yes"}, TypeError, "--full must be true or false, got str 'yes'"),
    ],
)
def test_study_config_refuses_what_the_command_refuses_in_one_line(options, error, message):
    with pytest.raises(error) as info:
        StudyConfig(**options)
    assert str(info.value) == message


def test_study_on_the_dask_engine_gives_the_study_run_one_sediment_after_another(runs):
    # two worker threads of a LocalCluster (the engine of --full and of poregas sweep; processes=False spares the
    # spawn, and the spawned-worker result is the test above): the sediments finish in any order, the result
    # must be the serial one, number for number
    from poregas.sweep import Engine

    config, local, _ = runs
    with Engine(workers=2, processes=False) as engine:
        parallel = study_job(config, engine=engine)
    assert _same_result(parallel, local)
    assert (parallel.sources, parallel.dc) == (config.sources, config.dc)


def test_study_on_the_engine_names_the_sediment_it_cannot_pack():
    from poregas.study import Sediment, run_study
    from poregas.sweep import Engine

    seds = [Sediment("two", 2, "mono", 1.0, 0.0), Sediment("three", 3, "mono", 1.0, 0.0)]
    with Engine(workers=1, processes=False) as engine, pytest.raises(ValueError, match=r"^sediment two \(2 grains\)"):
        run_study(seds, engine=engine)



@pytest.fixture(scope="module")
def realisations(seed):
    """Two sediments of 200 grains, two realisations each, and the same study with one realisation."""
    from poregas.study import Sediment, run_study

    seds = [Sediment("mono", 200, "mono", 1.0, 0.0), Sediment("S0~1.25", 200, "normal", 1.0, 0.33)]
    return seds, run_study(seds, seed=seed(5), sources=3, realisations=2), run_study(seds, seed=seed(5), sources=3)


def test_a_study_of_several_realisations_tabulates_the_mean_and_spread_of_independent_packs(realisations, seed):
    # the second realisation recomputed on its own from its documented seed, the first is the one-realisation
    # study: the table is their mean and sample standard deviation, the curves the first's
    from poregas.study import SPREAD_COLUMNS, realisation_seed, study_sediment

    seds, many, one = realisations
    roots = np.random.SeedSequence(seed(5)).spawn(len(seds))
    for i, sed in enumerate(seds):
        rows = [{k: one.table[k][i] for k in one.table},
                study_sediment(sed, realisation_seed(roots[i], 1), sources=3)["row"]]
        assert rows[0]["porosity"] != rows[1]["porosity"]  # two different packs
        for col in SPREAD_COLUMNS:
            x = np.array([r[col] for r in rows], float)
            assert many.table[col][i] == pytest.approx(x.mean(), rel=1e-5)
            assert many.table[f"{col}_sd"][i] == pytest.approx(x.std(ddof=1), rel=1e-5, abs=1e-12)
        assert many.table["realisations"][i] == 2
        assert _same_curves(many.curves[sed.name], one.curves[sed.name])
    assert many.summary()["realisations"] == 2 and "realisations" not in one.table


def test_a_study_s_curve_spread_brackets_each_realisation_s_saturation_on_average(realisations):
    seds, many, _ = realisations
    for sed in seds:
        band = many.curve_spread[sed.name]
        assert np.all(np.diff(band["curvature"]) > 0)
        assert np.isin(many.curves[sed.name]["curvature"], band["curvature"]).all()
        assert np.all(band["sw_std"] >= 0) and np.all((band["sw_mean"] >= 0) & (band["sw_mean"] <= 1))
        assert np.max(band["sw_std"]) > 0  # different packs drain differently somewhere along the curve


def test_a_study_of_several_realisations_writes_the_spread_and_reports_it(realisations, tmp_path):
    from poregas.cli.study import write

    _, many, _ = realisations
    write(many, tmp_path)
    spread = np.genfromtxt(tmp_path / "curves" / "drainage_mono_spread.csv", delimiter=",", names=True)
    assert list(spread.dtype.names) == ["curvature", "sw_mean", "sw_std"]
    np.testing.assert_allclose(spread["sw_mean"], many.curve_spread["mono"]["sw_mean"], rtol=1e-6)
    page = (tmp_path / "report.html").read_text()
    assert "Realisations" in page and "Threshold C = κR̄ (std. dev.)" in page and "--realisations" in page


def test_a_study_refuses_fewer_than_one_realisation():
    with pytest.raises(ValueError, match=r"^--realisations must be >= 1, got 0$"):
        StudyConfig(realisations=0)
