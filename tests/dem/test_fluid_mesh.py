"""Fluid domains: periodic Delaunay cells of the grain centres, sealed faces, geometry that follows the grains."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.fluid import Fluid
from poregas.dem.fluid_mesh import build_fluid_mesh, pore_volumes, throat_gaps
from poregas.dem.fluid_network import fluid_geometry
from poregas.packing.box import Box

from ._fluid_samples import disks, spheres


@pytest.mark.parametrize("dim", [2, 3])
def test_pore_volumes_sum_to_box_minus_grains(dim, seed):
    x, r, box = disks(6, 8, seed(1)) if dim == 2 else spheres(5, seed(1))
    mesh = build_fluid_mesh(x, r, box)
    pos = mesh.positions(x, box.lengths)
    grains = np.pi * r**2 if dim == 2 else 4.0 / 3.0 * np.pi * r**3
    total = pore_volumes(pos, r[mesh.cell_grains]).sum()
    assert total == pytest.approx(box.volume - grains.sum(), rel=1e-12)


def test_positions_are_unchanged_when_a_grain_is_wrapped_across_a_face(seed):
    x, r, box = disks(6, 8, seed(2))
    mesh = build_fluid_mesh(x, r, box)
    moved = x.copy()
    moved[3, 0] += box.lengths[0]  # the same grain seen in the next image
    a = mesh.positions(x, box.lengths)
    b = mesh.positions(moved, box.lengths)
    assert np.allclose(a, b, rtol=0, atol=1e-15)


def test_sealed_axis_removes_the_throats_crossing_the_face(seed):
    x, r, box = disks(6, 8, seed(3))
    full = build_fluid_mesh(x, r, box)
    sealed = build_fluid_mesh(x, r, box, sealed_axis=1)
    crossing = np.count_nonzero(full.throat_shift[:, 1] != 0)
    assert crossing > 0
    assert sealed.n_throats == full.n_throats - crossing
    assert np.all(sealed.throat_shift[:, 1] == 0)
    top, bottom = sealed.face_domains["y+"], sealed.face_domains["y-"]
    assert len(np.intersect1d(top, bottom)) == 0
    cy = np.mod(sealed.positions(x, box.lengths).mean(axis=1)[:, 1], box.lengths[1])
    # a domain touching the top face lies in the top layer, within two rows of grains of it
    rows = 2 * 2.1 * r[0]
    assert cy[top].min() > box.lengths[1] - 2 * rows and cy[bottom].max() < 2 * rows


def test_walled_box_is_refused():
    x, r, _ = disks(4, 4, 0)
    box = Box(np.array([1.0, 1.0]), periodic=np.array([True, False]))
    with pytest.raises(ValueError, match="periodic box on every axis"):
        build_fluid_mesh(x, r, box)


def test_2d_gaps_of_a_lattice_are_its_surface_gap():
    x, r, box = disks(6, 8, 0, gap=0.1, jitter=0.0)
    mesh = build_fluid_mesh(x + 1e-9 * np.arange(len(x))[:, None] % 3, r, box)
    pos = mesh.positions(x, box.lengths)
    g = throat_gaps(mesh.face_points(pos), r[mesh.face_grains()])
    assert np.allclose(g, 0.1 * r[0], rtol=0, atol=1e-12)


def test_3d_gap_is_the_diameter_of_the_face_inscribed_circle():
    # three equal touching spheres: inscribed circle radius R (2/sqrt(3) - 1)
    R = 1.0
    face = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, np.sqrt(3.0), 0.0]]])
    g = throat_gaps(face, np.full((1, 3), R))
    assert g[0] == pytest.approx(2 * R * (2 / np.sqrt(3) - 1), rel=1e-12)


def test_affine_compaction_shrinks_the_total_pore_volume_by_the_box_change(seed):
    x, r, box = disks(6, 8, seed(4))
    mesh = build_fluid_mesh(x, r, box)
    fl = Fluid(a0=1e-5)
    g0 = fluid_geometry(mesh, x, box.lengths, r, fl)
    s = np.array([0.99, 0.995])
    g1 = fluid_geometry(mesh, x * s, box.lengths * s, r, fl)
    assert g0.pore_volume.sum() - g1.pore_volume.sum() == pytest.approx(box.volume * (1 - s.prod()), rel=1e-10)
