"""``poregas drain`` (the CLI of poregas.drainage): files and keys of the contract, finite sub-box, clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv
from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import finney_pack, generate_packing, read_packing, write_packing

COLUMNS = ["curvature", "sw", "sw_connected", "throats_invaded_fraction", "interface_area",
           "interface_area_connected_fraction", "menisci_connected"]
KEYS = ["threshold_curvature", "wrap_curvature", "sw_irreducible", "throats_open_at_threshold",
        "throats_invaded_at_threshold", "periodic", "rings"]


@pytest.fixture(scope="module")
def periodic_pack(tmp_path_factory, seed):
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, generate_packing(n=250, distribution="mono", seed=seed(3)))
    return path


def _api(path, **kw):
    """What ``drain`` gives for the network of the packing file (the CLI must write the same)."""
    return drain(extract_network(read_packing(path)), **kw)


def test_drain_writes_the_contract_columns_keys_and_plots(periodic_pack, tmp_path, seed):
    out = tmp_path / "out"
    assert main(["drain", str(periodic_pack), "--out", str(out), "--quiet", "--sources", "3", "--dc", "0.1",
                 "--seed", str(seed(0))]) == 0
    cols = read_csv(out / "drainage.csv")
    assert list(cols)[: len(COLUMNS)] == COLUMNS
    summary = json.loads((out / "summary.json").read_text())
    assert all(k in summary for k in KEYS)
    assert summary["periodic"] is True and summary["rings"] is True
    api = _api(periodic_pack, sources=3, seed=seed(0), dc=0.1)
    assert summary["threshold_curvature"] == pytest.approx(api.threshold_curvature, rel=1e-11)
    # equal spheres (paper: 5-6); one 250-grain pack: 6.00 +- 0.31 (mean +- sd, 20 packs x 3 source sets), +- 1.5 = 4.8 sd
    assert 4.5 < summary["threshold_curvature"] < 7.5
    assert np.all(np.diff(cols["curvature"]) > 0)
    for name in ("drainage_curve.png", "throat_cdf.png", "interfaces.png"):
        assert (out / name).stat().st_size > 1000


def test_no_rings_drains_with_throat_connectivity_only(periodic_pack, tmp_path):
    main(["drain", str(periodic_pack), "--out", str(tmp_path / "a"), "--quiet", "--no-plots"])
    main(["drain", str(periodic_pack), "--out", str(tmp_path / "b"), "--quiet", "--no-plots", "--no-rings"])
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert a["rings"] is True and b["rings"] is False
    # exactly the API's two runs, for any pack; that throats-only drainage keeps more water is a
    # statistical property, tested over several packs in test_reproduce.py (one 250-grain pack:
    # +0.084 +- 0.028, mean +- sd over 20 packs, too wide for a bound at 4 sd)
    assert a["sw_irreducible"] == pytest.approx(_api(periodic_pack).sw_irreducible, rel=1e-11)
    assert b["sw_irreducible"] == pytest.approx(_api(periodic_pack, rings=False).sw_irreducible, rel=1e-11)
    assert b["sw_irreducible"] != a["sw_irreducible"]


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


def test_drain_prints_and_writes_both_irreducible_saturations(periodic_pack, tmp_path, capsys):
    out = tmp_path / "irr"
    assert main(["drain", str(periodic_pack), "--out", str(out), "--no-plots", "--c-irreducible", "20"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    api = _api(periodic_pack, c_irreducible=20.0)
    for key in ("sw_irreducible_pores", "sw_irreducible_with_rings"):
        assert summary[key] == pytest.approx(getattr(api, key), rel=1e-11)
    assert summary["c_irreducible"] == 20.0
    assert summary["sw_irreducible"] == summary["sw_irreducible_with_rings"]
    assert (f"Sw_irr = {api.sw_irreducible_pores:.3f} in pores, {api.sw_irreducible_with_rings:.3f} with ring water "
            "at C = 20") in printed


def test_a_step_coarser_than_the_curve_is_refused_naming_dc(periodic_pack, tmp_path, capsys):
    assert main(["drain", str(periodic_pack), "--dc", "100", "--out", str(tmp_path / "c"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "--dc 100 is coarser than the drainage curve: pores drain between C = " in err and "use --dc <= " in err
