"""Geometry builders: the grain level set is the exact signed distance of the shapes they describe."""

import numpy as np
import pytest

from poregas.levelset.geometries import (
    cell_centres,
    finney75,
    fracture2d,
    gap2d,
    grid_for_bounds,
    image_geometry,
    packing_subbox,
    polygon_signed_distance,
    slit2d,
    throat3,
    tube3d,
)
from poregas.packing import Box, Packing


def _pore_spans(psi: np.ndarray, axis: int = 0) -> bool:
    """True if pore cells (psi < 0) connect the low and high faces along ``axis``."""
    from scipy import ndimage

    lab, _ = ndimage.label(psi < 0)
    lo = set(np.unique(np.take(lab, 0, axis=axis))) - {0}
    hi = set(np.unique(np.take(lab, -1, axis=axis))) - {0}
    return bool(lo & hi)


def test_grid_for_bounds_centres_cells_on_the_box():
    g = grid_for_bounds((0.0, -1.0), (1.0, 1.0), 0.1)
    assert g.shape == (10, 20)
    x, y = cell_centres(g)
    assert x[0] == pytest.approx(0.05) and y[-1] == pytest.approx(0.95)


def test_polygon_signed_distance_matches_brute_force_on_a_triangle():
    rng = np.random.default_rng(1)
    tri = np.array([[0.0, 0.0], [2.0, 0.3], [0.5, 1.7]])
    pts = rng.uniform(-1, 3, size=(200, 2))
    d = polygon_signed_distance(pts, tri)
    # brute force: distance to densely sampled edges, sign from barycentric inside test
    t = np.linspace(0, 1, 3001)
    edge_pts = np.concatenate([tri[k] + t[:, None] * (tri[(k + 1) % 3] - tri[k]) for k in range(3)])
    brute = np.min(np.linalg.norm(pts[:, None, :] - edge_pts[None], axis=2), axis=1)
    v0, v1 = tri[1] - tri[0], tri[2] - tri[0]
    m = np.linalg.solve(np.column_stack([v0, v1]), (pts - tri[0]).T).T
    inside = (m[:, 0] >= 0) & (m[:, 1] >= 0) & (m.sum(1) <= 1)
    np.testing.assert_allclose(np.abs(d), brute, atol=2e-3)
    assert np.array_equal(d < 0, inside)


def test_gap2d_level_set_is_minus_half_the_gap_at_the_throat_centre():
    g = gap2d(0.4, radius=1.0, dx=0.02)
    x, y = cell_centres(g.grid)
    i, j = np.argmin(np.abs(x)), np.argmin(np.abs(y))
    # nearest cell centre to the throat centre: distance to the disk surfaces
    assert g.psi[i, j] == pytest.approx(1.0 - np.hypot(x[i], 1.2 - abs(y[j])), abs=1e-12)
    assert g.psi[i, j] == pytest.approx(-0.2, abs=0.02)
    open_cells = y[g.psi[i] < 0]
    assert open_cells.min() >= -0.2 and open_cells.max() <= 0.2
    assert g.exact_entry_curvature == pytest.approx(5.0)
    assert _pore_spans(g.psi, 0)


def test_gap2d_walls_close_the_channel_outside_the_disks():
    g = gap2d(0.5)
    x, y = cell_centres(g.grid)
    assert np.all(g.psi[:, np.abs(y) > 1.25] > 0)


def test_slit2d_is_the_signed_distance_to_the_walls():
    g = slit2d(0.5, dx=0.025)
    x, y = cell_centres(g.grid)
    # far from the mouth (x = 1.5) the level set is the distance to the nearest wall
    slit = (x > 1.5 + 0.4)[:, None] & (np.abs(y) < 0.5)[None]
    np.testing.assert_allclose(g.psi[slit], np.broadcast_to(np.abs(y) - 0.25, g.psi.shape)[slit], atol=1e-12)
    chamber = x < 1.5 - 0.7
    np.testing.assert_allclose(g.psi[chamber], np.broadcast_to(np.abs(y) - 0.625, (chamber.sum(), y.size)), atol=1e-12)
    assert g.exact_entry_curvature == pytest.approx(4.0)
    assert _pore_spans(g.psi, 0)


def test_tube3d_axis_is_one_radius_from_the_wall():
    g = tube3d(1.0, dx=0.1)
    x, y, z = cell_centres(g.grid)
    rho = np.hypot(y[:, None], z[None, :])
    # pore and near-wall cells away from the mouth (x = 2): distance to the wall
    far = (x > 2.0 + 0.9)[:, None, None] & (rho < 1.5)[None]
    np.testing.assert_allclose(g.psi[far], np.broadcast_to(rho - 1.0, g.psi.shape)[far], atol=1e-12)
    near = (x < 2.0 - 1.6)[:, None, None] & (rho < 2.0)[None]
    np.testing.assert_allclose(g.psi[near], np.broadcast_to(rho - 1.8, g.psi.shape)[near], atol=1e-12)
    assert g.exact_entry_curvature == pytest.approx(2.0)
    assert _pore_spans(g.psi, 0)


@pytest.mark.parametrize("gap", [0.0, 0.2])
def test_throat3_opening_in_the_plane_has_the_inscribed_radius(gap):
    g = throat3(gap, dx=0.02)
    r_in = (2 + gap) / np.sqrt(3) - 1
    assert g.params["r_inscribed"] == pytest.approx(r_in)
    x, y, z = cell_centres(g.grid)
    i = np.argmin(np.abs(x))
    # the largest clearance in the throat plane: the inscribed circle radius (grid offset |x_i| < dx)
    clearance = -g.psi[i].min()
    expected = np.hypot((2 + gap) / np.sqrt(3), x[i]) - 1
    assert clearance == pytest.approx(expected, abs=0.02)
    assert _pore_spans(g.psi, 0)


def test_throat3_touching_spheres_give_the_published_inscribed_and_eq1_values():
    p = throat3(0.0).params
    assert p["c_inscribed"] == pytest.approx(12.93, abs=0.005)
    assert p["c_eq1"] == pytest.approx(11.33, abs=0.005)


def test_throat3_only_opening_is_the_throat():
    g = throat3(0.0, dx=0.025)
    x, y, z = cell_centres(g.grid)
    # every pore cell lies inside the prism over the triangle of sphere centres
    yy, zz = np.meshgrid(y, z, indexing="ij")
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    tri = 2 / np.sqrt(3) * np.column_stack([np.cos(ang), np.sin(ang)])
    inside = polygon_signed_distance(np.stack([yy, zz], -1), tri) < 0
    assert np.all(inside[np.any(g.psi < 0, axis=0)])
    # and the throat plane is closed except near the centre (touching spheres)
    i = np.argmin(np.abs(x))
    assert np.hypot(yy, zz)[g.psi[i] < 0].max() < 2 / np.sqrt(3) - 0.5
    assert np.all(g.psi[:, 0, :] > 0) and np.all(g.psi[:, -1, :] > 0)


def test_fracture2d_throats_have_the_requested_apertures():
    g = fracture2d((0.6, 0.45, 0.3), dx=0.01)
    x, y = cell_centres(g.grid)
    for gap, xt in zip(g.params["gaps"] + [0.15], g.params["throat_x"]):
        i = np.argmin(np.abs(x - xt))
        open_y = y[g.psi[i] < 0]
        assert open_y.max() - open_y.min() + g.grid.dx == pytest.approx(gap, abs=2 * g.grid.dx)
    assert g.params["pairs"] == ["(A,B)", "(C,D)", "(E,F)", "(G,H)"]
    assert g.exact_entry_curvature == pytest.approx(2 / 0.15)
    assert _pore_spans(g.psi, 0)


def test_finney75_is_the_paper_sample():
    g = finney75()
    assert g.packing.n == 75
    assert g.grid.shape == (100, 100, 100) and g.grid.dx == pytest.approx(0.08)
    assert np.all(g.packing.radii == 1.0)
    assert g.open_faces
    assert g.porosity == pytest.approx(0.45, abs=0.01)
    # every sphere centre lies in the sample cube (no empty edges to percolate along)
    lo = np.asarray(g.grid.origin)
    assert np.all((g.packing.centers >= lo) & (g.packing.centers <= lo + g.grid.lengths))


def test_finney75_nearest_selection_is_the_75_central_spheres():
    from poregas.packing import central_spheres, finney_pack

    g = finney75(selection="nearest")
    ref = central_spheres(finney_pack(), 75, center=finney_pack().centers.mean(0))
    np.testing.assert_array_equal(np.sort(g.packing.centers, axis=0), np.sort(ref.centers, axis=0))


def test_packing_subbox_keeps_grains_cut_by_the_box_and_periodic_images():
    box = Box([4.0, 4.0], periodic=True)
    pack = Packing(np.array([[0.2, 2.0], [2.2, 2.0]]), np.array([0.5, 0.5]), box)
    g = packing_subbox(pack, (2.5, 4.5, 1.0, 3.0), dx=0.05)
    # grain 0 appears through its image at x = 4.2; grain 1 (2.2, 2.0) pokes in past x = 2.5
    assert g.packing.n == 2
    x, y = cell_centres(g.grid)
    j = np.argmin(np.abs(y - 2.0))
    i = np.argmin(np.abs(x - 4.2))
    assert g.psi[i, j] == pytest.approx(0.5 - abs(x[i] - 4.2) - 0.0, abs=0.03)
    assert g.psi[0, j] > 0  # grain 1 reaches x = 2.5


def test_packing_subbox_refuses_bad_bounds():
    pack = Packing.finite([[0.0, 0.0]], [1.0])
    with pytest.raises(ValueError, match="need 4 numbers"):
        packing_subbox(pack, (0, 1, 2))
    with pytest.raises(ValueError, match="max must exceed"):
        packing_subbox(pack, (1, 0, 0, 1))


@pytest.mark.parametrize("builder, kw, message", [
    (gap2d, {"gap": 0.0}, "gap"),
    (gap2d, {"gap": 0.5, "dx": 0.5}, "fewer than"),
    (slit2d, {"width": -1.0}, "width"),
    (tube3d, {"radius": float("nan")}, "radius"),
    (throat3, {"gap": -0.1}, "gap"),
    (fracture2d, {"gaps": (0.1, 2.5)}, "differ"),
])
def test_builders_name_the_bad_parameter(builder, kw, message):
    with pytest.raises(ValueError, match=message):
        builder(**kw)


def test_image_geometry_has_no_pore_error():
    with pytest.raises(ValueError, match="no pore"):
        image_geometry(np.ones((4, 4), bool))
    g = image_geometry(np.pad(np.ones((2, 2), bool), 3), dx=0.5)
    assert g.grid.shape == (8, 8) and g.psi.max() == pytest.approx(0.25)


# -- exact entry curvatures by PQS -------------------------------------------------
def _pqs_entry(geo, start=0.9, step=0.01):
    from poregas.levelset import run_pqs

    k = geo.exact_entry_curvature
    res = run_pqs(geo.psi, geo.grid, curvature_start=start * k, dkappa=step * k,
                  **geo.pqs_kwargs())
    return res.entry_curvature / k - 1.0


def test_gap2d_entry_curvature_converges_to_two_over_g_as_dx_shrinks():
    # 8 and 32 cells across the gap: the level set narrows the gap by about a cell, so the
    # error is positive, about dx/g, and falls with dx (first order); measured +8 % and +6 %
    # (curvature steps of 2 % from 0.9 x exact: the bracket adds at most 0.02)
    coarse = _pqs_entry(gap2d(0.5, dx=0.5 / 8), step=0.02)
    fine = _pqs_entry(gap2d(0.5, dx=0.5 / 32), step=0.02)
    assert 0.0 <= fine < coarse <= 1.5 / 8 + 0.02
    assert fine <= 1.5 / 32 + 0.02


@pytest.mark.parametrize("builder, size, cells", [pytest.param(gap2d, 0.5, 64, marks=pytest.mark.slow),  # minutes
                                                   (slit2d, 0.5, 20)])
def test_2d_entry_curvature_is_within_3_percent_at_stated_cells_across(builder, size, cells):
    # measured: slit2d at w/dx = 20 enters at +1.5 %; the walled two-disk gap2d, whose wetting
    # film on the curved grains lags by about a cell, at +3.5 % at g/dx = 40 and +2.5 % at 64
    err = _pqs_entry(builder(size, dx=size / cells), start=0.97, step=0.005)
    assert abs(err) <= 0.03


@pytest.mark.slow  # 35 s; 2/r within 3 % runs by default on a coarser tube in test_pqs.py
def test_tube3d_entry_curvature_two_over_r_within_3_percent_at_10_cells_per_radius():
    # measured: kappa = 2.02 (+1.0 %, steps of 0.5 %) on the 40^3 grid
    err = _pqs_entry(tube3d(1.0, dx=1.0 / 10), start=0.97, step=0.005)
    assert abs(err) <= 0.03


def test_a_periodic_sub_box_wholly_outside_the_cell_is_refused_as_network_and_drain_refuse_it():
    from poregas.levelset.geometries import packing_subbox
    from poregas.network import extract_network
    from poregas.packing import generate_packing

    pack = generate_packing(60, seed=1)
    L = pack.box.lengths
    far = (L[0] + 1, L[0] + 3, 1, 3, 1, 3)  # wholly in the next image along x
    with pytest.raises(ValueError, match="lies outside the periodic cell") as pqs_err:
        packing_subbox(pack, far, dx=0.2)
    with pytest.raises(ValueError, match="lies outside the periodic cell"):
        extract_network(pack, sub_box=far)
    assert "a sub-box must intersect the cell" in str(pqs_err.value)
