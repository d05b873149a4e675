"""Throat circles, pore spheres, solid angles, volumes and areas against exact and brute-force answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from poregas.network import (
    critical_curvature,
    face_open_area,
    pore_inscribed_sphere,
    pore_volume,
    solid_angles,
    throat_inscribed_circle,
)

S3 = np.sqrt(3.0)


def _clearance(p, X, r):
    return np.min(np.linalg.norm(p[..., None, :] - X, axis=-1) - r, axis=-1)


def _brute_max(X, r, rng, n=100_000):
    """Max clearance over the simplex X (k+1 vertices): dense sampling, then a smooth
    constrained polish (maximise t subject to |P - X_i| - r_i >= t, P in the simplex)."""
    k = X.shape[0]
    w = rng.dirichlet(np.ones(k), n)
    vals = _clearance(w @ X, X, r)
    best = float(vals.max())
    for start in w[np.argsort(vals)[-4:]]:
        z0 = np.concatenate([start, [_clearance(start @ X, X, r)]])
        cons = [
            {"type": "eq", "fun": lambda z: z[:k].sum() - 1.0},
            {"type": "ineq", "fun": lambda z: np.linalg.norm(z[:k] @ X - X, axis=1) - r - z[k]},
        ]
        res = minimize(lambda z: -z[k], z0, method="SLSQP", constraints=cons,
                       bounds=[(0, 1)] * k + [(None, None)], options={"ftol": 1e-14, "maxiter": 500})
        lam = np.clip(res.x[:k], 0, None)
        lam /= lam.sum()
        best = max(best, float(_clearance(lam @ X, X, r)))
    return best


def _bary(p, X):
    """Barycentric coordinates of p with respect to simplex X (k+1, 3), least squares."""
    E = (X[1:] - X[0]).T
    lam, *_ = np.linalg.lstsq(E, p - X[0], rcond=None)
    return np.concatenate([[1 - lam.sum()], lam])


def test_three_touching_equal_spheres_give_r_and_c_of_the_paper():
    R = 1.7
    X = np.array([[[0, 0, 0], [2, 0, 0], [1, S3, 0]]]) * R + np.array([0.3, -2.0, 5.0])
    r, centre, inside = throat_inscribed_circle(X, np.full((1, 3), R))
    assert r[0] == pytest.approx(R * (2 / S3 - 1), rel=1e-13)
    assert inside[0]
    np.testing.assert_allclose(centre[0], X[0].mean(axis=0), atol=1e-12)
    c = critical_curvature(r, R)
    assert c[0] == pytest.approx(2 / (2 / S3 - 1) - 1.6, rel=1e-12)
    assert round(float(c[0]), 2) == 11.33


def test_throat_circle_of_unequal_touching_circles_solves_descartes():
    # three mutually tangent circles: the inner tangent circle's curvature is
    # k4 = k1 + k2 + k3 + 2 sqrt(k1 k2 + k2 k3 + k3 k1) (Descartes' theorem)
    r1, r2, r3 = 1.0, 2.0, 3.0
    a, b, c = r2 + r3, r1 + r3, r1 + r2  # side lengths opposite each vertex
    A = np.zeros(3)
    B = np.array([c, 0, 0])
    x = (b**2 + c**2 - a**2) / (2 * c)
    C = np.array([x, np.sqrt(b**2 - x**2), 0])
    X = np.array([[A, B, C]])
    r, _, inside = throat_inscribed_circle(X, np.array([[r1, r2, r3]]))
    k = 1 / r1 + 1 / r2 + 1 / r3 + 2 * np.sqrt(1 / (r1 * r2) + 1 / (r2 * r3) + 1 / (r3 * r1))
    assert inside[0]
    assert r[0] == pytest.approx(1 / k, rel=1e-12)


@pytest.mark.parametrize("n", [120])  # brute force: 0.13 s a face
def test_throat_circle_matches_brute_force_on_random_faces(n):
    rng = np.random.default_rng(7)
    X = rng.uniform(-1, 1, (n, 3, 3)) * 2.5
    r = rng.uniform(0.2, 1.6, (n, 3))
    got, centre, inside = throat_inscribed_circle(X, r)
    assert (~inside).sum() >= 5, "the sample must include constrained (off-centre) throats"
    for i in range(n):
        best = _brute_max(X[i], r[i], rng)
        # the answer is attained at a point of the face ...
        lam = _bary(centre[i], X[i])
        assert lam.min() > -1e-9
        assert _clearance(centre[i], X[i], r[i]) == pytest.approx(got[i], abs=1e-12)
        # ... and no point of the face does better
        assert got[i] >= best - 1e-9
        assert got[i] <= best + 1e-6


def test_off_centre_throat_sits_on_the_edge_of_the_wide_gap():
    # a flat face: grains A, B (r = 1) two apart, a small grain C (r = 0.2) just above
    # the middle of AB. The circle tangent to all three is centred below AB (outside
    # the face); the throat is centred on AB where the clearances of A and C cross:
    # x - 1 = sqrt((x - 2)^2 + 0.25) - 0.2  ->  x = 3.61 / 2.4, r = x - 1.
    X = np.array([[[0, 0, 0], [4, 0, 0], [2, 0.5, 0]]])
    r = np.array([[1.0, 1.0, 0.2]])
    got, centre, inside = throat_inscribed_circle(X, r)
    assert not inside[0]
    x = 3.61 / 2.4
    assert got[0] == pytest.approx(x - 1, rel=1e-12)
    assert abs(centre[0, 1]) < 1e-12  # on the edge AB (mirror image x -> 4 - x is equally good)
    assert got[0] == pytest.approx(_brute_max(X[0], r[0], np.random.default_rng(1)), abs=1e-7)


def test_overlapping_grains_still_leave_the_exact_opening():
    # A and B overlap by 0.2; the opening lies between the pair and C
    X = np.array([[[0, 0, 0], [1.8, 0, 0], [0.9, 2.5, 0]]])
    r = np.array([[1.0, 1.0, 1.0]])
    got, centre, _ = throat_inscribed_circle(X, r)
    assert got[0] > 0
    assert got[0] == pytest.approx(_brute_max(X[0], r[0], np.random.default_rng(2)), abs=1e-7)


def test_closed_face_has_nonpositive_radius_and_infinite_curvature():
    X = np.array([[[0, 0, 0], [1, 0, 0], [0.5, 0.8, 0]]])
    r = np.array([[1.0, 1.0, 1.0]])
    got, _, _ = throat_inscribed_circle(X, r)
    assert got[0] <= 0
    assert np.isinf(critical_curvature(got, 1.0)[0])


def test_regular_tetrahedron_of_touching_spheres_has_the_known_hole():
    R = 0.8
    X = np.array([[[0, 0, 0], [2, 0, 0], [1, S3, 0], [1, S3 / 3, np.sqrt(8 / 3)]]]) * R
    r, centre, inside = pore_inscribed_sphere(X, np.full((1, 4), R))
    assert inside[0]
    assert r[0] == pytest.approx(R * (np.sqrt(1.5) - 1), rel=1e-12)


@pytest.mark.parametrize("n", [60])  # brute force: 0.14 s a cell
def test_pore_sphere_matches_brute_force_on_random_cells(n):
    rng = np.random.default_rng(11)
    X = rng.uniform(-1, 1, (n, 4, 3)) * 2.5
    r = rng.uniform(0.2, 1.5, (n, 4))
    got, centre, inside = pore_inscribed_sphere(X, r)
    assert (~inside).sum() >= 3
    for i in range(n):
        best = _brute_max(X[i], r[i], rng, n=60_000)
        assert _bary(centre[i], X[i]).min() > -1e-9
        assert _clearance(centre[i], X[i], r[i]) == pytest.approx(got[i], abs=1e-12)
        assert got[i] >= best - 1e-9
        assert got[i] <= best + 1e-6


def test_solid_angles_of_cube_corner_and_regular_tetrahedron():
    corner = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]], float)
    om = solid_angles(corner)
    assert om[0, 0] == pytest.approx(np.pi / 2, rel=1e-13)
    reg = np.array([[[0, 0, 0], [2, 0, 0], [1, S3, 0], [1, S3 / 3, np.sqrt(8 / 3)]]])
    np.testing.assert_allclose(solid_angles(reg)[0], np.arccos(23 / 27), rtol=1e-12)


def test_pore_volume_of_regular_tetrahedron_is_tetrahedron_minus_four_sectors():
    R = 1.0
    X = np.array([[[0, 0, 0], [2, 0, 0], [1, S3, 0], [1, S3 / 3, np.sqrt(8 / 3)]]])
    v_tet = 8 / (6 * np.sqrt(2))  # edge 2
    expected = v_tet - 4 * np.arccos(23 / 27) * R**3 / 3
    assert pore_volume(X, np.ones((1, 4)))[0] == pytest.approx(expected, rel=1e-12)


def test_open_area_of_three_touching_circles():
    R = 1.3
    X = np.array([[[0, 0, 0], [2, 0, 0], [1, S3, 0]]]) * R
    expected = S3 * R**2 - np.pi * R**2 / 2
    assert face_open_area(X, np.full((1, 3), R))[0] == pytest.approx(expected, rel=1e-12)


def test_geometry_refuses_bad_shapes_and_radii():
    with pytest.raises(ValueError, match="shape"):
        throat_inscribed_circle(np.zeros((2, 4, 3)), np.ones((2, 4)))
    with pytest.raises(ValueError, match="radii must be > 0"):
        pore_inscribed_sphere(np.random.default_rng(0).random((1, 4, 3)), np.zeros((1, 4)))


def test_face_bounds_from_throat_radii_leave_pore_spheres_unchanged():
    rng = np.random.default_rng(5)
    X = rng.uniform(-1, 1, (4000, 4, 3)) * 2.5
    r = rng.uniform(0.2, 1.5, (4000, 4))
    faces = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    tr, _, _ = throat_inscribed_circle(X[:, faces].reshape(-1, 3, 3), r[:, faces].reshape(-1, 3))
    plain = pore_inscribed_sphere(X, r)
    bounded = pore_inscribed_sphere(X, r, tr.reshape(-1, 4))
    for a, b in zip(plain, bounded):
        assert np.array_equal(a, b)
    with pytest.raises(ValueError, match="face_bound"):
        pore_inscribed_sphere(X, r, tr[:10])
