"""Geometry of Delaunay pores and throats: inscribed circles and spheres, volumes, areas (3D and 2D).

All functions take the vertex positions of the cells (or faces) directly, already
unwrapped into one periodic image, so they work the same for periodic and finite
networks.

2D (disks; exact)
-----------------
A pore is a Delaunay triangle of disk centres, its area the triangle minus the
three disk sectors (the sector angles are the triangle's angles:
:func:`pore_area`); a throat is a triangle edge between two disks at centre
distance ``d``: its width is the gap ``g = d - r1 - r2`` (the constriction),
its inscribed radius ``g / 2``. A meniscus arc tangent to both disks (contact
angle 0) is smallest when it is centred on the gap, so the exact 2D entry
curvature is ``kappa = 2 / g`` and the critical curvature
``C_crit = 2 R_avg / g`` (:func:`gap_critical_curvature`), not Eq. 1, which
is a fit for 3D throats.
"""

from __future__ import annotations

import numpy as np

from . import _kernels, _kernels_clearance

#: Additive correction of Eq. 1 (Mason and Mellor 1995).
EQ1_CORRECTION = 1.6


def _check(points: np.ndarray, radii: np.ndarray, k: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    points = np.ascontiguousarray(points, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if points.ndim != 3 or points.shape[1:] != (k, 3):
        raise ValueError(f"{name}: points must have shape (n, {k}, 3), got {points.shape}")
    if radii.shape != points.shape[:2]:
        raise ValueError(f"{name}: radii must have shape {points.shape[:2]}, got {radii.shape}")
    if not (np.all(np.isfinite(points)) and np.all(np.isfinite(radii))):
        raise ValueError(f"{name}: points and radii must be finite")
    if np.any(radii <= 0):
        raise ValueError(f"{name}: radii must be > 0")
    return points, radii


def throat_inscribed_circle(points: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest circle in each face plane, centred in the face, that clears its three grains.

    In the plane of a Delaunay face the three grains appear as circles of their own
    radii centred at the triangle's vertices. The throat radius is

        r = max over P in the closed triangle of  min_i ( |P - X_i| - r_i ).

    When the circle tangent to the three grain circles (the Apollonius problem
    ``|P - X_i| = r_i + r``, solved exactly: two linear equations and a quadratic)
    has its centre inside the triangle, that circle is the answer. Otherwise the
    maximum lies on an edge, where two clearances are equal; every such crossing
    is evaluated, so the result is exact for unequal radii and any triangle shape.

    Overlapping or touching grains need no special case: an edge with
    overlapping grains simply has a negative crossing value, and the opening that
    remains elsewhere in the face is found. If the three grain circles cover the
    whole triangle the returned radius is <= 0 (the face is closed); callers set
    the throat radius to 0 and its critical curvature to +inf.

    Parameters
    ----------
    points : ndarray, shape (n, 3, 3)
        Vertex (grain centre) positions of each face.
    radii : ndarray, shape (n, 3)
        Grain radii at those vertices.

    Returns
    -------
    r : ndarray, shape (n,)
        Throat radius (may be <= 0 for a closed face).
    center : ndarray, shape (n, 3)
        Centre of the throat circle.
    interior : ndarray of bool, shape (n,)
        True where the tangent (Apollonius) circle's centre lies inside the face;
        False where the throat is the constrained circle centred on an edge.

    Examples
    --------
    Three touching spheres of radius 1 leave a throat of radius 2/sqrt(3) - 1:

    >>> import numpy as np
    >>> s = np.sqrt(3.0)
    >>> pts = np.array([[[0, 0, 0], [2, 0, 0], [1, s, 0]]], float)
    >>> r, c, inside = throat_inscribed_circle(pts, np.ones((1, 3)))
    >>> bool(abs(r[0] - (2 / s - 1)) < 1e-12), bool(inside[0])
    (True, True)
    """
    points, radii = _check(points, radii, 3, "throat_inscribed_circle")
    if points.shape[0] == 0:
        return np.zeros(0), np.zeros((0, 3)), np.zeros(0, bool)
    return _kernels_clearance.face_max_clearance(points, radii)


def pore_inscribed_sphere(
    points: np.ndarray, radii: np.ndarray, face_bound: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest sphere centred in each tetrahedron that clears its four grains.

    ``max over P in the closed tetrahedron of min_i (|P - X_i| - r_i)``: the sphere
    tangent to all four grains when its centre is inside the cell, otherwise the
    best constrained sphere centred on a face or an edge (all critical points of
    the clearance are enumerated exactly; see :mod:`poregas.network._kernels_clearance`).

    Parameters
    ----------
    points : ndarray, shape (n, 4, 3)
        Vertex positions of each cell.
    radii : ndarray, shape (n, 4)
        Grain radii.
    face_bound : ndarray, shape (n, 4), optional
        Upper bounds of ``min_i (|P - X_i| - r_i)`` over the three grains of the
        face opposite vertex j, over that face: the throat radii
        (:func:`throat_inscribed_circle`) of the cell's faces, ``+inf`` where
        unknown. Faces that cannot beat the best candidate found so far are
        skipped; the result is the same, about twice as fast in dense packs.

    Returns
    -------
    r : ndarray, shape (n,)
        Inscribed radius (<= 0 if the grains fill the cell).
    center : ndarray, shape (n, 3)
    interior : ndarray of bool, shape (n,)
        True where the four-sphere tangent sphere is centred inside the cell.

    Examples
    --------
    Four touching unit spheres at the vertices of a regular tetrahedron leave a
    hole of radius sqrt(3/2) - 1:

    >>> import numpy as np
    >>> s = np.sqrt(3.0)
    >>> pts = np.array([[[0, 0, 0], [2, 0, 0], [1, s, 0], [1, s / 3, np.sqrt(8 / 3)]]])
    >>> r, c, inside = pore_inscribed_sphere(pts, np.ones((1, 4)))
    >>> bool(abs(r[0] - (np.sqrt(1.5) - 1)) < 1e-12)
    True
    """
    points, radii = _check(points, radii, 4, "pore_inscribed_sphere")
    if face_bound is None:
        face_bound = np.full(radii.shape, np.inf)
    face_bound = np.ascontiguousarray(face_bound, dtype=np.float64)
    if face_bound.shape != radii.shape:
        raise ValueError(f"pore_inscribed_sphere: face_bound must have shape {radii.shape}, got {face_bound.shape}")
    if np.any(np.isnan(face_bound)):
        raise ValueError("pore_inscribed_sphere: face_bound must not contain NaN")
    if points.shape[0] == 0:
        return np.zeros(0), np.zeros((0, 3)), np.zeros(0, bool)
    return _kernels_clearance.cell_max_clearance(points, radii, face_bound)


def pore_inscribed_circle(points: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """2D pores: largest circle centred in each triangle that clears its three disks (exact).

    The same maximisation as :func:`throat_inscribed_circle` (the circle
    tangent to the three disks when its centre is inside the triangle, else
    the best circle centred on an edge), with the triangle in the plane z = 0.

    Parameters
    ----------
    points : ndarray (n, 3, 2)
    radii : ndarray (n, 3)

    Returns
    -------
    r : ndarray (n,)
        Inscribed radius (<= 0 if the disks cover the triangle).
    center : ndarray (n, 2)
    interior : ndarray of bool (n,)
    """
    points = np.asarray(points, dtype=np.float64)
    padded = np.concatenate([points, np.zeros(points.shape[:2] + (1,))], axis=2)
    r, center, interior = throat_inscribed_circle(padded, radii)
    return r, center[:, :2], interior


def critical_curvature(r_inscribed: np.ndarray, r_avg: float, constant: float = EQ1_CORRECTION) -> np.ndarray:
    """Dimensionless critical curvature of a throat, Eq. 1: ``C = 2 R_avg / r - constant`` (the paper's 1.6).

    Every use of Eq. 1 in poregas goes through this function (and its inverse
    :func:`eq1_throat_radius`); the throat-PQS feature fits ``constant``.
    Closed throats (``r <= 0``) get ``C = +inf``: no finite capillary pressure opens them.

    >>> float(critical_curvature(np.array([2 / np.sqrt(3) - 1]), 1.0)[0])  # doctest: +ELLIPSIS
    11.328...
    """
    r = np.asarray(r_inscribed, dtype=float)
    out = np.full(r.shape, np.inf)
    ok = r > 0
    out[ok] = 2.0 * r_avg / r[ok] - constant
    return out


def eq1_throat_radius(c: np.ndarray | float, r_avg: float = 1.0, constant: float = EQ1_CORRECTION) -> np.ndarray:
    """Eq. 1 inverted: the throat radius ``r = 2 R_avg / (C + constant)`` that opens at dimensionless curvature ``C``.

    >>> float(eq1_throat_radius(11.328, 1.0))  # doctest: +ELLIPSIS
    0.1547...
    """
    return 2.0 * r_avg / (np.asarray(c, dtype=float) + constant)


def gap_critical_curvature(gap: np.ndarray, r_avg: float) -> np.ndarray:
    """Exact 2D critical curvature of a gap between two disks: ``C = kappa R_avg = 2 R_avg / g``.

    A meniscus arc tangent to both disks (contact angle 0) is smallest, radius
    ``g / 2``, when centred on the gap, so gas enters at ``kappa = 2 / g``.
    Closed gaps (``g <= 0``: touching or overlapping disks) get ``+inf``.

    >>> float(gap_critical_curvature(np.array([0.18]), 1.0)[0])  # doctest: +ELLIPSIS
    11.11...
    """
    g = np.asarray(gap, dtype=float)
    out = np.full(g.shape, np.inf)
    ok = g > 0
    out[ok] = 2.0 * r_avg / g[ok]
    return out


def disk_gaps(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Surface gap ``|X_1 - X_0| - r_0 - r_1`` of each disk pair, points (n, 2, 2), radii (n, 2); < 0 overlapping."""
    return np.linalg.norm(points[:, 1] - points[:, 0], axis=1) - radii.sum(axis=1)


def simplex_volume(points: np.ndarray) -> np.ndarray:
    """Unsigned volume of d-simplices ``points`` (n, d + 1, d): tetrahedra (d = 3) or triangle areas (d = 2)."""
    if points.shape[-1] == 3:
        return tetra_volume(points)
    a = points[:, 1] - points[:, 0]
    b = points[:, 2] - points[:, 0]
    return 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def _simplices(points: np.ndarray, k: int, name: str) -> np.ndarray:
    """``points`` as contiguous float64 (n, k, 3): 2D vertices (n, k, 2) get a zero z component."""
    points = np.asarray(points, dtype=np.float64)
    dims = (2, 3) if k == 3 else (3,)
    if points.ndim != 3 or points.shape[1] != k or points.shape[2] not in dims:
        raise ValueError(f"{name}: points must have shape (n, {k}, 3){' or (n, 3, 2)' if k == 3 else ''}, "
                         f"got {points.shape}")
    if points.shape[2] == 2:
        points = np.concatenate([points, np.zeros(points.shape[:2] + (1,))], axis=2)
    return np.ascontiguousarray(points)


def _radii(radii: np.ndarray, points: np.ndarray, name: str) -> np.ndarray:
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if radii.shape != points.shape[:2]:
        raise ValueError(f"{name}: radii must have shape {points.shape[:2]}, got {radii.shape}")
    return radii


def _triangle_minus_sectors(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Triangle area minus the three grain sectors (angle = the triangle's angle at the vertex), points (n, 3, 2|3).

    One parallel numba pass (:func:`poregas.network._kernels.face_areas`, the
    operation order of the NumPy formula, so the same bits), about 0.1 µs a face.
    """
    points = _simplices(points, 3, "face area")
    return _kernels.face_areas(points, _radii(radii, points, "face area"))


def pore_area(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """2D pore area of each Delaunay triangle: triangle minus the three disk sectors (not clipped).

    ``A = A_tri - sum_i theta_i r_i^2 / 2`` with ``theta_i`` the triangle's
    angle at disk i. The angles around every disk of a space-filling
    triangulation sum to ``2 pi``, so the areas of all triangles sum to
    ``A_box - sum(pi r^2)`` to round-off (an overlap lens subtracted twice).

    Parameters
    ----------
    points : ndarray (n, 3, 2)
        Disk centres at the triangle's vertices.
    radii : ndarray (n, 3)

    Returns
    -------
    ndarray (n,)
        Pore areas; negative where a large disk's sector pokes past the opposite edge.
    """
    return _triangle_minus_sectors(points, radii)


def tetra_volume(points: np.ndarray) -> np.ndarray:
    """Unsigned volume of tetrahedra ``points`` (n, 4, 3): one parallel numba pass, ``|a . (b x c)| / 6``."""
    return _kernels.tetra_volumes(_simplices(points, 4, "tetra_volume"))


def solid_angles(points: np.ndarray) -> np.ndarray:
    """Solid angle subtended by the cell at each of its four vertices, shape (n, 4).

    Van Oosterom and Strackee (1983): with a, b, c the edge vectors from the vertex,
    ``tan(Omega/2) = |a.(b x c)| / (abc + (a.b)c + (a.c)b + (b.c)a)``.
    The solid angles around any vertex of a space-filling tessellation sum to 4 pi.
    """
    n = points.shape[0]
    out = np.empty((n, 4))
    for k in range(4):
        others = [j for j in range(4) if j != k]
        a = points[:, others[0]] - points[:, k]
        b = points[:, others[1]] - points[:, k]
        c = points[:, others[2]] - points[:, k]
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        num = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)))
        den = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", a, c) * lb
            + np.einsum("ij,ij->i", b, c) * la
        )
        out[:, k] = 2.0 * np.arctan2(num, den)
    return out


def pore_volume(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Pore volume of each cell: tetrahedron minus the four spherical sectors of its grains.

    ``V = V_tet - sum_i Omega_i r_i^3 / 3`` with ``Omega_i`` the solid angle at vertex i.
    Because the solid angles around every grain of a space-filling tessellation sum
    to 4 pi, the volumes of all cells sum to ``V_box - sum(4/3 pi r^3)`` to
    round-off: the lens of an overlapping pair is subtracted twice
    (``Packing.porosity`` counts it once; within the 5 % overlap tolerance of
    the readers a lens is below 0.2 % of the smaller grain's volume). A sector
    of a large grain can exceed its cell (its cap pokes through the opposite
    face), which makes that cell's volume negative while the total stays exact.
    """
    return cell_volumes(points, radii)[1]


def cell_volumes(points: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tetrahedron volume and pore volume (:func:`pore_volume`) of each cell, points (n, 4, 3), radii (n, 4).

    One parallel numba pass (:func:`poregas.network._kernels.cell_volumes`) in
    the operation order of the NumPy formulas (``tetra_volume`` and
    ``tetra_volume - (solid_angles * radii**3).sum(axis=1) / 3``), so the same
    bits; about 0.2 µs of CPU a cell, no temporaries.
    """
    points = _simplices(points, 4, "cell_volumes")
    return _kernels.cell_volumes(points, _radii(radii, points, "cell_volumes"))


def face_open_area(points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Open (pore-space) area of each face: triangle minus the three grain sectors, >= 0.

    ``A = A_tri - sum_i theta_i r_i^2 / 2`` with ``theta_i`` the triangle's angle at
    vertex i. Exact when no two grain circles overlap and none reaches past the
    opposite edge (touching grains are fine: their sectors meet at a point).
    Overlapping sectors are subtracted twice and a sector poking past the opposite
    edge subtracts area outside the face, so there the value is an underestimate;
    it is clipped at 0.
    """
    return np.maximum(_triangle_minus_sectors(points, radii), 0.0)
