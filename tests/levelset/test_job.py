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
    import argparse

    from poregas.cli.pqs import register
    from poregas.levelset.job import GEOMETRIES

    sub = argparse.ArgumentParser().add_subparsers()
    register(sub)
    action = next(a for a in sub.choices["pqs"]._actions if "--geometry" in a.option_strings)
    assert tuple(action.choices) == GEOMETRIES
    with pytest.raises(ValueError, match=r"--geometry 'hexagon': not a built-in geometry; use one of gap2d, slit2d"):
        plan_pqs({"geometry": "hexagon"})


@pytest.mark.parametrize("options, error, message", [
    ({"geometry": "gap2d", "dx": -0.1}, ValueError, "--dx: must be a positive number, got -0.1"),
    ({"geometry": "gap2d", "gap": "0.5"}, TypeError, "--gap: must be a number, got str '0.5'"),
    ({"geometry": "fracture2d", "gaps": [0.6, 0]}, ValueError, "--gaps: must be a positive number, got 0"),
    ({"geometry": "gap2d", "cycle": "up"}, ValueError, "--cycle: must be one of drainage, imbibition, both, got 'up'"),
    ({"geometry": "gap2d", "max_steps": 0}, ValueError, "--max-steps: must be >= 1, got 0"),
    ({"geometry": "gap2d", "inlet": "w-"}, ValueError, "--inlet: must be one of x-, x+, y-, y+, z-, z+, got 'w-'"),
    ({"image": "a.raw", "shape": [4, 0]}, ValueError, "--shape: must be >= 1, got 0"),
    ({"image": "a.raw", "dtype": "int64"}, ValueError, "--dtype int64: not a raw image type; use one of uint8, int8"),
    ({"geometry": "gap2d", "open_faces": "no"}, TypeError, "--open-faces: must be true or false, got str 'no'"),
    ({"geometry": "gap2d", "kappa_min": float("nan")}, ValueError, "--kappa-min: must be finite, got nan"),
])
def test_pqs_config_refuses_a_bad_value_on_construction_naming_the_option(options, error, message):
    with pytest.raises(error) as info:
        PQSConfig.from_options(options)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_pqs_config_round_trips_through_pickle_and_a_plain_dict():
    import dataclasses

    config = PQSConfig.from_options({**COARSE_GAP, "cycle": "both", "kappa_min": 1.0, "snapshot_every": 2})
    assert pickle.loads(pickle.dumps(config)) == config
    row = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}  # as TOML gives
    assert PQSConfig.from_options(row) == config
    frac = PQSConfig.from_options({"geometry": "fracture2d", "gaps": [0.6, 0.3]})
    assert PQSConfig.from_options(dataclasses.asdict(frac)) == frac


@pytest.mark.parametrize("options, message", [
    ({"geometry": "tube3d", "gap": 0.2}, "--gap is not used by --geometry tube3d (only by gap2d, throat3); drop --gap"),
    ({"geometry": "finney75", "radius": 2.0}, "--radius is not used by --geometry finney75 (only by gap2d, slit2d"),
    ({"geometry": "gap2d", "sub_box": (0, 1, 0, 1)}, "--sub-box is not used by --geometry gap2d (only by --packing"),
    ({"packing": "p.xyzr", "shape": (4, 4)}, "--shape is not used by --packing (only by --image); drop --shape"),
    ({"image": "a.npy", "dtype": "uint8"}, "--dtype is used only with --shape (raw --image files); drop --dtype"),
    ({"throats": "p.xyzr", "width": 0.3}, "--width is not used by --throats (only by slit2d); drop --width"),
    ({"throats": "p.xyzr", "kappa_max": 9.0}, "--kappa-max is not used by --throats (each throat's ladder is its own"),
    ({"throats": "p.xyzr", "open_faces": True}, "--open-faces is not used by --throats"),
])
def test_options_the_chosen_input_ignores_are_refused_naming_them(options, message):
    from poregas.levelset.job import check_option_users

    with pytest.raises(ValueError) as info:
        check_option_users(options)
    assert str(info.value).startswith(message)
    if "throats" not in options:                      # a sweep's config is refused the same way
        with pytest.raises(ValueError, match=message.split(" (")[0]):
            plan_pqs(options)


def test_snapshots_are_kept_every_step_in_2d_and_every_fifth_in_3d():
    from poregas.levelset.geometries import tube3d
    from poregas.levelset.policy import default_snapshot_every

    assert default_snapshot_every(gap2d(0.5, 1.0, dx=0.125)) == 1
    assert default_snapshot_every(tube3d(1.0, dx=0.25)) == 5
    assert plan_pqs(COARSE_GAP).snapshot_every == 1
    assert plan_pqs({**COARSE_GAP, "snapshot_every": 3}).snapshot_every == 3


def test_the_3d_surface_is_drawn_at_the_first_breakthrough_only_if_its_phi_was_kept():
    from poregas.levelset.policy import breakthrough_snapshot_step

    curve = {"step": np.array([0, 1, 2, 3]), "event": np.array(["", "haines", "breakthrough", "breakthrough"])}
    assert breakthrough_snapshot_step(curve, {0: None, 2: None}) == 2
    assert breakthrough_snapshot_step(curve, {0: None, 3: None}) is None     # the first breakthrough was not kept
    assert breakthrough_snapshot_step({"step": np.arange(2), "event": np.array(["", ""])}, {0: None}) is None


# -- pqs --throats as a job ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def throat_pack(tmp_path_factory):
    """A 150-sphere periodic pack in a file, and a finite copy of it (no box line)."""
    from poregas.packing import generate_packing, write_packing

    folder = tmp_path_factory.mktemp("throats")
    write_packing(folder / "pack.xyzr", generate_packing(150, seed=5))
    text = (folder / "pack.xyzr").read_text()
    (folder / "finite.xyzr").write_text("".join(ln for ln in text.splitlines(True) if not ln.startswith("# box")))
    return str(folder / "pack.xyzr"), str(folder / "finite.xyzr")


def test_throats_config_round_trips_through_pickle_and_a_plain_dict(throat_pack):
    import dataclasses

    from poregas.levelset.throats_job import ThroatsConfig

    config = ThroatsConfig(throat_pack[0], sample=3, seed=2, dx=0.05, sub_box=[1, 5, 1, 5, 1, 5], sw_tol=1e-3,
                           window=30)
    assert pickle.loads(pickle.dumps(config)) == config
    row = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}  # as TOML gives
    assert ThroatsConfig.from_options(row) == config
    assert ThroatsConfig.from_options({"throats": throat_pack[0], "sw-tol": 1e-3}).sw_tol == 1e-3
    assert ThroatsConfig.from_options({"throats": "p", "sample": None}).sample == 10     # an option not given


@pytest.mark.parametrize("options, error, message", [
    ({"sample": 0}, ValueError, "--sample: must be >= 1, got 0"),
    ({"seed": -1}, ValueError, "--seed: must be >= 0 (seeds are non-negative integers), got -1"),
    ({"dx": 0}, ValueError, "--dx: must be a positive number, got 0"),
    ({"sw_tol": -1e-4}, ValueError, "--sw-tol: must be a positive number"),
    ({"window": 0.5}, TypeError, "--window: must be an integer, got float 0.5"),
    ({"sub_box": [0, "a"]}, TypeError, "--sub-box: must be a number, got str 'a'"),
])
def test_throats_config_refuses_what_the_command_refuses_in_one_line(options, error, message):
    from poregas.levelset.throats_job import ThroatsConfig

    with pytest.raises(error) as info:
        ThroatsConfig("pack.xyzr", **options)
    assert message in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ValueError, match="pqs --throats: unknown option 'samples'"):
        ThroatsConfig.from_options({"throats": "p", "samples": 3})


def test_throats_job_refuses_a_2d_pack_and_a_finite_pack_without_a_sub_box(tmp_path, throat_pack):
    from poregas.levelset.throats_job import throats_job
    from poregas.packing import generate_packing, write_packing

    write_packing(tmp_path / "disks.xyzr", generate_packing(40, dim=2, seed=1))
    with pytest.raises(ValueError, match=r"^--throats: needs a 3D sphere pack$"):
        throats_job({"throats": str(tmp_path / "disks.xyzr")})
    with pytest.raises(ValueError, match=r"^--throats .*finite.xyzr: a finite pack .* needs --sub-box inside it"):
        throats_job({"throats": throat_pack[1]})
    with pytest.raises(ValueError, match=r"^--throats: .*nope.xyzr: no such file$"):
        throats_job({"throats": str(tmp_path / "nope.xyzr")})


def test_throats_job_in_a_spawned_worker_gives_the_library_s_table(throat_pack, seed):
    import functools
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from poregas.levelset.throats import throat_entry_curvatures
    from poregas.levelset.throats_job import ThroatsConfig, throats_job
    from poregas.network import extract_network
    from poregas.packing import read_packing

    # one throat on a coarse grid with a loose steady state: about 5 s a run
    config = ThroatsConfig(throat_pack[0], sample=1, seed=seed(1), dx=0.1, sw_tol=1e-3, window=30)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(functools.partial(throats_job, config)).result(timeout=600)
    pack = read_packing(throat_pack[0])
    want = throat_entry_curvatures(extract_network(pack), pack, sample=1, seed=seed(1), dx=0.1, sw_tol=1e-3, window=30)
    cols = remote.table.columns
    assert list(cols) == list(want.columns)
    for k in cols:
        if k != "seconds":
            assert np.array_equal(cols[k], want.columns[k]), k
    assert remote.table.fitted_constant == want.fitted_constant and remote.table.dx == 0.1
    s = remote.summary()
    assert (s["n_throats"], s["n_entered"], s["sample"], s["seed"], s["r_avg"]) == (1, 1, 1, seed(1), 1.0)
    # the two-ladder search brackets the entry within one coarse step (4 % of 2 R / r_inscribed)
    gap = cols["c_pqs"][0] - cols["c_pqs_below"][0]
    assert 0 < gap <= 0.04 * cols["c_inscribed"][0] + 1e-12
    assert s["fitted_constant"] == pytest.approx(cols["c_inscribed"][0] - cols["c_pqs"][0], rel=1e-12)


def test_a_config_mapping_with_an_unknown_option_is_refused_naming_it():
    # a sweep's misspelt key must not be dropped silently
    with pytest.raises(ValueError, match="pqs: unknown option 'gapp'"):
        PQSConfig.from_options({"geometry": "gap2d", "gapp": 0.5})


# -- --method morphological and --warm-start ------------------------------------------------------------------

@pytest.fixture(scope="module")
def cold_gap():
    """The cold PQS run of the coarse gap (10 steps, about 2 s)."""
    return pqs_job(COARSE_GAP)


def test_morphological_job_enters_a_slit_where_the_disk_of_the_middle_row_fits_and_reports_as_pqs(cold_gap):
    from poregas.levelset.geometries import slit2d

    # slit2d: w = 0.5; the deepest cell row is w/2 - min |y| deep (y the cell centres), so the 2-D disk
    # (kappa = 1/r) enters at 1/(0.25 - min |y|): 2/w when a row lies on the mid-line, 4.21 on 20 cells
    for dx in (0.05, 0.025):
        job = pqs_job({"geometry": "slit2d", "method": "morphological", "dx": dx, "dkappa": 0.05})
        k_star = 1 / (0.25 - np.min(np.abs(slit2d(0.5, 1.0, dx=dx).grid.axes()[1])))
        k = job.result.curve["curvature"]
        assert job.result.entry_curvature == k[k >= k_star][0] and k[k >= k_star][0] - job.dkappa < k_star
    pqs_like = cold_gap.summary()
    s = job.summary()
    assert set(pqs_like) <= set(s) and s["method"] == "morphological" and not s["warm_start"]
    assert list(job.result.curve) == list(CURVE_COLUMNS) and s["unconverged_steps"] == 0
    assert s["entry_relative_error"] == pytest.approx(job.result.entry_curvature / 4.0 - 1, rel=1e-12)


def test_warm_started_pqs_enters_the_gap_where_the_cold_run_enters_in_fewer_steps(cold_gap):
    cold = cold_gap
    warm = pqs_job({**COARSE_GAP, "warm_start": True})
    s = warm.summary()
    # 2-D: the bound is the disk through the gap, half a cell diagonal larger than the morphological one
    assert s["warm_bound"] == pytest.approx(1 / (1 / s["warm_morph_entry"] + 0.5 * np.sqrt(2) * 0.0625), rel=1e-12)
    assert 3.4 < s["warm_start_curvature"] <= s["warm_bound"] < cold.result.entry_curvature <= s["warm_morph_entry"]
    assert not s["warm_fallback"] and s["warm_seed_cells"] > 0
    assert abs(warm.result.entry_curvature - cold.result.entry_curvature) <= 0.1 + 1e-9   # one ladder step
    assert warm.result.n_steps < cold.result.n_steps
    assert warm.result.curve["curvature"][0] == s["warm_start_curvature"]


def test_a_warm_start_whose_first_step_breaks_through_is_repeated_cold(monkeypatch, cold_gap):
    import poregas.levelset.warmstart as W

    monkeypatch.setattr(W, "warm_start_point", lambda *a, **k: 6.0)   # a bound above the PQS entry
    job = pqs_job({**COARSE_GAP, "warm_start": True})
    assert job.plan.warm.start == pytest.approx(6.0) and job.plan.warm.fallback
    cold = cold_gap
    assert job.result.entry_curvature == cold.result.entry_curvature
    np.testing.assert_array_equal(job.result.curve["sw"], cold.result.curve["sw"])


@pytest.mark.parametrize("options, message", [
    ({"method": "morphological", "cycle": "both"}, "--method morphological does drainage only, not --cycle both"),
    ({"method": "morphological", "warm_start": True}, "--warm-start starts a PQS run from the morphological pass"),
    ({"warm_start": True, "cycle": "imbibition", "curvature_start": 5.0}, "--warm-start starts a drainage"),
    ({"warm_fraction": 0.7}, "--warm-fraction is used only with --warm-start"),
])
def test_method_and_warm_start_options_that_cannot_work_are_refused(options, message):
    with pytest.raises(ValueError, match=message):
        plan_pqs({"geometry": "gap2d", "dx": 0.125, **options})


@pytest.mark.parametrize("options, error, message", [
    ({"method": "spheres"}, ValueError, "--method: must be one of pqs, morphological, got 'spheres'"),
    ({"warm_start": 1}, TypeError, "--warm-start: must be true or false, got int 1"),
    ({"warm_fraction": 1.5}, ValueError, "--warm-fraction: must be in (0, 1], got 1.5"),
])
def test_method_options_are_checked_on_construction(options, error, message):
    with pytest.raises(error) as info:
        PQSConfig.from_options({"geometry": "gap2d", **options})
    assert message in str(info.value)
