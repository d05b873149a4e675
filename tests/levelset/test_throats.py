"""Single-throat PQS problems: local geometry, Eq. 1 fit, and the entry curvature of three touching spheres."""

from types import SimpleNamespace

import numpy as np
import pytest

from poregas.levelset.geometries import cell_centres, polygon_signed_distance
from poregas.levelset.throats import (
    _inscribed_radius_2d,
    fit_eq1_constant,
    local_throat_problem,
    throat3_entry_curvature,
    throat_entry_curvatures,
)
from poregas.packing import Packing

S3 = np.sqrt(3.0)
H = 2 * np.sqrt(2 / 3)  # apex height of a regular tetrahedron of touching unit spheres


def bipyramid(extra: bool = False) -> Packing:
    """Two regular tetrahedral pores of touching unit spheres sharing the face (0, 1, 2)."""
    tri = np.array([[0, 0, 0], [2, 0, 0], [1, S3, 0]], float)
    c = tri.mean(0)
    pts = [*tri, c + [0, 0, H], c - [0, 0, H]]
    if extra:  # a sphere beside the face, outside the throat triangle
        pts.append(c + [0, -1.9, -0.3])
    return Packing.finite(np.array(pts), np.ones(len(pts)))


def test_inscribed_radius_of_three_touching_equal_spheres_is_2_over_sqrt3_minus_1():
    ang = 2 * np.pi * np.arange(3) / 3
    tri = 2 / S3 * np.column_stack([np.cos(ang), np.sin(ang)])
    assert _inscribed_radius_2d(tri, np.ones(3)) == pytest.approx(2 / S3 - 1, abs=1e-9)


def test_inscribed_radius_of_unequal_grains_is_bracketed_by_a_dense_search(seed):
    # clearance(P) = min_i |P - X_i| - r_i is 1-Lipschitz, so its maximum over the triangle lies between the best
    # point of a barycentric grid and that value plus the largest distance from a triangle point to the grid
    rng = np.random.default_rng(seed(4))
    u = np.linspace(0.0, 1.0, 301)
    l1, l2 = np.meshgrid(u, u, indexing="ij")
    ok = l1 + l2 <= 1.0 + 1e-12
    lam = np.column_stack([l1[ok], l2[ok], 1.0 - l1[ok] - l2[ok]])
    for _ in range(20):
        p2 = rng.uniform(-1, 1, size=(3, 2)) * 0.4 + np.array([[0, 0], [2.1, 0], [1, 1.9]])
        r = rng.uniform(0.8, 1.2, size=3)
        pts = lam @ p2
        best = np.max(np.min(np.hypot(pts[:, 0, None] - p2[:, 0], pts[:, 1, None] - p2[:, 1]) - r, axis=1))
        edges = np.linalg.norm(p2 - np.roll(p2, 1, axis=0), axis=1)
        h = edges.max() / 300  # a grid cell's diameter bounds the distance to the nearest grid point
        got = _inscribed_radius_2d(p2, r)
        assert best - 1e-12 <= got <= best + h


def test_local_problem_opens_only_the_throat_and_keeps_the_downstream_pore():
    pack = bipyramid(extra=True)
    prob = local_throat_problem(pack, (0, 1, 2), 3, dx=0.04)
    geo = prob.geometry
    x, y, z = cell_centres(geo.grid)
    # the upstream apex (grain 4) is removed from the channel, the downstream apex (3) kept at +x
    kept = geo.packing.centers
    assert np.any(np.isclose(kept[:, 0], H)) and not np.any(np.isclose(kept[:, 0], -H))
    assert prob.r_inscribed == pytest.approx(2 / S3 - 1, abs=1e-9)
    yy, zz = np.meshgrid(y, z, indexing="ij")
    tri = (pack.centers[:3] - pack.centers[:3].mean(0)) @ prob.rotation[1:].T
    inside = polygon_signed_distance(np.stack([yy, zz], -1), tri) < 0
    upstream = x < 0
    pore_up = np.any(geo.psi[upstream] < 0, axis=0)
    assert np.all(inside[pore_up]), "upstream pore space must lie in the prism over the throat"
    # in the cell layer nearest the face plane the opening is the throat: clearance <= r_in (+ offset)
    i = np.argmin(np.abs(x))
    assert -geo.psi[i].min() <= prob.r_inscribed + abs(x[i]) + 1e-9
    # the pass plane lies beyond any meniscus held in the throat but short of the apex sphere
    assert 2 * prob.r_inscribed <= prob.x_pass < H - 1
    assert prob.r_avg == 1.0


def test_local_problem_direction_follows_the_downstream_apex():
    pack = bipyramid()
    a = local_throat_problem(pack, (0, 1, 2), 3, dx=0.05)
    b = local_throat_problem(pack, (0, 1, 2), 4, dx=0.05)
    np.testing.assert_allclose(a.rotation[0], -b.rotation[0], atol=1e-12)


def test_local_problem_refuses_bad_grains():
    pack = bipyramid()
    with pytest.raises(ValueError, match="distinct"):
        local_throat_problem(pack, (0, 0, 1), 3, dx=0.05)
    line = Packing.finite(np.array([[0, 0, 0], [2, 0, 0], [4, 0, 0]], float), np.ones(3))
    with pytest.raises(ValueError, match="collinear"):
        local_throat_problem(line, (0, 1, 2), None, dx=0.05)


def test_fit_of_the_eq1_constant_recovers_a_known_shift():
    c_ins = np.array([8.0, 10.0, 12.9, np.nan])
    a, rms = fit_eq1_constant(c_ins, c_ins - 1.25)
    assert a == pytest.approx(1.25) and rms == pytest.approx(0.0, abs=1e-12)
    a, rms = fit_eq1_constant(c_ins[:3], c_ins[:3] - np.array([1.0, 1.5, 1.25]))
    assert a == pytest.approx(1.25) and rms == pytest.approx(np.sqrt((0.25**2 * 2) / 3))


def test_three_touching_spheres_enter_near_the_mayer_stowe_princen_value():
    # MS-P (prism of three touching cylinders): C = 11.32; Eq. 1: 11.33; inscribed circle: 12.93.
    # PQS in the real sphere geometry at 4 cells per inscribed radius (measured: C in (11.12, 11.25];
    # with ladder steps of 0.25 %: 11.25 at r/dx = 4 and (11.215, 11.247] at r/dx = 6):
    # within 5 % of MS-P (a prism model: real spheres may differ a little) and below the
    # inscribed-circle bound (the meniscus is not a spherical cap: wetting stays in the cusps).
    out = throat3_entry_curvature(0.0, dx=(2 / S3 - 1) / 4, fine=0.01, start=0.8, sw_tol=1e-4,
                                  max_iter=20000)
    assert out["c_below"] < out["c_pqs"] < out["c_inscribed"]
    assert out["c_pqs"] == pytest.approx(11.32, rel=0.05)


def test_network_throat_table_of_a_bipyramid_has_the_pqs_entry_beside_eq1(tmp_path):
    pack = bipyramid()
    net = SimpleNamespace(
        r_avg=1.0,
        throat_r_inscribed=np.array([2 / S3 - 1]),
        throat_grains=np.array([[0, 1, 2]]),
        throat_conns=np.array([[1, 0]]),
        pore_grains=np.array([[0, 1, 2, 3], [0, 1, 2, 4]]),
    )
    # (one throat: the sample is that throat whatever the seed)
    table = throat_entry_curvatures(net, pack, sample=1, seed=0, dx=(2 / S3 - 1) / 4, fine=0.01, max_iter=20000)
    c = table.columns
    assert c["c_eq1"][0] == pytest.approx(11.33, abs=0.005)
    assert 9.0 < c["c_pqs"][0] < c["c_inscribed"][0]
    assert table.fitted_constant == pytest.approx(c["c_inscribed"][0] - c["c_pqs"][0])
    table.save(tmp_path / "throats.csv")
    assert (tmp_path / "throats.csv").read_text().startswith("throat,pore_a,pore_b,r_inscribed")
