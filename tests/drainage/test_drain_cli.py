"""``poregas drain`` (the CLI of poregas.drainage): files and keys of the contract, finite sub-box, clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io.files import read_csv
from poregas.packing import finney_pack, generate_packing, write_packing

COLUMNS = ["curvature", "sw", "sw_connected", "throats_invaded_fraction", "interface_area",
           "interface_area_connected_fraction", "menisci_connected"]
KEYS = ["threshold_curvature", "wrap_curvature", "sw_irreducible", "throats_open_at_threshold",
        "throats_invaded_at_threshold", "periodic", "rings"]


@pytest.fixture(scope="module")
def periodic_pack(tmp_path_factory):
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, generate_packing(n=250, distribution="mono", seed=3))
    return path


def test_drain_writes_the_contract_columns_keys_and_plots(periodic_pack, tmp_path):
    out = tmp_path / "out"
    assert main(["drain", str(periodic_pack), "--out", str(out), "--quiet", "--sources", "3", "--dc", "0.1"]) == 0
    cols = read_csv(out / "drainage.csv")
    assert list(cols)[: len(COLUMNS)] == COLUMNS
    summary = json.loads((out / "summary.json").read_text())
    assert all(k in summary for k in KEYS)
    assert summary["periodic"] is True and summary["rings"] is True
    assert 4.5 < summary["threshold_curvature"] < 7.0  # equal spheres (paper: 5-6)
    assert np.all(np.diff(cols["curvature"]) > 0)
    for name in ("drainage_curve.png", "throat_cdf.png", "interfaces.png"):
        assert (out / name).stat().st_size > 1000


def test_no_rings_raises_residual_saturation(periodic_pack, tmp_path):
    main(["drain", str(periodic_pack), "--out", str(tmp_path / "a"), "--quiet", "--no-plots"])
    main(["drain", str(periodic_pack), "--out", str(tmp_path / "b"), "--quiet", "--no-plots", "--no-rings"])
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert b["rings"] is False
    assert b["sw_irreducible"] > a["sw_irreducible"] + 0.03


def test_finite_sub_box_drains_from_inlet_to_outlet(tmp_path):
    path = tmp_path / "finney.xyzr"
    write_packing(path, finney_pack())
    out = tmp_path / "fin"
    code = main(["drain", str(path), "--sub-box", "-6", "6", "-6", "6", "-6", "6", "--inlet", "x-", "--outlet", "x+",
                 "--out", str(out), "--quiet", "--no-plots"])
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["periodic"] is False
    assert np.isfinite(summary["wrap_curvature"])


def test_bad_input_is_one_clear_line(periodic_pack, tmp_path, capsys):
    assert main(["drain", str(tmp_path / "missing.xyzr"), "--out", str(tmp_path / "x")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["drain", str(periodic_pack), "--inlet", "x-", "--out", str(tmp_path / "y")]) == 2
    assert "finite network" in capsys.readouterr().err
