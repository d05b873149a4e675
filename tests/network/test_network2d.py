"""2D pore networks of disk packings: exact triangle pores, gap throats, contacts, periodic and finite."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.drainage.testing import periodic_triangular_disks
from poregas.network import (
    PoreNetwork,
    extract_network,
    gap_critical_curvature,
    pore_area,
    pore_inscribed_circle,
)
from poregas.packing import write_packing
from poregas.packing.box import Box
from poregas.packing.packing import Packing


def _random_disks(seed: int, n: int = 150, fraction: float = 0.4) -> Packing:
    """Random sequential addition of non-overlapping bidisperse disks (radii 1 and 1.4) in a periodic square."""
    rng = np.random.default_rng(seed)
    radii = np.where(np.arange(n) % 2, 1.4, 1.0)
    side = float(np.sqrt(np.pi * np.sum(radii**2) / fraction))
    centers = np.zeros((0, 2))
    placed = []
    for r in radii:
        while True:
            x = rng.uniform(0, side, 2)
            d = centers - x
            d -= side * np.round(d / side)
            if np.all(np.hypot(d[:, 0], d[:, 1]) > np.asarray(placed) + r):
                centers = np.vstack([centers, x])
                placed.append(r)
                break
    return Packing(centers, np.array(placed), Box([side, side], periodic=True))


def test_every_periodic_triangle_of_a_lattice_has_three_neighbours_and_gap_throats():
    g = 0.1
    net = extract_network(periodic_triangular_disks(8, 6, gap=g))
    assert net.dim == 2 and net.periodic
    assert (net.n_pores, net.n_throats) == (2 * 48, 3 * 48)
    assert np.all(net.coordination() == 3)
    assert net.pore_grains.shape == (96, 3) and net.throat_grains.shape == (144, 2)
    assert net.throat_shift.shape == (144, 2) and net.pore_coords.shape == (96, 2)
    # a gap g between unit disks: width g, inscribed radius g/2, entered exactly at C = 2 R / g
    np.testing.assert_allclose(net.throat_area, g, rtol=1e-12)
    np.testing.assert_allclose(net.throat_r_inscribed, g / 2, rtol=1e-12)
    np.testing.assert_allclose(net.throat_c_crit, 2.0 / g, rtol=1e-12)
    # equilateral pores: triangle minus three 60-degree sectors
    a = 2.0 + g
    np.testing.assert_allclose(net.pore_volume, np.sqrt(3) / 4 * a**2 - np.pi / 2, rtol=1e-12)
    assert net.n_contacts == 0  # the gap is ten times the default contact tolerance


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("tessellation", ["delaunay", "regular"])
def test_every_periodic_triangle_of_a_random_pack_has_three_neighbours(seed, tessellation):
    net = extract_network(_random_disks(seed), tessellation=tessellation)
    assert np.all(net.coordination() == 3)
    assert net.n_throats == 3 * net.n_pores // 2


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("tessellation", ["delaunay", "regular"])
def test_pore_areas_sum_to_the_pore_area_of_the_cell(seed, tessellation):
    pack = _random_disks(seed)
    net = extract_network(pack, tessellation=tessellation)
    cell_pore_area = pack.box.volume - np.pi * np.sum(pack.radii**2)
    assert net.pore_volume.sum() == pytest.approx(cell_pore_area, rel=1e-12)
    assert net.pore_cell_volume.sum() == pytest.approx(pack.box.volume, rel=1e-12)
    assert net.porosity == pytest.approx(net.porosity_grains, abs=1e-12)


def test_periodic_throat_shifts_join_neighbouring_triangles():
    pack = _random_disks(3)
    net = extract_network(pack)
    a, b = net.throat_conns.T
    far = net.pore_coords[b] + net.throat_shift * pack.box.lengths
    # centroids of two triangles sharing an edge are closer than twice the longest edge
    longest = 2 * (2 * 1.4) + 2 * pack.box.lengths.max() / np.sqrt(net.n_pores)
    assert np.all(np.linalg.norm(far - net.pore_coords[a], axis=1) < longest)
    assert np.any(net.throat_shift != 0)


def test_contacts_are_the_gap_edges_within_tolerance_with_their_two_triangles():
    net = extract_network(periodic_triangular_disks(6, 4, gap=0.0))
    assert net.n_contacts == net.n_throats == net.n_edges
    assert np.all(np.diff(net.contact_pore_ptr) == 2)
    np.testing.assert_allclose(net.contact_gap, 0.0, atol=1e-12)
    # touching disks close the gap (to round-off of the lattice coordinates: |g| < 1e-15)
    assert np.all(net.throat_c_crit > 1e14) and np.all(net.throat_r_inscribed < 1e-15)
    # each contact's pores are the two triangles of its edge, the second in the throat's image
    pairs = {tuple(sorted(g)) for g in net.throat_grains.tolist()}
    assert {tuple(sorted(g)) for g in net.contact_grains.tolist()} == pairs
    assert net.contact_pore_shift.shape == (2 * net.n_contacts, 2)


def test_finite_sub_box_marks_the_four_faces_and_one_triangle_boundary_edges():
    pack = periodic_triangular_disks(10, 8, gap=0.1)
    lo, hi = pack.box.origin, pack.box.upper
    sub = (lo[0] + 3, hi[0] - 3, lo[1] + 3, hi[1] - 3)
    net = extract_network(pack, sub_box=sub)
    assert not net.periodic and set(net.pore_faces) == {"x-", "x+", "y-", "y+"}
    assert all(m.any() for m in net.pore_faces.values())
    assert np.all(net.throat_shift == 0) and net.throat_shift.shape[1] == 2
    assert np.all(net.coordination() <= 3) and net.coordination().min() < 3
    np.testing.assert_allclose(net.boundary_c_crit, 20.0, rtol=1e-12)
    # each boundary edge is a missing neighbour: throats + boundary edges = 3 per pore
    assert 2 * net.n_throats + net.boundary_pores.size == 3 * net.n_pores
    inside = np.all((net.pore_coords >= np.array(sub[::2])) & (net.pore_coords <= np.array(sub[1::2])), axis=1)
    assert inside.all()


def test_a_finite_disk_pack_needs_a_sub_box_inside_it():
    pack = periodic_triangular_disks(12, 10)
    finite = Packing(pack.centers, pack.radii, Box(pack.box.lengths + 4, periodic=False, origin=[-2, -2]))
    with pytest.raises(ValueError, match="sub_box"):
        extract_network(finite)
    net = extract_network(finite, sub_box=(5, 18, 5, 13))
    assert net.dim == 2 and net.n_pores > 0


def test_gap_critical_curvature_is_two_r_avg_over_the_gap():
    c = gap_critical_curvature(np.array([0.5, 0.1, 0.0, -0.01]), 1.5)
    np.testing.assert_allclose(c[:2], [6.0, 30.0], rtol=1e-15)
    assert np.all(np.isinf(c[2:]))


def test_pore_area_and_inscribed_circle_of_three_touching_disks():
    s = np.sqrt(3.0)
    pts = np.array([[[0, 0], [2, 0], [1, s]]], float)
    assert pore_area(pts, np.ones((1, 3)))[0] == pytest.approx(s - np.pi / 2, rel=1e-14)
    r, centre, inside = pore_inscribed_circle(pts, np.ones((1, 3)))
    assert r[0] == pytest.approx(2 / s - 1, rel=1e-12) and inside[0]
    np.testing.assert_allclose(centre[0], [1, 1 / s], atol=1e-12)


def test_two_dimensional_network_saves_and_loads(tmp_path):
    net = extract_network(_random_disks(4))
    back = PoreNetwork.load(net.save(tmp_path / "net.npz"))
    assert back.dim == 2
    for name, value in net.array_fields().items():
        np.testing.assert_array_equal(getattr(back, name), value)


def test_cli_network_of_a_disk_file_writes_two_component_columns(tmp_path):
    path = tmp_path / "disks.xyr"
    write_packing(path, _random_disks(5))
    assert main(["network", str(path), "--out", str(tmp_path / "p"), "--no-plots", "--quiet"]) == 0
    header = (tmp_path / "p" / "throats.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["pore_a", "pore_b", "shift_x", "shift_y"] and "shift_z" not in header
    assert header[-2:] == ["grain_0", "grain_1"]
    pores = (tmp_path / "p" / "pores.csv").read_text().splitlines()[0].split(",")
    assert pores[:2] == ["x", "y"] and "z" not in pores and pores[-3:] == ["grain_0", "grain_1", "grain_2"]
    contacts = (tmp_path / "p" / "contacts.csv").read_text().splitlines()[0].split(",")
    assert "shift_y" in contacts and "shift_z" not in contacts
    summary = json.loads((tmp_path / "p" / "network.json").read_text())
    assert summary["neighbours_min"] == summary["neighbours_max"] == 3
    assert main(["network", str(path), "--sub-box", "5", "20", "5", "20", "--out", str(tmp_path / "f"),
                 "--no-plots", "--quiet"]) == 0
    pores = (tmp_path / "f" / "pores.csv").read_text().splitlines()[0].split(",")
    assert pores[-4:] == ["open_xmin", "open_xmax", "open_ymin", "open_ymax"]


def test_cli_network_refuses_a_six_number_sub_box_for_a_disk_file(tmp_path, capsys):
    path = tmp_path / "disks.xyr"
    write_packing(path, _random_disks(5))
    code = main(["network", str(path), "--sub-box", "5", "20", "5", "20", "0", "1", "--out", str(tmp_path / "p"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--sub-box must be 4 finite numbers" in err and "disks.xyr" in err


def test_openpnm_export_of_a_two_dimensional_network_puts_pores_in_the_plane_z_0():
    net = extract_network(periodic_triangular_disks(6, 4))
    d = net.to_openpnm()
    assert d["pore.coords"].shape == (net.n_pores, 3) and np.all(d["pore.coords"][:, 2] == 0)
    np.testing.assert_array_equal(d["pore.coords"][:, :2], net.pore_coords)
