"""poregas.drainage.job: ``poregas drain`` as a picklable job with the command's validation."""

from __future__ import annotations

import dataclasses
import functools
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.drainage.job import DrainConfig, DrainJobResult, drain_job
from poregas.network import extract_network
from poregas.packing import generate_packing, read_packing, write_packing


def _same_curve(a, b) -> bool:
    """Two drainage curves with the same columns, bit for bit."""
    return list(a) == list(b) and all(np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes() for k in a)


def _same_summary(a: dict, b: dict) -> bool:
    """Equal summaries, NaN where NaN (a 2D periodic pack never wraps its gas: NaN wrap curvature)."""
    def same(x, y):
        return x == y or (isinstance(x, float) and isinstance(y, float) and x != x and y != y)

    return list(a) == list(b) and all(same(a[k], b[k]) for k in a)


def _same_drainage(a, b) -> bool:
    return (_same_curve(a.curve, b.curve) and _same_summary(a.summary(), b.summary())
            and all(np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True)
                    for k in ("sources", "drain_step", "connected_until", "invasion_curvature", "trapped")))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A 200-sphere periodic pack (about 1 s to make) and a 2D pack of 200 disks, written to files."""
    folder = tmp_path_factory.mktemp("packs")
    write_packing(folder / "pack3.xyzr", generate_packing(200, seed=3))
    write_packing(folder / "pack2.xyzr", generate_packing(200, dim=2, seed=4))
    return str(folder / "pack3.xyzr"), str(folder / "pack2.xyzr")


def test_drain_job_drains_a_periodic_network_as_the_library_does(files, seed):
    config = DrainConfig(files[0], sources=3, seed=seed(2), dc=0.1)
    res = drain_job(config)
    net = extract_network(read_packing(files[0]))
    want = drain(net, sources=3, seed=seed(2), dc=0.1)
    assert _same_drainage(res.drainage, want) and not res.finite and res.warnings == []
    # water leaves only while its cluster wraps the cell, so some is trapped for good
    sw = np.asarray(res.drainage.curve["sw"])
    assert 0 < res.drainage.sw_irreducible_pores < sw[0] <= 1


def test_drain_job_drains_a_finite_sub_box_from_its_inlet_to_its_outlet(files):
    config = DrainConfig(files[0], sub_box=(0, 6, 0, 6, 0, 6), inlet="y-", outlet="y+", no_rings=True)
    res = drain_job(config)
    net = extract_network(read_packing(files[0]), sub_box=[0, 6, 0, 6, 0, 6])
    want = drain(net, inlet="y-", outlet="y+", rings=False)
    assert _same_drainage(res.drainage, want) and res.finite
    # the inlet pores are the sources, and the summary counts them
    assert res.summary()["sources"] == int(want.sources.size) == int(net.pore_faces["y-"].sum())


def test_drain_job_drains_a_2d_pack(files, seed):
    # dc = 0: one row per drainage curvature (2D gaps of nearly touching disks drain up to C ~ 1e4)
    res = drain_job({"packing": files[1], "seed": seed(1), "dc": 0, "c_irreducible": 1e5})
    want = drain(extract_network(read_packing(files[1])), sources=5, seed=seed(1), dc=0, c_irreducible=1e5)
    assert _same_drainage(res.drainage, want) and res.network.dim == 2


def test_drain_summary_is_the_drainage_s_plus_the_pack_and_the_options(files, seed):
    res = drain_job(DrainConfig(files[0], seed=seed(0)))
    s = res.summary()
    pack = res.packing
    assert _same_summary(s, res.drainage.summary() | {
        "trask_sorting": pack.trask_sorting, "mean_radius": pack.mean_radius, "porosity": pack.porosity,
        "tessellation": "delaunay", "sources": 5, "seed": seed(0), "dc": 0.05})
    assert list(s)[-7:] == ["trask_sorting", "mean_radius", "porosity", "tessellation", "sources", "seed", "dc"]


def test_drainage_warnings_are_kept_naming_the_option(files):
    res = drain_job(DrainConfig(files[0], c_irreducible=3.0))   # equal spheres drain well past C = 3
    assert len(res.warnings) == 1 and "past --c-irreducible 3" in res.warnings[0]


def test_drain_config_round_trips_through_pickle_and_a_plain_dict(files):
    config = DrainConfig(files[0], sources=2, seed=7, dc=0, no_rings=True, c_irreducible=12, sub_box=[0, 5, 0, 5, 0, 5],
                         inlet="z-", outlet="z+", tessellation="regular", contact_gap=0.02)
    assert pickle.loads(pickle.dumps(config)) == config
    row = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}  # as TOML gives
    assert DrainConfig.from_options(row) == config
    assert DrainConfig.from_options({"packing": files[0], "no-rings": True, "c-irreducible": 12}).no_rings


def test_drain_job_in_a_spawned_worker_gives_the_in_process_drainage(files, seed):
    config = DrainConfig(files[0], sources=2, seed=seed(5))
    # "spawn": a fresh interpreter, as a Dask worker is (no state inherited by fork)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(functools.partial(drain_job, config)).result(timeout=300)
    local = drain_job(config)
    assert isinstance(remote, DrainJobResult) and _same_drainage(remote.drainage, local.drainage)
    assert _same_summary(remote.summary(), local.summary())


@pytest.mark.parametrize("options, error, message", [
    ({"sources": 0}, ValueError, "--sources: must be >= 1, got 0"),
    ({"sources": 2.0}, TypeError, "--sources: must be an integer, got float 2.0"),
    ({"seed": -3}, ValueError, "--seed: must be >= 0 (seeds are non-negative integers), got -3"),
    ({"dc": -0.1}, ValueError, "--dc: must be a number >= 0, got -0.1"),
    ({"dc": float("inf")}, ValueError, "--dc: must be finite, got inf"),
    ({"no_rings": "yes"}, TypeError, "--no-rings: must be true or false, got str 'yes'"),
    ({"c_irreducible": 0}, ValueError, "--c-irreducible: must be a positive number, got 0"),
    ({"inlet": "w-"}, ValueError, "--inlet: must be one of x-, x+, y-, y+, z-, z+, got 'w-'"),
    ({"outlet": 1}, ValueError, "--outlet: must be one of"),
    ({"tessellation": "power"}, ValueError, "--tessellation: must be one of delaunay, regular, got 'power'"),
    ({"contact_gap": -1}, ValueError, "--contact-gap: must be a number >= 0, got -1"),
])
def test_drain_config_refuses_what_the_command_refuses_in_one_line(options, error, message):
    with pytest.raises(error) as info:
        DrainConfig("pack.xyzr", **options)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_drain_job_refuses_faces_the_network_lacks_and_a_too_coarse_step(files):
    with pytest.raises(ValueError, match=r"^--inlet/--outlet need a finite network: give --sub-box"):
        drain_job(DrainConfig(files[0], outlet="x+"))
    with pytest.raises(ValueError, match=r"pack2.xyzr: --inlet z-: a 2D packing has faces x-, x\+, y-, y\+ only$"):
        drain_job(DrainConfig(files[1], sub_box=(5, 20, 5, 20), inlet="z-"))
    with pytest.raises(ValueError, match=r"^drain: --dc 5"):
        drain_job(DrainConfig(files[0], dc=5))
