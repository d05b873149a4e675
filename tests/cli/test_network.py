"""``poregas network`` is config -> network_job -> write: the command writes what the job and write give."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.packing import generate_packing, write_packing


@pytest.fixture(scope="module")
def pack_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, generate_packing(120, seed=8))
    return str(path)


def test_the_command_writes_what_its_job_and_write_give(tmp_path, pack_file):
    from poregas.cli.network import write
    from poregas.network import PoreNetwork
    from poregas.network.job import network_job

    argv = [pack_file, "--sub-box", "0", "5", "0", "5", "0", "5", "--tessellation", "regular", "--npz", "--vtk",
            "--openpnm"]
    assert main(["network", *argv, "--quiet", "--out", str(tmp_path / "cli")]) == 0
    res = network_job({"packing": pack_file, "sub_box": [0, 5, 0, 5, 0, 5], "tessellation": "regular"})
    (tmp_path / "job").mkdir()
    summary = write(res, tmp_path / "job", npz=True, vtk=True, openpnm=True)
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "job").iterdir())
    assert {"network.json", "pores.csv", "throats.csv", "contacts.csv", "network.npz", "throat_sizes.png",
            "pore_sizes.png", "network.vtu", "openpnm.npz"} <= set(names)
    for name in ("pores.csv", "throats.csv", "contacts.csv", "network.vtu", "openpnm.npz"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "job" / name).read_bytes(), name
    cli, mine = (json.loads((tmp_path / d / "network.json").read_text()) for d in ("cli", "job"))
    assert cli.pop("seconds") >= 0 and mine.pop("seconds") == pytest.approx(summary["seconds"])
    assert cli == mine and mine["sub_box"] == [0, 5, 0, 5, 0, 5] and mine["packing"] == pack_file
    a, b = (PoreNetwork.load(tmp_path / d / "network.npz") for d in ("cli", "job"))
    assert np.array_equal(a.throat_c_crit, b.throat_c_crit) and np.array_equal(a.pore_volume, b.pore_volume)


def test_a_bad_config_value_is_one_line_naming_the_option(tmp_path, pack_file, capsys):
    (tmp_path / "bad.toml").write_text('tessellation = "voronoi"\n')
    with pytest.raises(SystemExit) as info:     # argparse's choices refuse it first, as on the command line
        main(["network", pack_file, "--config", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o")])
    assert info.value.code == 2 and "voronoi" in capsys.readouterr().err
    assert main(["network", pack_file, "--sub-box", "0", "5", "0", "5", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("poregas network: error: ") and "--sub-box" in err[0]
    assert not (tmp_path / "o").exists()                # refused before the output folder is made


def test_vtk_and_openpnm_files_hold_the_network_the_csv_files_describe(tmp_path, pack_file):
    """Periodic network: meshio reads network.vtu, numpy openpnm.npz; both give the pores.csv/throats.csv rows
    (to the CSV files' 10 significant digits: relative 5e-10)."""
    meshio = pytest.importorskip("meshio")
    from poregas.io import read_csv, read_openpnm

    out = tmp_path / "o"
    assert main(["network", pack_file, "--vtk", "--openpnm", "--no-plots", "--quiet", "--out", str(out)]) == 0
    pores, throats = read_csv(out / "pores.csv"), read_csv(out / "throats.csv")
    m = meshio.read(out / "network.vtu")
    n = len(pores["volume"])
    np.testing.assert_allclose(m.points[:n], np.column_stack([pores[a] for a in "xyz"]), rtol=1e-9, atol=0)
    np.testing.assert_allclose(m.point_data["volume"].ravel()[:n], pores["volume"], rtol=1e-9)
    (lines,) = [c.data for c in m.cells if c.type == "line"]
    pore = m.point_data["pore"].ravel()
    np.testing.assert_array_equal(pore[lines], np.column_stack([throats["pore_a"], throats["pore_b"]]))
    crossing = (np.column_stack([throats[f"shift_{a}"] for a in "xyz"]) != 0).any(axis=1)
    assert np.array_equal(lines[:, 1] >= n, crossing) and crossing.any()  # drawn to images, the others to pore b
    d = read_openpnm(out / "openpnm.npz")
    np.testing.assert_allclose(d["throat.diameter"], 2 * throats["r_inscribed"], rtol=1e-9)
    np.testing.assert_allclose(d["pore.volume"], pores["volume"], rtol=1e-9)
    assert d["throat.conns"].shape == (len(throats["pore_a"]), 2) and d["pore.all"].all()
