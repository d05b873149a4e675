"""PoreNetwork: summary, save/load round trip, OpenPNM export."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.network import PoreNetwork, extract_network
from poregas.packing.known import finney_pack


@pytest.fixture(scope="module")
def periodic_net(mono_pack):
    return extract_network(mono_pack)


@pytest.fixture(scope="module")
def finite_net():
    return extract_network(finney_pack(), sub_box=(-5, 5, -5, 5, -5, 5))


def test_save_and_load_round_trip_every_field(tmp_path, periodic_net, finite_net):
    for net in (periodic_net, finite_net):
        path = net.save(tmp_path / "n.npz")
        back = PoreNetwork.load(path)
        for name, value in net.array_fields().items():
            np.testing.assert_array_equal(getattr(back, name), value, err_msg=name)
        for attr in ("lengths", "periodic", "origin"):
            np.testing.assert_array_equal(getattr(back.box, attr), getattr(net.box, attr))
        assert back.periodic == net.periodic and back.tessellation == net.tessellation
        assert set(back.pore_faces) == set(net.pore_faces)
        for k in net.pore_faces:
            np.testing.assert_array_equal(back.pore_faces[k], net.pore_faces[k])
        assert back.summary() == net.summary()


def test_openpnm_dict_uses_openpnm_names_and_shapes(periodic_net):
    d = periodic_net.to_openpnm()
    assert d["pore.coords"].shape == (periodic_net.n_pores, 3)
    assert d["throat.conns"].shape == (periodic_net.n_throats, 2)
    np.testing.assert_allclose(d["throat.diameter"], 2 * periodic_net.throat_r_inscribed)
    assert d["pore.all"].all() and d["throat.all"].all()
    assert all(k.startswith(("pore.", "throat.")) for k in d)
    with pytest.raises(ValueError, match="periodic"):
        periodic_net.to_openpnm(inlet="x-")


def test_openpnm_dict_of_a_finite_network_labels_inlet_and_outlet(finite_net):
    d = finite_net.to_openpnm(inlet="x-", outlet="x+")
    np.testing.assert_array_equal(d["pore.inlet"], finite_net.pore_faces["x-"])
    np.testing.assert_array_equal(d["pore.outlet"], d["pore.xmax"])
    assert d["pore.inlet"].any() and d["pore.outlet"].any()


def test_summary_reports_counts_and_both_porosities(periodic_net, mono_pack):
    s = periodic_net.summary()
    assert s["n_pores"] == periodic_net.n_pores and s["n_throats"] == 2 * s["n_pores"]
    assert s["porosity_from_pores"] == pytest.approx(mono_pack.porosity, rel=1e-12)
    assert s["porosity_from_grains"] == mono_pack.porosity
    assert s["n_negative_pores"] == 0


def test_summary_of_a_finite_network_is_flat_with_the_pores_open_to_each_face(finite_net):
    s = finite_net.summary()
    for face, mask in finite_net.pore_faces.items():
        assert s[f"pores_open_to_face_{face}"] == int(mask.sum()) > 0
    assert s["n_boundary_throats"] == finite_net.boundary_pores.size
    assert all(v is None or type(v) in (bool, int, float, str) for v in s.values())
