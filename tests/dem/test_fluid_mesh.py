"""Fluid domains: periodic Delaunay cells of the grain centres, sealed faces, geometry that follows the grains."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.fluid import Fluid
from poregas.dem.fluid_mesh import build_fluid_mesh, pore_volumes, throat_gaps
from poregas.dem.fluid_network import fluid_geometry
from poregas.network.tessellation import face_vertices
from poregas.packing.box import Box

from ._fluid_samples import disks, spheres, walled_disks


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


def _walled(dim, seed):
    if dim == 2:
        return walled_disks(6, 8, seed)
    x, r, box = spheres(4, seed)
    lo, hi = x[:, 2].min() - 1.1 * r[0], x[:, 2].max() + 1.1 * r[0]
    return x - np.array([0.0, 0.0, lo]), r, Box(np.append(box.lengths[:2], hi - lo), periodic=[True, True, False])


@pytest.mark.parametrize("dim", [2, 3])
def test_walled_domains_fill_the_box_between_the_walls_and_close_on_them(dim, seed):
    x, r, box = _walled(dim, seed(11))
    mesh = build_fluid_mesh(x, r, box)
    ax = dim - 1
    assert mesh.walled and mesh.wall_axis == ax and mesh.sealed_axis == ax and mesh.n_grains == len(x)
    xa, ra = mesh.points(x, r, box.lengths, box.origin)
    pos = mesh.positions(xa, box.lengths)
    # every domain lies between the walls, and the domains tile the box: pore volumes sum to the box
    # volume minus the grains' (exact: the sectors around each grain close, the wall faces are planar)
    assert pos[..., ax].min() >= -1e-12 * box.lengths[ax] and pos[..., ax].max() <= box.lengths[ax] * (1 + 1e-12)
    grain_volume = np.pi * r**2 if dim == 2 else 4 / 3 * np.pi * r**3
    vp = pore_volumes(pos, ra[mesh.cell_grains])
    assert vp.sum() == pytest.approx(box.volume - grain_volume.sum(), rel=1e-12)
    # the wall faces lie on the wall planes and cover each wall once
    dom, loc, side = mesh.wall_faces.T
    face = pos[dom[:, None], face_vertices(dim)[loc]]
    assert np.allclose(face[..., ax], np.where(side == 0, 0.0, box.lengths[ax])[:, None], rtol=0,
                       atol=1e-12 * box.lengths[ax])
    lateral = float(np.prod(np.delete(box.lengths, ax)))
    assert np.allclose(mesh.wall_force(pos, np.ones(mesh.n_domains)), lateral, rtol=1e-12)
    # no throat crosses a wall, and the two walls' domains are apart
    assert len(np.intersect1d(mesh.face_domains[f"{'xyz'[ax]}-"], mesh.face_domains[f"{'xyz'[ax]}+"])) == 0
    assert not np.any((mesh.face_grains() >= len(x)).all(axis=1))


def test_walls_on_two_axes_are_refused():
    x, r, _ = disks(4, 4, 0)
    box = Box(np.array([1.0, 1.0]), periodic=np.array([False, False]))
    with pytest.raises(ValueError, match="walls on one axis"):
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


def test_3d_gaps_match_the_general_inscribed_circle_routine(seed):
    # the closed-form tangent-circle path and the network's general routine (with the edge candidates) agree,
    # on a pack's faces and on random faces (many not decided by the tangent circle)
    from poregas.dem._kernels_fluid import face_tangent_gaps
    from poregas.network.geometry import throat_inscribed_circle

    x, r, box = spheres(5, seed(21))
    mesh = build_fluid_mesh(x, r, box)
    pos = mesh.positions(x, box.lengths)
    fpos, frad = mesh.face_points(pos), r[mesh.face_grains()]
    rng = np.random.default_rng(seed(22))
    cases = [(np.ascontiguousarray(fpos), np.ascontiguousarray(frad, dtype=float)),
             (rng.normal(size=(4000, 3, 3)), rng.uniform(0.01, 1.0, size=(4000, 3)))]
    for random, (p, q) in enumerate(cases):
        ref = 2.0 * throat_inscribed_circle(p, q)[0]
        g = throat_gaps(p, q)
        assert np.allclose(g, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        fast = face_tangent_gaps(p, q)[1]
        assert fast.any()
        if random:
            assert not fast.all()  # both paths were taken
