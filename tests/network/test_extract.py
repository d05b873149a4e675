"""extract_network on periodic and finite packs: topology, exact sums, invariances, paper values."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.network import FACE_NAMES, extract_network
from poregas.network.topology import _canonical
from poregas.packing import Box, Packing

KEYS = [("mono", "delaunay"), ("mono", "regular"), ("poly", "delaunay"), ("poly", "regular")]


@pytest.mark.parametrize("key", KEYS)
def test_every_periodic_pore_has_exactly_four_neighbours(nets, key):
    net = nets[key]
    assert net.periodic
    assert np.all(net.coordination() == 4)
    assert net.n_throats == 2 * net.n_pores
    assert np.all(net.pore_throats >= 0)
    # pore_throats is the inverse of throat_conns
    t = net.pore_throats
    assert np.all(np.any(net.throat_conns[t] == np.arange(net.n_pores)[:, None, None], axis=2))


@pytest.mark.parametrize("key", KEYS)
def test_pore_volumes_sum_to_the_pore_volume_of_the_box(nets, key, mono_pack, poly_pack):
    pack = mono_pack if key[0] == "mono" else poly_pack
    net = nets[key]
    expected = pack.box.volume - pack.grain_volumes().sum()
    assert net.pore_volume.sum() == pytest.approx(expected, rel=1e-12)
    assert net.pore_cell_volume.sum() == pytest.approx(pack.box.volume, rel=1e-12)
    assert net.porosity == pytest.approx(pack.porosity, rel=1e-12)


@pytest.mark.parametrize("key", KEYS)
def test_euler_characteristic_of_the_torus_vanishes(nets, key):
    net = nets[key]
    V = net.grain_radii.size
    assert V - net.n_edges + net.n_throats - net.n_pores == 0


@pytest.mark.parametrize("key", KEYS)
def test_no_pore_is_listed_twice(nets, key):
    net = nets[key]
    k, _, _ = _canonical(net.pore_grains, net.pore_grain_shift)
    assert len(np.unique(k, axis=0)) == net.n_pores


@pytest.mark.parametrize("key", [("mono", "delaunay"), ("poly", "delaunay"), ("poly", "regular")])
def test_translating_a_periodic_pack_leaves_throat_radii_unchanged(nets, key, mono_pack, poly_pack):
    pack = mono_pack if key[0] == "mono" else poly_pack
    moved = extract_network(pack.translated([3.3, -7.1, 11.9]), tessellation=key[1])
    net = nets[key]
    np.testing.assert_allclose(np.sort(moved.throat_r_inscribed), np.sort(net.throat_r_inscribed), atol=1e-9)
    np.testing.assert_allclose(np.sort(moved.pore_volume), np.sort(net.pore_volume), atol=1e-9)
    assert moved.n_contacts == net.n_contacts


def test_touching_and_nearly_touching_grains_are_contacts(nets, mono_pack, poly_pack):
    # equal spheres closer than 0.83 R are Gabriel (hence Delaunay) neighbours; in
    # the regular tessellation near-touching spheres share a power-cell face
    for key, pack in ((("mono", "delaunay"), mono_pack), (("poly", "regular"), poly_pack)):
        net = nets[key]
        pairs, _ = pack.pairs_within(net.contact_tolerance * net.r_avg)
        found = {tuple(sorted(p)) for p in net.contact_grains.tolist()}
        assert len(pairs) > 100
        assert {tuple(sorted(p)) for p in pairs.tolist()} == found
        assert np.all(net.contact_gap <= net.contact_tolerance * net.r_avg)


def test_contact_gap_tolerance_selects_among_all_edges(mono_pack):
    everything = extract_network(mono_pack, contact_gap=100.0)
    assert everything.n_contacts == everything.n_edges
    assert everything.contact_pore_ptr[-1] == 6 * everything.n_pores  # each pore rings its six edges
    none = extract_network(mono_pack, contact_gap=0.0)
    assert np.all(none.contact_gap <= 0.0)


@pytest.fixture(scope="module")
def more_poly_packs(seed):
    """Two more packs like ``poly_pack``, for a count too small to test on one pack."""
    from poregas.packing.generate import generate_packing

    return [generate_packing(400, distribution="normal", std=0.5, seed=seed(2 + 100 * k)) for k in (1, 2)]


def test_regular_tessellation_avoids_the_negative_pores_of_plain_delaunay(nets, more_poly_packs):
    # 400 grains, std/mean 0.5, plain Delaunay: 15.6 +- 5.8 negative pores a pack (mean +- sd, 20 packs;
    # min 4), so three packs hold 47 +- 10 and none at all is 4.6 sd away. Regular tessellation and
    # equal spheres: none in any of those 20 packs (about 2,300-2,500 pores each)
    extra = [extract_network(p, tessellation=t) for p in more_poly_packs for t in ("delaunay", "regular")]
    assert nets[("poly", "delaunay")].n_negative_pores + sum(n.n_negative_pores for n in extra[::2]) > 0
    assert nets[("poly", "regular")].n_negative_pores == 0
    assert all(n.n_negative_pores == 0 for n in extra[1::2])
    assert nets[("mono", "delaunay")].n_negative_pores == 0


def test_off_centre_throats_are_rarer_in_monodisperse_packs(nets):
    mono = 1 - nets[("mono", "delaunay")].throat_centered.mean()
    poly = 1 - nets[("poly", "delaunay")].throat_centered.mean()
    assert mono < poly
    # issue 2 (independent implementation): about 5 % of faces in a dense monodisperse
    # pack, a third in a polydisperse one. One 400-grain pack (20 packs, mean +- sd): mono
    # 0.0416 +- 0.0043, poly 0.355 +- 0.014, so each bound is at least 5 sd from the mean
    assert 0.02 < mono < 0.08
    assert 0.25 < poly < 0.45


def test_finney_throats_match_the_paper_monodisperse_values(finney_net):
    # the independent implementation: about 5 % of faces off-centre in a dense
    # monodisperse pack; the paper (Fig. 8, pack 4): median r_throat / R_avg = 0.28, C = 5.6
    off = 1 - finney_net.throat_centered.mean()
    assert 0.03 < off < 0.07
    assert np.median(finney_net.throat_r_inscribed) == pytest.approx(0.28, abs=0.015)
    assert np.median(finney_net.throat_c_crit) == pytest.approx(5.6, abs=0.3)


def test_finite_network_marks_the_pores_open_to_each_face(finney_net):
    net = finney_net
    assert not net.periodic
    assert set(net.pore_faces) == set(FACE_NAMES)
    assert net.coordination().max() == 4
    lo, hi = -8.0, 8.0
    for axis, name in enumerate("xyz"):
        minus, plus = net.pore_faces[f"{name}-"], net.pore_faces[f"{name}+"]
        assert minus.sum() > 50 and plus.sum() > 50
        assert np.all(net.pore_coords[minus, axis] < lo + 2.5)
        assert np.all(net.pore_coords[plus, axis] > hi - 2.5)
    # pores short of four throats are exactly those with boundary faces
    missing = 4 - net.coordination()
    np.testing.assert_array_equal(missing, np.bincount(net.boundary_pores, minlength=net.n_pores))
    assert np.all(np.isfinite(net.boundary_c_crit))
    # both porosity estimates of the same interior region agree (the Finney interior is ~0.36)
    assert net.porosity == pytest.approx(net.porosity_grains, abs=0.01)
    assert 0.34 < net.porosity < 0.39


def test_finite_network_of_a_periodic_box_recovers_the_periodic_pores(nets, mono_pack):
    L = mono_pack.box.lengths
    fin = extract_network(mono_pack, sub_box=(0, L[0], 0, L[1], 0, L[2]))
    per = nets[("mono", "delaunay")]
    assert fin.n_pores == per.n_pores
    np.testing.assert_allclose(np.sort(fin.pore_volume), np.sort(per.pore_volume), atol=1e-9)
    assert fin.n_throats + fin.boundary_pores.size // 2 == per.n_throats


def test_finite_pack_without_sub_box_is_refused_with_a_sub_box_inside_it(finney):
    with pytest.raises(ValueError, match=r"finite pack .* needs sub_box inside it.*e\.g\. sub_box=\(-8\.19, 8\.12"):
        extract_network(finney)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"tessellation": "voronoi"}, "tessellation must be one of"),
        ({"contact_gap": -1.0}, "contact_gap must be finite and >= 0"),
        ({"sub_box": (0, 1, 0, 1, 0)}, "sub_box must be 6 finite numbers"),
        ({"sub_box": (0, 1, 2, 1, 0, 1)}, "max must exceed min"),
    ],
)
def test_bad_options_are_refused_by_name(mono_pack, kwargs, message):
    with pytest.raises(ValueError, match=message):
        extract_network(mono_pack, **kwargs)


def test_sub_box_outside_a_finite_pack_is_refused(finney):
    with pytest.raises(ValueError, match="reaches outside the pack: its corner"):
        extract_network(finney, sub_box=(100, 101, 100, 101, 100, 101))


def test_sub_box_of_a_periodic_pack_wholly_in_another_image_is_refused(mono_pack):
    L = mono_pack.box.lengths[0]
    with pytest.raises(ValueError, match=r"lies outside the periodic cell .* e\.g\. sub_box=\(1, 6, 1, 6, 1, 6\)"):
        extract_network(mono_pack, sub_box=(1 + 3 * L, 6 + 3 * L, 1 - L, 6 - L, 1, 6))


def test_sub_box_reaching_beyond_the_periodic_cell_is_filled_by_images(mono_pack):
    c = extract_network(mono_pack, sub_box=(-2, 3, 1, 6, 1, 6))  # straddles x = 0
    d = extract_network(mono_pack.translated([3.0, 0, 0]), sub_box=(1, 6, 1, 6, 1, 6))
    assert c.n_pores == d.n_pores > 0
    np.testing.assert_allclose(np.sort(c.pore_volume), np.sort(d.pore_volume), atol=1e-9)
    assert c.porosity_grains == pytest.approx(d.porosity_grains, abs=1e-12)


def test_two_dimensional_packs_give_triangle_networks():
    # 2D networks are tested in test_network2d.py; here: a 2D pack is no longer refused
    grid = np.stack(np.meshgrid(np.arange(5), np.arange(5), indexing="ij"), axis=-1).reshape(-1, 2) * 2.0 + 1.0
    centers = grid + np.random.default_rng(0).uniform(-0.2, 0.2, grid.shape)
    net = extract_network(Packing(centers, np.full(25, 0.3), Box([10.0, 10.0])))
    assert net.dim == 2 and net.pore_grains.shape[1] == 3 and np.all(net.coordination() == 3)


def test_periodic_box_with_an_origin_gives_the_same_network(mono_pack, nets):
    o = np.array([-3.0, 10.0, 0.5])
    moved = Packing(mono_pack.centers + o, mono_pack.radii, Box(mono_pack.box.lengths, periodic=True, origin=o))
    net = extract_network(moved)
    ref = nets[("mono", "delaunay")]
    np.testing.assert_allclose(np.sort(net.throat_r_inscribed), np.sort(ref.throat_r_inscribed), atol=1e-9)
    assert np.all((net.pore_coords >= o) & (net.pore_coords < o + mono_pack.box.lengths))
    L = mono_pack.box.lengths
    fin = extract_network(moved, sub_box=(o[0], o[0] + L[0], o[1], o[1] + L[1], o[2], o[2] + L[2]))
    assert fin.n_pores == ref.n_pores


@pytest.mark.parametrize("tessellation", ["delaunay", "regular"])
def test_invariants_hold_on_a_large_lognormal_pack(tessellation, seed):
    from poregas.packing.generate import generate_packing

    pack = generate_packing(3000, distribution="lognormal", std=0.5, seed=seed(4))
    net = extract_network(pack, tessellation=tessellation)
    assert np.all(net.coordination() == 4)
    assert pack.n - net.n_edges + net.n_throats - net.n_pores == 0
    assert net.pore_volume.sum() == pytest.approx(pack.box.volume - pack.grain_volumes().sum(), rel=1e-11)
    k, _, _ = _canonical(net.pore_grains, net.pore_grain_shift)
    assert len(np.unique(k, axis=0)) == net.n_pores
    frac = net.n_negative_pores / net.n_pores
    if tessellation == "delaunay":
        # "about 1 % of pores at std/mean 0.5" (issue 2); 0.0086 +- 0.0014 (mean +- sd, 8 packs): 4.7 sd above 0.002
        assert 0.002 < frac < 0.03
    else:
        assert frac == 0


def test_a_network_records_its_domain_the_periodic_cell_or_its_sub_box(mono_pack, nets, tmp_path):
    assert nets[("mono", "delaunay")].domain == mono_pack.box
    fin = extract_network(mono_pack, sub_box=(-2, 3, 1, 6, 1.5, 6))
    dom = fin.domain
    assert dom.lengths.tolist() == [5.0, 5.0, 4.5] and dom.origin.tolist() == [-2.0, 1.0, 1.5]
    assert not dom.periodic.any()
    # the cells kept are those whose centroids lie in the domain
    assert np.all((fin.pore_coords >= dom.origin) & (fin.pore_coords <= dom.upper))
    back = type(fin).load(fin.save(tmp_path / "net.npz"))
    assert back.domain == dom


def _mixed(pack, periodic):
    return Packing(pack.centers, pack.radii, Box(pack.box.lengths, periodic=periodic))


def test_a_box_periodic_on_some_axes_only_needs_a_sub_box_inside_its_walls(mono_pack):
    mixed = _mixed(mono_pack, [True, True, False])
    with pytest.raises(ValueError, match=r"extract_network: a pack periodic along x, y only \(walls along z\) "
                                         r"needs sub_box.*e\.g\. sub_box="):
        extract_network(mixed)
    L = mono_pack.box.lengths
    with pytest.raises(ValueError, match=r"outside the grain centres' extent along the wall axes z"):
        extract_network(mixed, sub_box=(1, 5, 1, 5, -1.0, 5))
    with pytest.raises(ValueError, match="lies outside the periodic cell"):
        extract_network(mixed, sub_box=(L[0] + 1, L[0] + 5, 1, 5, 3, 6))


def test_a_mixed_box_network_equals_that_of_the_pack_tiled_by_hand_along_its_periodic_axes(mono_pack):
    """Periodic in x and y, walls in z: the copies come from Box.images; the reference tiles 3 x 3 copies
    of the grains as a finite pack, so no image code is involved."""
    L = mono_pack.box.lengths
    mixed = _mixed(mono_pack, [True, True, False])
    shifts = np.array([(i, j, 0) for i in (-1, 0, 1) for j in (-1, 0, 1)], float) * L
    tiled = Packing.finite((mono_pack.centers[None] + shifts[:, None]).reshape(-1, 3), np.tile(mono_pack.radii, 9))
    sub = (-2.0, 4.0, L[1] - 3.0, L[1] + 2.0, 3.0, L[2] - 3.0)  # straddles x = 0 and y = L
    a = extract_network(mixed, sub_box=sub)
    b = extract_network(tiled, sub_box=sub)
    assert a.n_pores == b.n_pores > 100 and a.n_throats == b.n_throats
    np.testing.assert_allclose(np.sort(a.pore_volume), np.sort(b.pore_volume), rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.sort(a.throat_r_inscribed), np.sort(b.throat_r_inscribed), rtol=0, atol=1e-9)
    assert a.porosity_grains == pytest.approx(b.porosity_grains, abs=1e-12)
    assert {f: int(m.sum()) for f, m in a.pore_faces.items()} == {f: int(m.sum()) for f, m in b.pore_faces.items()}
