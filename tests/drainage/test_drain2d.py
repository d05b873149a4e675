"""Drainage of 2D (disk) networks: exact gap entry, honeycomb bond percolation at breakthrough, faces, CLI."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.drainage import drain
from poregas.drainage.testing import HONEYCOMB_BOND_THRESHOLD, honeycomb_network, periodic_triangular_disks
from poregas.network import extract_network
from poregas.packing import write_packing


def _breakthrough_open_fraction(n: int, seeds: range) -> np.ndarray:
    """Fraction of throats with C_crit <= C at gas breakthrough (inlet x- to outlet x+, infinitesimal steps)."""
    out = []
    for seed in seeds:
        net = honeycomb_network(n, seed=seed)
        res = drain(net, dc=0, rings=False)
        out.append(np.mean(net.throat_c_crit <= res.wrap_curvature))
    return np.array(out)


@pytest.mark.parametrize("finite", [False, True])
def test_a_triangular_disk_lattice_drains_exactly_at_two_r_over_the_gap(finite):
    g = 0.25
    pack = periodic_triangular_disks(10, 8, gap=g)
    lo, hi = pack.box.origin, pack.box.upper
    net = extract_network(pack, sub_box=(lo[0], hi[0], lo[1], hi[1]) if finite else None)
    c = 2.0 / g  # R = 1
    kw = {"inlet": "x-", "outlet": "x+"} if finite else {"sources": 3}
    res = drain(net, schedule=[c * (1 - 1e-9), c * (1 + 1e-9)], **kw)
    sources = res.drain_step < 0
    assert np.all(res.drain_step[~sources] >= 1)  # nothing drains below 2 R / g
    assert np.any(res.drain_step == 1)  # and gas enters at 2 R / g
    assert res.curve["sw"][0] == pytest.approx(1 - net.pore_volume[sources].sum() / net.pore_volume.sum(), abs=1e-12)
    assert res.wrap_curvature == pytest.approx(c, rel=1e-8)


def test_honeycomb_breaks_through_at_the_exact_bond_threshold():
    # measured over 200 seeds: n = 40 gives mean 0.6538, sd 0.0193 -> the mean of 40
    # seeds has sd 0.0031; 0.012 is 3.9 of those plus the finite-size bias (+0.001)
    f = _breakthrough_open_fraction(40, range(40))
    assert abs(f.mean() - HONEYCOMB_BOND_THRESHOLD) < 0.012


@pytest.mark.slow
def test_honeycomb_breakthrough_converges_to_the_bond_threshold_as_the_lattice_grows():
    # measured over 200 seeds: n = 80 mean 0.6520 sd 0.0122, n = 160 mean 0.6532 sd 0.0071
    f80 = _breakthrough_open_fraction(80, range(100))
    f160 = _breakthrough_open_fraction(160, range(100, 160))
    assert abs(f80.mean() - HONEYCOMB_BOND_THRESHOLD) < 0.005  # 4 sd of the mean of 100 (0.0012) + bias
    assert abs(f160.mean() - HONEYCOMB_BOND_THRESHOLD) < 0.0035  # 4 sd of the mean of 60 (0.0009) + bias
    assert f160.std() < f80.std()  # the spread over realisations shrinks with the lattice


def test_two_dimensional_rings_join_no_pores_the_throats_do_not():
    # in 2D a bridge lies across its edge, between the same two triangles as the throat
    net = extract_network(periodic_triangular_disks(8, 6, gap=0.0))
    rng = np.random.default_rng(0)
    c = rng.uniform(1.0, 2.0, net.n_throats)
    net = dataclasses.replace(net, throat_c_crit=c, throat_r_inscribed=1.0 / c, throat_area=2.0 / c)
    assert net.n_contacts == net.n_throats
    a = drain(net, dc=0.05, rings=True)
    b = drain(net, dc=0.05, rings=False)
    np.testing.assert_array_equal(a.drain_step, b.drain_step)
    np.testing.assert_array_equal(a.connected_until, b.connected_until)


def test_two_dimensional_saturation_never_rises_and_holds_bridge_water():
    net = extract_network(periodic_triangular_disks(8, 6, gap=0.005))
    rng = np.random.default_rng(1)
    c = rng.uniform(2.0, 6.0, net.n_throats)
    net = dataclasses.replace(net, throat_c_crit=c, throat_r_inscribed=1.0 / c, throat_area=2.0 / c)
    res = drain(net, dc=0.05)
    sw = res.curve["sw"]
    assert np.all(np.diff(sw) <= 0)
    drained = res.drain_step < res.info["n_steps"]
    assert drained.sum() > 10 and np.all(res.curve["sw_rings"][-1:] > 0)
    assert 0 < res.sw_irreducible_pores <= res.sw_irreducible_with_rings < 1


def test_a_two_dimensional_network_has_no_z_faces():
    pack = periodic_triangular_disks(10, 8)
    lo, hi = pack.box.origin, pack.box.upper
    net = extract_network(pack, sub_box=(lo[0], hi[0], lo[1], hi[1]))
    with pytest.raises(ValueError, match=r"inlet must be one of x-, x\+, y-, y\+ for a 2D network, got 'z-'"):
        drain(net, inlet="z-")
    res = drain(net, inlet="y-", outlet="y+", dc=0, c_irreducible=25.0)
    assert np.isfinite(res.wrap_curvature)


def test_a_three_component_shift_is_refused_for_a_two_dimensional_network():
    net = extract_network(periodic_triangular_disks(4, 4))
    bad = dataclasses.replace(net, throat_shift=np.zeros((net.n_throats, 3), np.int64))
    with pytest.raises(ValueError, match=r"throat_shift must have shape \(48, 2\) for a 2D network"):
        drain(bad)


def test_cli_drain_of_a_disk_file_periodic_and_finite(tmp_path, capsys):
    pack = periodic_triangular_disks(10, 8, gap=0.2)
    path = tmp_path / "disks.xyr"
    write_packing(path, pack)
    # equal gaps: every throat opens at 10 (to round-off), so one step per drainage curvature
    assert main(["drain", str(path), "--dc", "0", "--out", str(tmp_path / "p"), "--no-plots", "--quiet"]) == 0
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert summary["wrap_curvature"] == pytest.approx(10.0, rel=1e-9)  # 2 R / g with g = 0.2
    lo, hi = pack.box.origin, pack.box.upper
    box = [str(v) for v in (lo[0] + 2, hi[0] - 2, lo[1] + 2, hi[1] - 2)]
    assert main(["drain", str(path), "--sub-box", *box, "--inlet", "y-", "--outlet", "y+", "--dc", "0", "--out",
                 str(tmp_path / "f"), "--no-plots", "--quiet"]) == 0
    assert (tmp_path / "f" / "drainage.csv").exists()
    code = main(["drain", str(path), "--sub-box", *box, "--inlet", "z-", "--out", str(tmp_path / "z"), "--quiet"])
    assert code == 2 and "--inlet z-: a 2D packing has faces x-, x+, y-, y+ only" in capsys.readouterr().err
