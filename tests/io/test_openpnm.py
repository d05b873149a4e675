"""The OpenPNM file: its arrays are the network's, named as OpenPNM names them, and (where OpenPNM is installed)
OpenPNM 3 loads it with its own API and its invasion percolation with trapping finds what ``drain`` finds."""

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.drainage import drain
from poregas.drainage.testing import cubic_lattice
from poregas.io.openpnm import read_openpnm, write_openpnm
from poregas.network import PoreNetwork
from poregas.packing import generate_packing, write_packing


def test_file_holds_the_networks_arrays_with_throats_upper_triangular(tmp_path):
    net = cubic_lattice(4, seed=2)  # periodic: the wrap-around throats are listed from the higher pore
    d = read_openpnm(write_openpnm(tmp_path / "openpnm.npz", net))
    flip = net.throat_conns[:, 0] > net.throat_conns[:, 1]
    assert flip.any()
    np.testing.assert_array_equal(d["throat.conns"], np.sort(net.throat_conns, axis=1))
    np.testing.assert_array_equal(d["throat.periodic_shift"], np.where(flip[:, None], -1, 1) * net.throat_shift)
    np.testing.assert_array_equal(d["pore.coords"], net.pore_coords)
    np.testing.assert_array_equal(d["pore.volume"], net.pore_volume)
    np.testing.assert_array_equal(d["throat.diameter"], 2 * net.throat_r_inscribed)
    np.testing.assert_array_equal(d["throat.critical_curvature"], net.throat_c_crit)
    assert d["pore.all"].dtype == bool and d["pore.all"].all() and d["throat.all"].size == net.n_throats


@pytest.mark.parametrize("arrays, message", [
    ({"pore.coords": np.zeros((3, 3))}, "no 'throat.conns' array"),
    ({"pore.coords": np.zeros((3, 2)), "throat.conns": np.array([[0, 1]])}, r"'pore.coords' has shape \(3, 2\)"),
    ({"pore.coords": np.zeros((3, 3)), "throat.conns": np.array([[0, 3]])}, "indexes pores 0..2, got 0..3"),
    ({"pore.coords": np.zeros((3, 3)), "throat.conns": np.array([[0, 1]]), "pore.volume": np.ones(2)},
     r"'pore.volume' has shape \(2,\)"),
])
def test_a_file_that_is_not_an_openpnm_network_is_refused_naming_the_array(tmp_path, arrays, message):
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match=message):
        read_openpnm(tmp_path / "bad.npz")
    (tmp_path / "text.npz").write_text("pore.coords\n")
    with pytest.raises(ValueError, match="not an OpenPNM .npz file"):
        read_openpnm(tmp_path / "text.npz")


@pytest.mark.slow  # ~50 s where OpenPNM is installed, 20 s of it importing OpenPNM; skipped without it
def test_openpnm_loads_the_file_and_its_invasion_percolation_traps_what_drain_traps(tmp_path, seed):
    """OpenPNM 3 ``InvasionPercolation`` + ``apply_trapping`` against ``drain`` on the finite network of a 300-sphere
    pack's whole cell (inlet x-, outlet x+, throat connectivity), as ``benchmarks/bench_openpnm.py`` does.

    Skipped unless OpenPNM is importable (it is the ``bench`` extra, ~1.5 GB); in an environment that has it run
    ``python -m pytest -m slow tests/io/test_openpnm.py``. Both codes get the same entry
    curvatures; the throats into outlet pores are made the last to open, since OpenPNM counts outlet pores as the
    water reservoir while it traps. Expected: (1) the pressure at which each pore is invaded in a quasi-static
    ramp (the running maximum of OpenPNM's invasion pressures along its sequence, i.e. the minimax path value
    from the inlet, whatever order ties take) is ``drain``'s ``invasion_curvature`` for every pore ``drain``
    drains; (2) the trapped pores are the same, except pores whose every neighbour is an outlet pore: OpenPNM
    invades them through an outlet pore it still counts as water reservoir, ``drain`` holds gas in an invaded
    outlet pore and traps them.
    """
    op = pytest.importorskip("openpnm")
    pack = generate_packing(300, seed=seed(21))
    write_packing(tmp_path / "pack.xyzr", pack)
    L = pack.box.lengths
    sub = [str(v) for a in range(3) for v in (0.0, L[a])]
    assert main(["network", str(tmp_path / "pack.xyzr"), "--sub-box", *sub, "--openpnm", "--npz", "--no-plots",
                 "--quiet", "--out", str(tmp_path / "n")]) == 0
    d = np.load(tmp_path / "n" / "openpnm.npz")
    pn = op.network.Network(conns=d["throat.conns"], coords=d["pore.coords"])
    pn.update(d)
    inlet, outlet = pn["pore.xmin"] & ~pn["pore.xmax"], pn["pore.xmax"]
    c = np.array(pn["throat.critical_curvature"], dtype=float)
    c_top = c[np.isfinite(c)].max() + 1.0
    c[~np.isfinite(c)] = c_top + 1.0  # closed throats last of all (OpenPNM needs finite pressures)
    into_outlet = outlet[pn["throat.conns"]].any(axis=1)
    c[into_outlet] = c_top + 0.5 + 1e-9 * np.arange(into_outlet.sum())
    phase = op.phase.Phase(network=pn)
    phase["throat.entry_pressure"] = c
    ip = op.algorithms.InvasionPercolation(network=pn, phase=phase)
    ip.set_inlet_BC(pores=np.flatnonzero(inlet))
    ip.run()
    seq = np.asarray(ip["pore.invasion_sequence"])
    reached = np.flatnonzero(seq >= 0)  # -1: no path from the inlet (its invasion_pressure is not defined)
    order = reached[np.argsort(seq[reached], kind="stable")]
    ramp = np.full(pn.Np, np.inf)
    ramp[order] = np.maximum.accumulate(np.asarray(ip["pore.invasion_pressure"])[order])
    ip.set_outlet_BC(pores=np.flatnonzero(outlet))
    ip.apply_trapping()
    op_trapped = np.asarray(ip["pore.trapped"], dtype=bool)

    net = PoreNetwork.load(tmp_path / "n" / "network.npz")
    np.testing.assert_array_equal(np.sort(net.throat_conns, axis=1), pn["throat.conns"])  # same throats, same order
    net.throat_c_crit = c
    schedule = np.append(np.arange(np.floor(c.min()), c_top, 0.05), [c_top + 0.75, c_top + 2.0])
    res = drain(net, inlet="x-", outlet="x+", rings=False, schedule=schedule)
    drained = np.isfinite(res.invasion_curvature) & ~inlet
    assert drained.sum() > net.n_pores // 2
    np.testing.assert_array_equal(res.invasion_curvature[drained], ramp[drained])
    differ = np.flatnonzero(~inlet & (res.trapped != op_trapped))
    neighbours = [net.throat_conns[(net.throat_conns == p).any(axis=1)].ravel() for p in differ]
    behind_outlet = [bool(np.all(outlet[nb[nb != p]])) for p, nb in zip(differ, neighbours)]
    assert all(behind_outlet), f"pores trapped differently, not behind outlet pores: {differ[~np.array(behind_outlet)]}"
    assert res.trapped[~inlet].sum() > 20 and differ.size <= 0.02 * res.trapped.sum()
