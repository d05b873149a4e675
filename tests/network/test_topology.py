"""Topology: throat image shifts map shared faces, contact rings close around their edge."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.mark.parametrize("key", [("mono", "delaunay"), ("poly", "regular")])
def test_throat_shift_maps_the_shared_face_onto_itself(nets, key, mono_pack, poly_pack):
    net = nets[key]
    pack = mono_pack if key[0] == "mono" else poly_pack
    L = pack.box.lengths
    assert np.any(np.any(net.throat_shift != 0, axis=1)), "some throats must cross the box"
    for t in range(net.n_throats):
        p, q = net.throat_conns[t]
        s = net.throat_shift[t]
        vp = {(g, *sh) for g, sh in zip(net.pore_grains[p], net.pore_grain_shift[p].tolist())}
        vq = {(g, *(np.add(sh, s))) for g, sh in zip(net.pore_grains[q], net.pore_grain_shift[q].tolist())}
        assert len(vp & vq) == 3
        assert set(net.throat_grains[t]) <= {v[0] for v in vp & vq}
    gap = net.pore_coords[net.throat_conns[:, 1]] + net.throat_shift * L - net.pore_coords[net.throat_conns[:, 0]]
    assert np.linalg.norm(gap, axis=1).max() < 4 * pack.radii.max()


@pytest.mark.parametrize("key", [("mono", "delaunay"), ("poly", "delaunay")])
def test_contact_rings_close_around_their_edge(nets, key, mono_pack, poly_pack):
    net = nets[key]
    assert net.n_contacts > 0
    pair_of_throat = {}
    for t, (p, q) in enumerate(net.throat_conns):
        s = tuple(net.throat_shift[t])
        pair_of_throat.setdefault((p, q), set()).add(s)
        pair_of_throat.setdefault((q, p), set()).add(tuple(-np.asarray(s)))
    for k in range(net.n_contacts):
        pores, shifts = net.contact_ring(k)
        a, b = net.contact_grains[k]
        assert len(pores) >= 3
        assert np.all(shifts[0] == 0)
        # every pore in the ring holds both grains, in the same two images
        images = []
        for p, s in zip(pores, shifts):
            verts = {(g, *(np.add(sh, s))) for g, sh in zip(net.pore_grains[p], net.pore_grain_shift[p].tolist())}
            ia = {v[1:] for v in verts if v[0] == a}
            ib = {v[1:] for v in verts if v[0] == b}
            images.append((ia, ib))
        common_a = set.intersection(*[ia for ia, _ in images])
        common_b = set.intersection(*[ib for _, ib in images])
        assert common_a and common_b
        # consecutive pores (cyclically) are neighbours through a throat, in the right image
        for i in range(len(pores)):
            p, q = pores[i], pores[(i + 1) % len(pores)]
            rel = tuple(shifts[(i + 1) % len(pores)] - shifts[i])
            assert rel in pair_of_throat.get((p, q), set())


def test_finite_contact_rings_start_after_a_missing_cell(finney_net):
    net = finney_net
    nbrs = {(int(p), int(q)) for p, q in net.throat_conns} | {(int(q), int(p)) for p, q in net.throat_conns}
    open_rings = 0
    for k in range(net.n_contacts):
        pores, shifts = net.contact_ring(k)
        assert np.all(shifts == 0)
        links = [(int(pores[i]), int(pores[(i + 1) % len(pores)])) in nbrs for i in range(len(pores))]
        if not all(links):
            open_rings += 1
            assert not links[-1], "an open ring must be listed from one end of an arc"
    assert open_rings > 0  # boundary edges have open rings


@pytest.mark.parametrize("name,regular", [("mono", False), ("poly", False), ("poly", True)])
def test_numba_topology_reproduces_the_numpy_formulation_exactly(name, regular, mono_pack, poly_pack):
    from poregas.network.tessellation import periodic_cells
    from poregas.network.topology import cell_edges, periodic_faces

    from ._network_reference import reference_cell_edges, reference_periodic_faces

    pack = mono_pack if name == "mono" else poly_pack
    cells = periodic_cells(pack.centers - pack.box.origin, pack.radii, pack.box.lengths, regular=regular)
    new, old = periodic_faces(cells), reference_periodic_faces(cells)
    for field in ("conns", "shift", "grains", "positions", "pore_throats", "boundary"):
        assert getattr(new, field).dtype == getattr(old, field).dtype, field
        assert np.array_equal(getattr(new, field), getattr(old, field)), field
    new, old = cell_edges(cells), reference_cell_edges(cells)
    for field in ("grains", "shift", "vector", "ring_ptr", "ring_pores", "ring_shift"):
        assert np.array_equal(getattr(new, field), getattr(old, field)), field


def test_numba_rings_of_a_finite_network_match_the_numpy_formulation(finney):
    from poregas.network.extract import _bounds, _finite_points
    from poregas.network.tessellation import finite_cells
    from poregas.network.topology import cell_edges

    from ._network_reference import reference_cell_edges

    bounds = _bounds(finney, (-8, 8, -8, 8, -8, 8))
    cells = finite_cells(*_finite_points(finney, bounds), bounds)
    new, old = cell_edges(cells), reference_cell_edges(cells)
    for field in ("grains", "shift", "vector", "ring_ptr", "ring_pores", "ring_shift"):
        assert np.array_equal(getattr(new, field), getattr(old, field)), field
