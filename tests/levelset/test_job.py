"""The pqs job: a plain config in, the same run as the library call out, picklable both ways; its policy."""

import pickle

import numpy as np
import pytest

from poregas.levelset import CURVE_COLUMNS, run_pqs
from poregas.levelset.geometries import fracture2d, gap2d
from poregas.levelset.job import PQSConfig, plan_pqs, pqs_job
from poregas.levelset.policy import default_ladder, event_steps, interface_snapshot_steps

# a coarse two-disk gap: g = 0.5, 8 cells across it, 10 steps of 0.1 to breakthrough (about 2 s)
COARSE_GAP = {"geometry": "gap2d", "gap": 0.5, "dx": 0.0625, "curvature_start": 3.4, "dkappa": 0.1}


def test_job_repeats_the_library_run_of_its_geometry_and_pickles():
    job = pqs_job(COARSE_GAP)
    geo = gap2d(0.5, 1.0, dx=0.0625)
    direct = run_pqs(geo.psi, geo.grid, curvature_start=3.4, dkappa=0.1, kappa_min=0.4 * 4.0, snapshot_every=1,
                     max_steps=400, **geo.pqs_kwargs())
    for k in CURVE_COLUMNS:
        assert np.array_equal(job.result.curve[k], direct.curve[k]), k
    assert np.array_equal(job.result.phi, direct.phi)
    back = pickle.loads(pickle.dumps(job))
    assert back.summary() == job.summary()
    s = job.summary()
    # exact entry 2/g = 4; at 8 cells across the gap the contact line slides: first-order error, here +7.5 %
    assert s["exact_entry_curvature"] == 4.0 and 4.0 <= s["entry_curvature"] < 4.5
    assert s["dkappa"] == 0.1 and s["curvature_start"] == 3.4 and s["n_steps"] == job.result.n_steps


def test_config_reads_the_cli_option_names_from_a_mapping():
    c = PQSConfig.from_options({"geometry": "fracture2d", "gaps": [0.6, 0.3], "kappa_max": 9.0})
    assert c.gaps == (0.6, 0.3) and c.kappa_max == 9.0 and c.cycle == "drainage" and c.max_steps == 400
    pickle.loads(pickle.dumps(c))


@pytest.mark.parametrize("config, words", [
    ({}, ["give one of --geometry, --packing or --image"]),
    ({"geometry": "gap2d", "image": "a.npy"}, ["give one of"]),
    ({"geometry": "gap2d", "kappa_max": 2.0}, ["--kappa-max 2", "--curvature-start 3.6 (the default here)"]),
    ({"geometry": "fracture2d", "cycle": "both", "kappa_min": 9.0}, ["--kappa-min 9", "--kappa-max"]),
    ({"geometry": "hexagon"}, ["--geometry 'hexagon'", "gap2d"]),
])
def test_bad_configs_are_refused_naming_the_options(config, words):
    with pytest.raises(ValueError) as err:
        plan_pqs(config)
    for w in words:
        assert w in str(err.value)


def test_image_warning_reaches_the_caller_before_a_later_refusal(tmp_path):
    img = np.ones((24, 16), dtype=np.uint8)
    img[4:20, 3:13] = 0                    # PoreSpy's convention read the poregas way: grain all along the faces
    np.save(tmp_path / "inv.npy", img)
    seen = []
    with pytest.raises(ValueError, match="--kappa-max 0.1 is below --curvature-start 0.2"):
        plan_pqs({"image": str(tmp_path / "inv.npy"), "curvature_start": 0.2, "kappa_max": 0.1},
                 on_warning=seen.append)
    assert len(seen) == 1 and "touches no voxel of the x- and x+ faces" in seen[0]


def test_default_ladders_follow_the_exact_entry_curvature():
    start, dk, k_max, k_min = default_ladder(gap2d(0.5, 1.0, dx=0.0625))
    assert (start, dk, k_min) == pytest.approx((3.6, 0.02, 1.6), rel=1e-15)
    assert k_max is None                                                         # ends at breakthrough
    geo = fracture2d((0.6, 0.45, 0.3), 1.0, dx=0.05)
    k_lo, k_hi = 2 / 0.6, 2 / 0.3
    assert default_ladder(geo) == pytest.approx((0.8 * k_lo, 0.04 * k_hi, 1.3 * k_hi, 0.3), rel=1e-15)


def test_fig11_snapshots_are_each_cycles_start_and_the_states_either_side_of_its_events():
    curve = {"step": np.arange(7), "cycle": np.array(["drainage"] * 4 + ["imbibition"] * 3, dtype=object),
             "event": np.array(["", "", "haines", "unconverged", "", "melrose+snap-off", ""], dtype=object)}
    snaps = {s: None for s in range(7)}
    assert event_steps(curve) == [2, 5]
    assert interface_snapshot_steps(curve, snaps, "drainage") == [0, 1, 2]
    assert interface_snapshot_steps(curve, snaps, "imbibition") == [4, 5]       # its start is step 4
    assert interface_snapshot_steps(curve, {0: None, 2: None}, "drainage") == [0, 2]   # only steps kept
    drained = {k: v[:4] for k, v in curve.items()}
    assert interface_snapshot_steps(drained, snaps, "imbibition") == []                # no such cycle


def test_job_in_a_spawned_worker_gives_the_in_process_run():
    import functools
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    config = PQSConfig.from_options(COARSE_GAP)
    # "spawn": a fresh interpreter, as a Dask worker is (no state inherited by fork)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(functools.partial(pqs_job, config)).result(timeout=300)
    local = pqs_job(config)
    assert remote.summary() == local.summary()
    for k in CURVE_COLUMNS:
        assert np.array_equal(remote.result.curve[k], local.result.curve[k]), k
    assert np.array_equal(remote.result.phi, local.result.phi)


def test_the_cli_offers_exactly_the_geometries_the_job_builds():
    from poregas.cli.pqs import GEOMETRIES as CLI_GEOMETRIES
    from poregas.levelset.job import GEOMETRIES

    assert CLI_GEOMETRIES == GEOMETRIES        # the CLI keeps its own copy so that it starts without numba


def test_a_config_mapping_with_an_unknown_option_is_refused_naming_it():
    # a sweep's misspelt key must not be dropped silently
    with pytest.raises(ValueError, match="pqs: unknown option 'gapp'"):
        PQSConfig.from_options({"geometry": "gap2d", "gapp": 0.5})
