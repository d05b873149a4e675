"""Fluid forces on grains: pressure integrated over the part of each grain surface a domain bounds."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.fluid import Fluid
from poregas.dem.fluid_forces import (
    drag_forces,
    fluid_forces,
    fluid_stiffness,
    force_weights,
    forces_from_weights,
    sector_face_weights,
    throat_drag_weights,
)
from poregas.dem.fluid_mesh import build_fluid_mesh
from poregas.dem.fluid_network import fluid_geometry, permeability
from poregas.network.geometry import disk_gaps, face_open_area
from poregas.network.tessellation import face_vertices

from ._fluid_samples import disks, spheres


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_pressure_exerts_no_net_force_on_any_grain(dim, seed):
    x, r, box = disks(6, 8, seed(5)) if dim == 2 else spheres(4, seed(5))
    mesh = build_fluid_mesh(x, r, box)
    pos = mesh.positions(x, box.lengths)
    p = 1e5
    f = fluid_forces(pos, r[mesh.cell_grains], mesh.cell_grains, np.full(mesh.n_domains, p), len(x),
                     throat_conns=mesh.throat_conns, throat_local=mesh.throat_local)
    scale = p * r.max() ** (dim - 1)  # the force on one sector
    assert np.abs(f).max() < 1e-12 * scale


@pytest.mark.parametrize("dim", [2, 3])
def test_fluid_forces_of_any_pressures_sum_to_zero_in_a_periodic_cell(dim, seed):
    # momentum: with the throat drag each throat puts dp times its whole face on the skeleton, and every
    # face is shared by two domains, so the forces of any pressure field cancel over a periodic cell
    # (the sector pressures alone leave sum_f dp A_open m_f: 8 % of one sector's force per grain here)
    x, r, box = disks(6, 8, seed(8)) if dim == 2 else spheres(4, seed(8))
    mesh = build_fluid_mesh(x, r, box)
    pos = mesh.positions(x, box.lengths)
    p = np.random.default_rng(seed(8)).uniform(0.0, 1e5, mesh.n_domains)
    f = fluid_forces(pos, r[mesh.cell_grains], mesh.cell_grains, p, len(x), throat_conns=mesh.throat_conns,
                     throat_local=mesh.throat_local)
    scale = 1e5 * r.max() ** (dim - 1)
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * scale * len(x)
    sector_only = fluid_forces(pos, r[mesh.cell_grains], mesh.cell_grains, p, len(x))
    assert np.abs(sector_only.sum(axis=0)).max() > 1e-3 * scale


@pytest.mark.parametrize("dim", [2, 3])
def test_steady_flow_loads_the_skeleton_with_the_pressure_drop_times_the_cross_section(dim, seed):
    # Terzaghi's seepage force: a sample sealed on axis ax, its + face held at P and its - face at 0,
    # in steady flow. The fluid pushes the grains with -P A (A the cross-section) plus, on the grains the
    # sealing plane cuts, the jump P over their sectors on the sealed faces (computed here from the
    # unsealed mesh's faces across the plane: whole face minus open face). Exact (round-off), where the
    # sector pressures alone give 0.3 % (2D) / 7 % (3D) of P A.
    x, r, box = disks(6, 8, seed(9)) if dim == 2 else spheres(4, seed(9))
    ax = dim - 1
    fl = Fluid(a0=1e-5, conductance="lubrication")
    sealed = build_fluid_mesh(x, r, box, sealed_axis=ax)
    geo = fluid_geometry(sealed, x, box.lengths, r, fl)
    big_p = 1e5
    p = permeability(sealed, geo, box.lengths, fl, pressure_drop=big_p)["pressure"]
    f = fluid_forces(geo.pos, geo.radii, sealed.cell_grains, p, len(x), throat_conns=sealed.throat_conns,
                     throat_local=sealed.throat_local).sum(axis=0)
    whole = build_fluid_mesh(x, r, box)
    assert np.array_equal(whole.cell_grains, sealed.cell_grains)
    cross = whole.throat_shift[:, ax] != 0
    conns, local = whole.throat_conns[cross], whole.throat_local[cross]
    face = geo.pos[conns[:, 0][:, None], face_vertices(dim)[local]]
    if dim == 2:
        e = face[:, 1] - face[:, 0]
        area = np.column_stack([-e[:, 1], e[:, 0]])
    else:
        area = 0.5 * np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0])
    area *= np.sign(np.einsum("ij,ij->i", area, face[:, 0] - geo.pos[conns[:, 0], local]))[:, None]
    solid = area - throat_drag_weights(geo.pos, geo.radii, conns, local)
    cut = ((p[conns[:, 0]] - p[conns[:, 1]])[:, None] * solid).sum(axis=0)
    cross_section = float(np.prod(np.delete(box.lengths, ax)))
    expected = cut.copy()
    expected[ax] -= big_p * cross_section
    assert np.allclose(f, expected, rtol=0, atol=1e-12 * big_p * cross_section)
    old = fluid_forces(geo.pos, geo.radii, sealed.cell_grains, p, len(x)).sum(axis=0)
    assert abs(old[ax] - expected[ax]) > 1e-3 * big_p * cross_section


def test_2d_force_on_a_disk_is_pressure_times_chord_towards_its_centre():
    # equilateral triangle of side 3, disks of radius 1: each arc spans 60 degrees, chord = 2 sin(30) = 1
    s = 3.0
    pos = np.array([[[0.0, 0.0], [s, 0.0], [s / 2, s * np.sqrt(3) / 2]]])
    f = fluid_forces(pos, np.ones((1, 3)), np.array([[0, 1, 2]]), np.array([2.0]), 3)
    centroid = pos[0].mean(axis=0)
    for i in range(3):
        away = (pos[0, i] - centroid) / np.linalg.norm(pos[0, i] - centroid)
        assert np.allclose(f[i], 2.0 * 1.0 * away, rtol=0, atol=1e-14)


def test_3d_force_matches_a_quadrature_of_pressure_over_the_spherical_cap():
    rng = np.random.default_rng(0)
    pos = np.array([[[0.0, 0.0, 0.0], [3.0, 0.2, 0.1], [0.8, 2.9, -0.3], [0.5, 0.7, 3.1]]])
    r = np.array([[1.0, 0.9, 1.1, 0.8]])
    w = sector_face_weights(pos, r)[0]
    # independent: -int n dA over the part of sphere 0 inside the tetrahedron (Monte Carlo, 2e6 points)
    n = rng.normal(size=(2_000_000, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    pts = pos[0, 0] + r[0, 0] * n
    a = pos[0, 1:] - pos[0, 0]
    lam = np.linalg.solve(a.T, (pts - pos[0, 0]).T).T  # barycentric coordinates of vertices 1..3
    inside = np.all(lam >= 0, axis=1) & (lam.sum(axis=1) <= 1)
    area = 4 * np.pi * r[0, 0] ** 2
    quad = -(n * inside[:, None]).sum(axis=0) * area / len(n)
    assert np.allclose(w[0], quad, rtol=0, atol=3e-3 * np.linalg.norm(quad) + 2e-3)


@pytest.mark.parametrize("dim", [2, 3])
def test_net_force_of_a_domain_is_minus_pressure_times_its_open_face_areas(dim, seed):
    x, r, box = disks(5, 6, seed(6)) if dim == 2 else spheres(3, seed(6))
    mesh = build_fluid_mesh(x, r, box)
    pos = mesh.positions(x, box.lengths)
    rad = r[mesh.cell_grains]
    w = sector_face_weights(pos, rad).sum(axis=1)  # (T, d): force of a unit pressure on the domain's grains
    fv = face_vertices(dim)
    expected = np.zeros_like(w)
    centroid = pos.mean(axis=1)
    for j in range(dim + 1):
        face = pos[:, fv[j]]
        if dim == 2:
            e = face[:, 1] - face[:, 0]
            normal = np.column_stack([-e[:, 1], e[:, 0]]) / np.linalg.norm(e, axis=1)[:, None]
            open_area = disk_gaps(face, rad[:, fv[j]])
        else:
            normal = np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0])
            normal /= np.linalg.norm(normal, axis=1)[:, None]
            open_area = face_open_area(face, rad[:, fv[j]])
        normal *= np.sign(np.einsum("ij,ij->i", normal, face[:, 0] - centroid))[:, None]
        expected -= open_area[:, None] * normal
    assert np.allclose(w, expected, rtol=0, atol=1e-12 * r.max() ** (dim - 1))


def test_fluid_stiffness_matches_the_finite_difference_of_the_undrained_force(seed):
    x, r, box = disks(6, 8, seed(7), gap=0.05)
    mesh = build_fluid_mesh(x, r, box)
    fl = Fluid(bulk_modulus=1e6, a0=1e-5)
    g0 = fluid_geometry(mesh, x, box.lengths, r, fl)
    mass = fl.rho(0.0) * g0.volume
    k = fluid_stiffness(g0.pos, g0.radii, mesh.cell_grains, g0.volume, fl.bulk_modulus, len(x))
    h = 1e-9
    grain = 7
    fd = 0.0
    for axis in range(2):
        x1 = x.copy()
        x1[grain, axis] += h
        g1 = fluid_geometry(mesh, x1, box.lengths, r, fl)
        f = fluid_forces(g1.pos, g1.radii, mesh.cell_grains, fl.pressure(mass, g1.volume), len(x))
        fd += -f[grain, axis] / h
    # trace of the stiffness: sum_t K_f |W|^2 / V takes dVp = W . dx, leaving out the change of the sector
    # angles as the grain moves (3 % here); an estimate for the time-step bound, which halves it anyway
    assert fd == pytest.approx(k[grain], rel=0.06)


@pytest.mark.parametrize("dim", [2, 3])
def test_steady_flow_between_drained_walls_loads_grains_and_walls_with_the_pressure_drop(dim, seed):
    # walls on the last axis, the + wall's domains at P, the - wall's at 0, steady flow: the fluid pushes
    # the skeleton with exactly -P A (Terzaghi's seepage force, no sealing plane through the grains) and
    # the walls with P A and 0 (the wall faces' whole area: no grain lies on a wall face)
    from .test_fluid_mesh import _walled

    x, r, box = _walled(dim, seed(12))
    ax = dim - 1
    mesh = build_fluid_mesh(x, r, box)
    xa, ra = mesh.points(x, r, box.lengths, box.origin)
    fl = Fluid(a0=1e-5, conductance="lubrication")
    geo = fluid_geometry(mesh, xa, box.lengths, ra, fl)
    big_p = 1e5
    p = permeability(mesh, geo, box.lengths, fl, pressure_drop=big_p)["pressure"]
    f = fluid_forces(geo.pos, geo.radii, mesh.cell_grains, p, len(xa), throat_conns=mesh.throat_conns,
                     throat_local=mesh.throat_local, n_real=len(x))
    area = float(np.prod(np.delete(box.lengths, ax)))
    expected = np.zeros(dim)
    expected[ax] = -big_p * area
    assert np.allclose(f[:len(x)].sum(axis=0), expected, rtol=0, atol=1e-12 * big_p * area)
    assert np.all(f[len(x):] == 0.0)
    assert np.allclose(mesh.wall_force(geo.pos, p), [0.0, big_p * area], rtol=0, atol=1e-12 * big_p * area)


def _numpy_face_normals(pos):
    """Reference (numpy): outward unit normals (T, k, d) and sizes (T, k) of every domain face (opposite vertex j)."""
    t, k, d = pos.shape
    fv = face_vertices(d)
    normal = np.empty((t, k, d))
    size = np.empty((t, k))
    for j in range(k):
        face = pos[:, fv[j]]
        if d == 2:
            e = face[:, 1] - face[:, 0]
            n = np.column_stack([-e[:, 1], e[:, 0]])
            size[:, j] = np.linalg.norm(e, axis=1)
        else:
            n = np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0])
            size[:, j] = 0.5 * np.linalg.norm(n, axis=1)
        n /= np.linalg.norm(n, axis=1)[:, None]
        normal[:, j] = n * np.sign(np.einsum("ij,ij->i", n, face[:, 0] - pos[:, j]))[:, None]
    return normal, size


def _numpy_sectors(pos, radii):
    """Reference (numpy): sector area A[t, i, j] of grain i on the face opposite j (0 for i == j)."""
    t, k, d = pos.shape
    area = np.zeros((t, k, k))
    for j in range(k):
        for i in range(k):
            if i == j:
                continue
            if d == 2:
                area[:, i, j] = radii[:, i]
                continue
            p, q = [v for v in range(k) if v not in (i, j)]
            u, v = pos[:, p] - pos[:, i], pos[:, q] - pos[:, i]
            cosang = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
            area[:, i, j] = 0.5 * np.arccos(np.clip(cosang, -1.0, 1.0)) * radii[:, i] ** 2
    return area


def _numpy_fluid_forces(pos, radii, grains, p, conns, local, n_grains, n_real):
    """Reference (numpy, the formulas the kernels replaced): sector forces plus throat drag (module docstring)."""
    d = pos.shape[2]
    normal, size = _numpy_face_normals(pos)
    area = _numpy_sectors(pos, radii)
    w = np.einsum("tij,tjc->tic", area, normal)
    out = np.zeros((n_grains, d))
    np.add.at(out, grains.ravel(), (p[:, None, None] * w).reshape(-1, d))
    a = conns[:, 0]
    open_area = size[a, local] - area[a, :, local].sum(axis=1)
    drag_w = open_area[:, None] * normal[a, local]
    fg = grains[a[:, None], face_vertices(d)[local]]
    real = fg < n_real
    share = ((p[a] - p[conns[:, 1]]) / real.sum(axis=1))[:, None] * drag_w
    for v in range(d):
        np.add.at(out, fg[real[:, v], v], share[real[:, v]])
    return out, w, drag_w


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("walled", [False, True])
def test_fluid_force_kernels_equal_the_numpy_formulas_to_round_off(dim, walled, seed):
    # the serial numba kernels against the numpy formulas (sector weights, open-face drag shared by the real
    # grains of each face): equal to round-off; the coupled model's path (weights reused, the mesh's cached
    # face topology) gives the same bytes as fluid_forces
    from .test_fluid_mesh import _walled

    if walled:
        x, r, box = _walled(dim, seed(13))
    else:
        x, r, box = disks(6, 8, seed(13)) if dim == 2 else spheres(4, seed(13))
    mesh = build_fluid_mesh(x, r, box)
    xa, ra = mesh.points(x, r, box.lengths, box.origin)
    geo = fluid_geometry(mesh, xa, box.lengths, ra, Fluid(a0=1e-5))
    n_real = len(x)
    p = np.random.default_rng(seed(13)).uniform(0.0, 1e5, mesh.n_domains)
    conns, local = mesh.throat_conns, mesh.throat_local
    ref, ref_w, ref_drag = _numpy_fluid_forces(geo.pos, geo.radii, mesh.cell_grains, p, conns, local, len(xa), n_real)
    scale = 1e5 * r.max() ** (dim - 1)  # the force on one sector
    f = fluid_forces(geo.pos, geo.radii, mesh.cell_grains, p, len(xa), throat_conns=conns, throat_local=local,
                     n_real=n_real if walled else None)
    assert np.allclose(f, ref, rtol=0, atol=1e-13 * scale)
    w, drag_w = force_weights(geo.pos, geo.radii, conns, local)
    assert np.array_equal(w, sector_face_weights(geo.pos, geo.radii))
    assert np.array_equal(drag_w, throat_drag_weights(geo.pos, geo.radii, conns, local))
    assert np.allclose(w, ref_w, rtol=0, atol=1e-13 * r.max() ** (dim - 1))
    assert np.allclose(drag_w, ref_drag, rtol=0, atol=1e-13 * r.max() ** (dim - 1))
    faces = mesh.throat_faces
    assert mesh.throat_faces is faces  # computed once per mesh
    assert np.array_equal(faces.grains, mesh.face_grains())
    assert np.array_equal(faces.count, (faces.grains < n_real).sum(axis=1))
    cached = forces_from_weights(w, drag_w, mesh.cell_grains, faces, conns, p, len(xa))
    assert np.array_equal(cached, f)
    assert np.array_equal(fluid_forces(geo.pos, geo.radii, mesh.cell_grains, p, len(xa), throat_conns=conns,
                                       throat_local=local, throat_faces=faces), f)
    sector_only = fluid_forces(geo.pos, geo.radii, mesh.cell_grains, p, len(xa))
    drag = drag_forces(drag_w, faces.grains, conns, p, len(xa), n_real if walled else None)
    assert np.array_equal(sector_only + drag, f)
    if walled:
        assert np.all(drag[n_real:] == 0.0) and np.abs(drag[:n_real]).max() > 1e-3 * scale


def test_fluid_force_functions_refuse_bad_shapes_and_indices():
    pos = np.array([[[0.0, 0.0], [3.0, 0.0], [1.5, 2.5]]])
    rad = np.ones((1, 3))
    with pytest.raises(ValueError, match=r"force_weights: pos must be \(T, d \+ 1, d\)"):
        force_weights(pos[:, :2], rad[:, :2], np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
    with pytest.raises(ValueError, match=r"throat_conns must be domains in \[0, 1\)"):
        force_weights(pos, rad, np.array([[0, 1]]), np.array([0]))
    with pytest.raises(ValueError, match=r"fluid_forces: grains must be in \[0, 3\)"):
        fluid_forces(pos, rad, np.array([[0, 1, 3]]), np.array([1.0]), 3)
    with pytest.raises(ValueError, match="drag_forces: a throat's face has no real grain"):
        drag_forces(np.ones((1, 2)), np.array([[1, 2]]), np.array([[0, 0]]), np.array([1.0]), 3, n_real=1)
