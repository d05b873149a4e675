"""poregas.network.job: ``poregas network`` as a picklable job with the command's validation."""

from __future__ import annotations

import dataclasses
import functools
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from poregas.network import PoreNetwork, extract_network
from poregas.network.job import NetworkConfig, NetworkJobResult, network_job
from poregas.packing import generate_packing, write_packing


def _same_network(a: PoreNetwork, b: PoreNetwork) -> bool:
    """Every array and scalar field of two networks equal, bit for bit (NaN where NaN)."""
    for f in dataclasses.fields(PoreNetwork):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                return False
        elif isinstance(x, dict):
            if x.keys() != y.keys() or any(np.asarray(x[k]).tobytes() != np.asarray(y[k]).tobytes() for k in x):
                return False
        elif not (x == y or (x != x and y != y)):
            return False
    return True


@pytest.fixture(scope="module")
def pack_file(tmp_path_factory):
    """A 150-sphere periodic pack written to a file (about 1 s to make)."""
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, generate_packing(150, seed=5))
    return str(path)


def test_network_job_gives_extract_network_s_network_for_the_options(pack_file):
    from poregas.packing import read_packing

    config = NetworkConfig(pack_file, sub_box=(1, 6, 1, 6, 1, 6), tessellation="regular", contact_gap=0.02)
    res = network_job(config)
    want = extract_network(read_packing(pack_file), sub_box=[1, 6, 1, 6, 1, 6], tessellation="regular",
                           contact_gap=0.02)
    assert _same_network(res.network, want) and not res.network.periodic
    assert res.config is config and res.packing.n == 150


def test_network_summary_is_the_network_s_plus_the_job_s_inputs(pack_file):
    res = network_job({"packing": pack_file})
    s = res.summary()
    assert s == res.network.summary() | {"packing": pack_file, "sub_box": None, "seconds": res.seconds}
    # a periodic monodisperse pack: every pore has d + 1 = 4 neighbours, pore volumes sum to the pack's pore space
    assert s["neighbours_min"] == s["neighbours_max"] == 4
    assert s["porosity_from_pores"] == pytest.approx(res.packing.porosity, rel=1e-9)


def test_network_config_round_trips_through_pickle_and_a_plain_dict(pack_file):
    config = NetworkConfig(pack_file, sub_box=[1, 6, 1, 6, 1, 6], tessellation="regular", contact_gap=0.03)
    assert pickle.loads(pickle.dumps(config)) == config
    row = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}  # as TOML gives
    assert NetworkConfig.from_options(row) == config and hash(NetworkConfig.from_options(row)) == hash(config)
    assert NetworkConfig.from_options({"packing": pack_file, "contact-gap": 0.03}).contact_gap == 0.03


def test_network_job_and_its_result_pickle(pack_file):
    job = pickle.loads(pickle.dumps(functools.partial(network_job, NetworkConfig(pack_file))))
    res = job()
    back = pickle.loads(pickle.dumps(res))
    assert isinstance(back, NetworkJobResult) and _same_network(back.network, res.network)
    assert back.summary() == res.summary()


def test_network_job_in_a_spawned_worker_gives_the_in_process_network(pack_file):
    config = NetworkConfig(pack_file, sub_box=(0, 6, 0, 6, 0, 6))
    # "spawn": a fresh interpreter, as a Dask worker is (no state inherited by fork)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(functools.partial(network_job, config)).result(timeout=300)
    local = network_job(config)
    assert _same_network(remote.network, local.network)
    assert {**remote.summary(), "seconds": 0} == {**local.summary(), "seconds": 0}


@pytest.mark.parametrize("options, error, message", [
    ({"packing": 3}, TypeError, "PACKING: must be a file name, got int 3"),
    ({"packing": ""}, TypeError, "PACKING: must be a file name"),
    ({"packing": "p", "tessellation": "voronoi"}, ValueError,
     "--tessellation: must be one of delaunay, regular, got 'voronoi'"),
    ({"packing": "p", "contact_gap": -0.1}, ValueError, "--contact-gap: must be a number >= 0, got -0.1"),
    ({"packing": "p", "sub_box": "0 1 0 1"}, TypeError, "--sub-box: must be a list of numbers"),
    ({"packing": "p", "sub_box": [0, float("nan"), 0, 1]}, ValueError, "--sub-box: must be finite, got nan"),
    ({"packing": "p", "sub_box": []}, ValueError, "--sub-box: must list XMIN XMAX YMIN YMAX [ZMIN ZMAX]"),
])
def test_network_config_refuses_what_the_command_refuses_in_one_line(options, error, message):
    with pytest.raises(error) as info:
        NetworkConfig(**options)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_network_config_from_options_refuses_an_unknown_option_naming_the_known_ones():
    with pytest.raises(ValueError, match=r"network: unknown option 'subbox' \(known: contact_gap, packing, sub_box"):
        NetworkConfig.from_options({"packing": "p", "subbox": [0, 1]})


def test_network_job_refuses_a_missing_file_and_a_finite_pack_without_a_sub_box(tmp_path, pack_file):
    with pytest.raises(ValueError, match=r"^/.*nope.xyzr: no such file$"):
        network_job(NetworkConfig(str(tmp_path / "nope.xyzr")))
    finite = tmp_path / "finite.xyzr"
    finite.write_text("".join(ln for ln in open(pack_file) if not ln.startswith("# box")))
    with pytest.raises(ValueError) as info:
        network_job(NetworkConfig(str(finite)))
    assert str(info.value).startswith(f"{finite}: a finite pack (no periodic box) needs --sub-box inside it")
    with pytest.raises(ValueError, match="--sub-box"):
        network_job(NetworkConfig(pack_file, sub_box=(0, 1, 0, 1)))      # four numbers for a 3D pack
