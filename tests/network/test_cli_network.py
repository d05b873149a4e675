"""``poregas network PACKING``: files, columns and errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv
from poregas.network import PoreNetwork, extract_network
from poregas.packing import write_packing
from poregas.packing.known import finney_pack


@pytest.fixture(scope="module")
def pack_file(tmp_path_factory, mono_pack):
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, mono_pack)
    return path


def test_network_writes_json_csv_and_plots_of_a_periodic_pack(tmp_path, pack_file, mono_pack):
    out = tmp_path / "net"
    assert main(["network", str(pack_file), "--out", str(out), "--quiet", "--npz"]) == 0
    info = json.loads((out / "network.json").read_text())
    for key in ("periodic", "n_pores", "n_throats", "n_contacts", "porosity_from_pores", "porosity_from_grains",
                "neighbours_min", "neighbours_max", "n_negative_pores"):
        assert key in info
    assert info["periodic"] is True
    assert info["neighbours_min"] == info["neighbours_max"] == 4
    assert info["porosity_from_pores"] == pytest.approx(info["porosity_from_grains"], rel=1e-9)
    pores = read_csv(out / "pores.csv")
    throats = read_csv(out / "throats.csv")
    assert {"x", "y", "z", "volume"} <= set(pores)
    assert list(throats)[:8] == ["pore_a", "pore_b", "shift_x", "shift_y", "shift_z", "r_inscribed", "c_crit", "area"]
    assert len(pores["x"]) == info["n_pores"] and len(throats["pore_a"]) == info["n_throats"]
    ref = extract_network(mono_pack)
    np.testing.assert_allclose(throats["r_inscribed"], ref.throat_r_inscribed, rtol=1e-9)
    np.testing.assert_array_equal(throats["shift_x"], ref.throat_shift[:, 0])
    assert (out / "throat_sizes.png").stat().st_size > 10_000
    assert PoreNetwork.load(out / "network.npz").n_pores == info["n_pores"]


def test_network_of_a_finite_sub_box_marks_face_pores(tmp_path):
    path = tmp_path / "finney.xyzr"
    write_packing(path, finney_pack())
    out = tmp_path / "fin"
    args = ["network", str(path), "--sub-box", "-6", "6", "-6", "6", "-6", "6", "--tessellation", "regular",
            "--contact-gap", "0.02", "--out", str(out), "--quiet", "--no-plots"]
    assert main(args) == 0
    info = json.loads((out / "network.json").read_text())
    assert info["periodic"] is False and info["tessellation"] == "regular"
    assert info["contact_gap_tolerance"] == 0.02
    pores = read_csv(out / "pores.csv")
    assert pores["open_xmin"].sum() == info["pores_open_to_face_x-"] > 0


def test_network_refuses_missing_files_and_bad_options(tmp_path, pack_file, capsys):
    assert main(["network", str(tmp_path / "nope.xyzr"), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["network", str(pack_file), "--contact-gap", "-1"])
    assert "--contact-gap" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["network", str(pack_file), "--tessellation", "voronoi"])
    assert "--tessellation" in capsys.readouterr().err
    bad = tmp_path / "bad.xyzr"
    bad.write_text("0 0 0 1\n1 1 1 nan\n")
    assert main(["network", str(bad), "--out", str(tmp_path / "o2"), "--quiet"]) == 2
    assert "bad.xyzr:2:" in capsys.readouterr().err


def test_network_options_from_a_config_file(tmp_path, pack_file):
    cfg = tmp_path / "n.toml"
    cfg.write_text('tessellation = "regular"\ncontact-gap = 0.05\nno-plots = true\nquiet = true\n')
    out = tmp_path / "cfg"
    assert main(["network", str(pack_file), "--config", str(cfg), "--out", str(out)]) == 0
    info = json.loads((out / "network.json").read_text())
    assert info["tessellation"] == "regular" and info["contact_gap_tolerance"] == 0.05
    assert not (out / "throat_sizes.png").exists()
