"""ParaView files of packings, networks and drainages, read back with meshio (an independent reader): the counts
and arrays are those of the objects, periodic throats are drawn to the image of their far pore, and every
drainage frame agrees with the drainage curve's own accounting (pore water, connected menisci, invaded throats)."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.drainage.result import CONNECTED_WATER, GAS, TRAPPED_WATER
from poregas.io.paraview import (
    network_drawing,
    write_drainage_vtk,
    write_network_vtk,
    write_packing_vtk,
)
from poregas.network import extract_network
from poregas.network.network import FACE_WORDS
from poregas.packing import generate_packing

meshio = pytest.importorskip("meshio")


@pytest.fixture(scope="module")
def sample(seed):
    """A 150-sphere periodic pack, its periodic network and the finite network of its whole cell."""
    pack = generate_packing(150, seed=seed(4))
    L = pack.box.lengths
    return pack, extract_network(pack), extract_network(pack, sub_box=(0, L[0], 0, L[1], 0, L[2]))


def _flat(block_list):
    """A meshio cell-data entry (one array per cell block) as one flat array."""
    return np.concatenate([b.ravel() for b in block_list])


@pytest.mark.parametrize("dim", [2, 3])
def test_packing_file_holds_every_grain_centre_with_its_radius(tmp_path, sample, seed, dim):
    pack = sample[0] if dim == 3 else generate_packing(60, dim=2, seed=seed(5))
    m = meshio.read(write_packing_vtk(tmp_path / "packing.vtu", pack))
    x3 = pack.centers if dim == 3 else np.column_stack([pack.centers, np.zeros(pack.n)])
    np.testing.assert_array_equal(m.points, x3)
    np.testing.assert_array_equal(m.point_data["radius"].ravel(), pack.radii)
    np.testing.assert_array_equal(m.point_data["grain"].ravel(), np.arange(pack.n))
    assert [(c.type, c.data.ravel().tolist()) for c in m.cells] == [("vertex", list(range(pack.n)))]


def test_periodic_network_file_holds_pores_and_throats_drawn_to_the_far_pores_image(tmp_path, sample):
    net = sample[1]
    m = meshio.read(write_network_vtk(tmp_path / "network.vtu", net))
    pore = m.point_data["pore"].ravel()
    image = m.point_data["image"].ravel().astype(bool)
    crossing = np.any(net.throat_shift != 0, axis=1)
    keys = {(int(b), *map(int, s)) for b, s in zip(net.throat_conns[crossing, 1], net.throat_shift[crossing])}
    assert crossing.sum() > 100 and image.sum() == len(keys)  # one point per distinct (far pore, shift)
    assert m.points.shape == (net.n_pores + len(keys), 3) and not image[: net.n_pores].any()
    np.testing.assert_array_equal(pore[: net.n_pores], np.arange(net.n_pores))
    np.testing.assert_array_equal(m.point_data["volume"].ravel(), net.pore_volume[pore])
    np.testing.assert_array_equal(m.point_data["r_inscribed"].ravel(), net.pore_r_inscribed[pore])
    (lines,) = [c.data for c in m.cells if c.type == "line"]
    assert lines.shape == (net.n_throats, 2)
    # each line runs from pore a to pore b shifted by its throat's image: coords[b] + shift L, to round-off
    a, b = net.throat_conns.T
    np.testing.assert_array_equal(pore[lines], net.throat_conns)
    want = net.pore_coords[b] + net.throat_shift * net.box.lengths - net.pore_coords[a]
    np.testing.assert_allclose(m.points[lines[:, 1]] - m.points[lines[:, 0]], want, rtol=0, atol=1e-12)
    # ... so no line spans the cell: every one is shorter than half the box along each axis
    assert np.all(np.abs(want) < net.box.lengths / 2)
    assert np.array_equal(_flat(m.cell_data["periodic"]).astype(bool), crossing)
    np.testing.assert_array_equal(_flat(m.cell_data["r_inscribed"]), net.throat_r_inscribed)
    np.testing.assert_array_equal(_flat(m.cell_data["area"]), net.throat_area)
    c = net.throat_c_crit
    np.testing.assert_array_equal(_flat(m.cell_data["c_crit"]), np.where(np.isfinite(c), c, np.nan))


def test_finite_network_file_marks_the_pores_open_to_each_face_and_draws_no_images(tmp_path, sample):
    net = sample[2]
    m = meshio.read(write_network_vtk(tmp_path / "network.vtu", net))
    np.testing.assert_array_equal(m.points, net.pore_coords)
    assert not m.point_data["image"].any()
    np.testing.assert_array_equal(m.cells[0].data, net.throat_conns)
    for face, mask in net.pore_faces.items():
        np.testing.assert_array_equal(m.point_data[f"open_{FACE_WORDS[face]}"].ravel(), mask.astype(np.uint8))
    assert set(net.pore_faces) == {"x-", "x+", "y-", "y+", "z-", "z+"} and all(v.any() for v in net.pore_faces.values())


def test_2d_network_drawing_puts_the_images_in_the_plane(seed):
    net = extract_network(generate_packing(60, dim=2, seed=seed(5)))
    d = network_drawing(net)
    a, b = net.throat_conns.T
    np.testing.assert_allclose(d.points[d.lines[:, 1]] - d.points[d.lines[:, 0]],
                               net.pore_coords[b] + net.throat_shift * net.box.lengths - net.pore_coords[a], atol=1e-12)
    assert d.points.shape[1] == 2 and d.image.sum() > 0


def test_drainage_frames_agree_with_the_drainage_curve_at_every_step(tmp_path, sample, seed):
    net = sample[1]
    res = drain(net, sources=2, seed=seed(1), dc=0.05)
    series = write_drainage_vtk(tmp_path / "vtk", net, res)
    curve, n = res.curve, net.n_pores
    # the collection, parsed here with ElementTree: frames in order, time = the step's curvature
    ds = ET.parse(tmp_path / "vtk" / "drainage.pvd").getroot().findall("Collection/DataSet")
    times = np.array([float(d.get("timestep")) for d in ds])
    steps = np.searchsorted(curve["curvature"], times)
    np.testing.assert_array_equal(curve["curvature"][steps], times)
    assert steps[0] == 0 and np.all(np.diff(steps) > 0) and 10 < len(ds) <= res.n_steps
    assert [d.get("file") for d in ds] == [p.name for _, p in series.frames]
    total = net.pore_volume.sum()
    seen = set()
    for d, s in zip(ds, steps):
        m = meshio.read(tmp_path / "vtk" / d.get("file"))
        state = m.point_data["state"].ravel()[:n]
        throat = _flat(m.cell_data["state"])
        assert m.points.shape[0] >= n and throat.size == net.n_throats
        seen |= set(np.unique(state).tolist())
        # pore water (connected + trapped) is the curve's Sw less its ring water
        water = net.pore_volume[state != GAS].sum() / total
        assert water == pytest.approx(curve["sw"][s] - curve["sw_rings"][s], abs=1e-12)
        # a connected meniscus sits in a throat between a gas pore and a connected-water pore
        ends = np.sort(state[net.throat_conns], axis=1)
        assert np.sum((ends[:, 0] == GAS) & (ends[:, 1] == CONNECTED_WATER)) == curve["menisci_connected"][s]
        assert np.mean(throat == GAS) == pytest.approx(curve["throats_invaded_fraction"][s], abs=1e-15)
        assert np.all(throat[np.all(ends == TRAPPED_WATER, axis=1)] == TRAPPED_WATER)
    assert seen == {GAS, CONNECTED_WATER, TRAPPED_WATER}
    # a step without a frame has the state of the frame before it: ParaView shows that frame until the next
    framed = np.searchsorted(steps, np.arange(res.n_steps), side="right") - 1
    for s in range(res.n_steps):
        np.testing.assert_array_equal(res.pore_states(s), res.pore_states(int(steps[framed[s]])))
