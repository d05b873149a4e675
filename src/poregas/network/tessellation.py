"""Delaunay and regular (power) tessellations of grain centres, periodic and finite, in 2D and 3D.

The cells are d-simplices: tetrahedra of sphere centres in 3D, triangles of
disk centres in 2D. Every function here works in either dimension; arrays
that hold ``d + 1`` vertices or ``d`` coordinates take d from the input.

Periodic (d-torus) construction
-------------------------------
Qhull triangulates the centres together with their periodic images in a shell of
width ``margin`` around the box. Every periodic cell has translates in that set;
the one kept is the translate whose *canonical vertex* - the vertex with the
smallest ``(grain, image)`` code, an order that translation does not change -
lies in the primary image. The kept cells are then proven correct, not assumed:

1. every kept cell's circumsphere (for the regular tessellation, its orthosphere
   enlarged by the largest radius) lies inside the shell, so no point outside
   the triangulated set can violate it: the cell is a cell of the infinite
   periodic tessellation;
2. the kept volumes sum to the box volume: no cell is missing.

If either check fails the shell is widened and the triangulation repeated.
Each cell is finally re-expressed in the image where its centroid lies in the
box ("pore frame"); vertex image shifts are integers relative to that frame.

Slabs
-----
The box can be cut along x into k slabs (``periodic_cells(slabs=k)``). Each
slab is triangulated on its own, with the copies within the shell width of
it, in concurrent threads (Qhull releases the GIL: a Python loop beside it
keeps its core), and keeps the cells whose canonical vertex it owns; check 1
is made against the slab's own shell, check 2 on the union. So the stitched
result is the same set of cells as one triangulation of the whole box
(Delaunay and regular tessellations of points in general position are
unique), listed slab by slab, the same for any thread count. By default
packs of at least :data:`SLAB_GRAINS` grains are cut into 2 slabs (each
slab's shell adds about 4 % of points at 10^6 grains, and both cores
triangulate), smaller ones are one piece, so their cells keep Qhull's order
of the whole box. Measured side by side (421,875 grains, the two runs at
once on the shared 2-core machine, load 15-17, 2 threads): one piece 64.1 s
CPU, 1,003 s wall, 2.05 GB peak; 2 slabs 68.5 s CPU, 596 s wall, 2.48 GB; the
same 2,597,319 cells. A Delaunay library with periodic or parallel triangulation
was measured instead and not taken (``benchmarks/bench_network.py``).

Regular tessellation
--------------------
The weighted Delaunay (regular) triangulation with weights ``r^2`` is the lower
convex hull of the centres lifted to d + 1 dimensions with height ``|x|^2 - r^2``; it is dual
to the power (Laguerre) diagram, whose cell walls are the radical planes of
neighbouring grains, so a face never cuts through a large grain the way a plain
Delaunay face can. With equal radii it is the plain Delaunay triangulation.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy.spatial import ConvexHull, Delaunay, QhullError

from ..packing.box import Box
from ..packing.packing import degenerate_message
from . import _kernels
from .geometry import simplex_volume
from .threadpool import map_threads

#: Periodic packs of at least this many grains are triangulated in 2 slabs by default (one piece below).
SLAB_GRAINS = 1 << 18

#: Local vertex indices of the face opposite vertex j of a tetrahedron (scipy's neighbour convention).
FACE_VERTICES = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]], dtype=np.int64)
#: Local vertex indices of the edge opposite vertex j of a triangle (the 2D faces).
FACE_VERTICES_2D = np.array([[1, 2], [0, 2], [0, 1]], dtype=np.int64)
#: Local vertex pairs of the six edges of a tetrahedron.
EDGE_VERTICES = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]], dtype=np.int64)


def face_vertices(dim: int) -> np.ndarray:
    """Local vertex indices (d + 1, d) of the face opposite each vertex of a d-simplex (d = 2 or 3)."""
    if dim not in (2, 3):
        raise ValueError(f"tessellations are 2D or 3D, got dim {dim}")
    return FACE_VERTICES if dim == 3 else FACE_VERTICES_2D


class TessellationError(ValueError):
    """The input cannot be tessellated consistently (degenerate or too few grains)."""


@dataclass
class Cells:
    """Simplicial cells of a tessellation (tetrahedra in 3D, triangles in 2D; d the dimension).

    Attributes
    ----------
    grains : ndarray of int (T, d + 1)
        Grain index of each vertex.
    shifts : ndarray of int (T, d + 1, d)
        Periodic image of each vertex in the cell's own frame (zeros when finite).
    positions : ndarray (T, d + 1, d)
        Vertex positions ``centers[grains] + shifts * L``.
    neighbors : ndarray of int (T, d + 1)
        Finite only: the kept cell across face j, -1 if none (boundary). Empty for periodic.
    exterior : ndarray (T, d + 1, d)
        Finite only: a point just beyond each boundary face (the neighbouring
        cell's centroid, or a point past a hull face). NaN for interior faces.
    margin : float
        Periodic only: width of the image shell that proved sufficient.
    n_hidden : int
        Grains that are no vertex of any cell (possible only in the regular
        tessellation of strongly overlapping grains).
    """

    grains: np.ndarray
    shifts: np.ndarray
    positions: np.ndarray
    neighbors: np.ndarray
    exterior: np.ndarray
    margin: float = 0.0
    n_hidden: int = 0


def _triangulate(
    points: np.ndarray, radii: np.ndarray, regular: bool, neighbors: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Simplices (T, d + 1) and neighbours (T, d + 1; -1 = none; None unless ``neighbors``) of a point set (N, d)."""
    centred = points - points.mean(axis=0)
    try:
        if not regular:
            tri = Delaunay(centred)
            del centred
            simplices = tri.simplices.astype(np.int64)
            nbr = tri.neighbors.astype(np.int64) if neighbors else None
            del tri  # release Qhull's arrays before the caller allocates per-cell data
            return simplices, nbr
        lifted = np.column_stack([centred, np.einsum("ij,ij->i", centred, centred) - radii**2])
        hull = ConvexHull(lifted)
    except QhullError as exc:
        raise TessellationError(degenerate_message(exc)) from None
    del lifted, centred
    lower = hull.equations[:, points.shape[1]] < -1e-12
    simplices = hull.simplices[lower].astype(np.int64)
    if not neighbors:
        return simplices, None
    index = np.full(lower.size, -1, dtype=np.int64)
    index[lower] = np.arange(int(lower.sum()))
    # ConvexHull orders facet vertices arbitrarily; the neighbour opposite vertex k
    # stays attached to k, so the pair (simplices, neighbours) is still consistent.
    return simplices, index[hull.neighbors[lower]]


def _sphere_centres(pos: np.ndarray, radii: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres (orthocentres if ``radii``) and squared radii of d-simplices (T, d + 1, d); NaN if flat.

    3D: one parallel numba pass (:func:`poregas.network._kernels.sphere_centres`,
    Cramer's rule, about 0.1 µs a cell); 2D: NumPy's batched solve.
    """
    if pos.shape[-1] == 3:
        w = np.zeros(pos.shape[:2]) if radii is None else np.ascontiguousarray(radii, dtype=np.float64)
        return _kernels.sphere_centres(np.ascontiguousarray(pos, dtype=np.float64), w, radii is not None)
    a = pos[:, 1:] - pos[:, :1]  # (T, d, d)
    rhs = np.einsum("tij,tij->ti", a, a)
    if radii is not None:
        rhs = rhs - (radii[:, 1:] ** 2 - radii[:, :1] ** 2)
    # singular (flat) cells give no finite centre: mark them as failing the check
    det = np.linalg.det(a)
    ok = np.abs(det) > 1e-300
    x = np.full((pos.shape[0], pos.shape[2]), np.nan)
    if ok.any():
        x[ok] = np.linalg.solve(2.0 * a[ok], rhs[ok][..., None])[..., 0]
    centre = pos[:, 0] + x
    r2 = np.einsum("ti,ti->t", x, x)
    if radii is not None:
        r2 = r2 - radii[:, 0] ** 2
    return centre, r2


def _codes(grains: np.ndarray, shifts: np.ndarray, k: int) -> np.ndarray:
    """Integer code of (grain, image) pairs, lexicographic in (grain, s_1, ..., s_d); |s| <= k.

    ``shifts`` has the d image components on its last axis (d = 2 or 3).
    """
    base = 2 * k + 1
    code = grains.astype(np.int64)
    for j in range(shifts.shape[-1]):
        code = code * base + (shifts[..., j] + k)
    return code


@dataclass
class _Slab:
    """The kept cells of one slab's triangulation and their proof (see :func:`_slab_cells`)."""

    grains: np.ndarray
    shifts: np.ndarray
    positions: np.ndarray
    volumes: np.ndarray
    proven: bool
    shortfall: float


def _slab_cells(
    centers: np.ndarray, radii: np.ndarray, box: Box, slab: tuple[np.ndarray, np.ndarray, float, float], *,
    width: float, regular: bool,
) -> _Slab:
    """Periodic cells owned by a slab: Qhull on its copies within ``width`` of it, then the proof.

    ``slab = (lower, upper, x_from, x_to)``: the slab ``[lower, upper)`` and the
    grains it owns, those with ``x_from <= x < x_to`` (infinite at the box ends).
    A cell is owned by the slab owning its canonical vertex (smallest
    ``(grain, image)`` code), taken in the primary image, so every periodic cell has one
    owner. Each owned cell is proven a cell of the infinite periodic
    tessellation when its circumsphere (orthosphere enlarged by the largest
    radius for the regular tessellation) lies inside the triangulated region
    ``[lower - width, upper + width)``. Costs one Qhull run on the slab's points
    (numpy otherwise); safe to run in a thread (Qhull releases the GIL).
    """
    lower, upper, x_from, x_to = slab
    pts, grain, shift = box.images(centers, width, lower=lower, upper=upper)
    simp, _ = _triangulate(pts, radii[grain], regular, neighbors=False)
    k = int(np.abs(shift).max())
    # codes per point, gathered per cell (same values as coding each cell's vertices)
    cmin = np.argmin(_codes(grain, shift, k)[simp], axis=1)
    x0 = centers[grain, 0]
    owned = np.all(shift == 0, axis=1) & (x0 >= x_from) & (x0 < x_to)
    del x0
    keep = owned[simp[np.arange(len(simp)), cmin]]
    del cmin
    simp = simp[keep]
    g, s = grain[simp], shift[simp]
    pos = pts[simp]
    del pts, grain, shift, simp
    vol = simplex_volume(pos)
    centre, r2 = _sphere_centres(pos, radii[g] if regular else None)
    reach = np.sqrt(np.maximum(r2 + (float(radii.max()) ** 2 if regular else 0.0), 0.0))
    room = np.minimum(centre - (lower - width), upper + width - centre).min(axis=1)
    proven = bool(np.all(np.isfinite(centre)) and np.all(reach < room))
    short = np.where(np.isfinite(reach - room), reach - room, 0.0)
    return _Slab(g, s, pos, vol, proven, float(short.max(initial=0.0)))


def periodic_cells(
    centers: np.ndarray,
    radii: np.ndarray,
    lengths: np.ndarray,
    *,
    regular: bool = False,
    margin: float | None = None,
    max_tries: int = 8,
    slabs: int | None = None,
) -> Cells:
    """Cells of the periodic (d-torus) Delaunay or regular tessellation, each exactly once.

    Parameters
    ----------
    centers : ndarray (N, d)
        Centres wrapped into ``[0, L)``; d = 3 (spheres: tetrahedra) or 2 (disks: triangles).
    radii : ndarray (N,)
    lengths : ndarray (d,)
        Box lengths L.
    regular : bool
        Regular (weighted, power) tessellation instead of plain Delaunay.
    margin : float, optional
        Initial width of the image shell; default ``2 sqrt(a^2 + r_max^2)`` with
        ``a`` the mean centre spacing. Widened automatically until the result is proven.
    max_tries : int
        Widenings before giving up.
    slabs : int, optional
        Slabs along x triangulated separately, in concurrent threads, and
        stitched. Default: 2 for at least :data:`SLAB_GRAINS` grains, else 1
        (one Qhull run); never the thread count, so the cells do not depend
        on it. Every slab count gives the same set of cells (each proven,
        their volumes summing to the box); the count changes only their
        order, and the vertex order within a cell.

    Returns
    -------
    Cells
        ``neighbors`` and ``exterior`` are empty; faces are matched by
        :func:`poregas.network.topology.match_faces`. Cells come slab by slab
        (in x order), in Qhull's order within a slab.

    Notes
    -----
    Memory is dominated by Qhull and the extended point set: about
    ``(1 + 6 margin / L) N`` points, a few kB each while Qhull runs; Qhull's
    object is released before the per-cell arrays are built. With slabs, up
    to numba's thread count of slabs are triangulated at once, each on its
    slab plus a shell of the same width (``2 margin / slab thickness`` more
    points per slab).
    """
    n, dim = centers.shape
    if n < dim + 1:
        raise TessellationError(f"a periodic tessellation needs at least {dim + 1} grains, got {n}")
    if slabs is None:
        slabs = 2 if n >= SLAB_GRAINS else 1
    if isinstance(slabs, bool) or not isinstance(slabs, (int, np.integer)) or slabs < 1:
        raise ValueError(f"periodic_cells: slabs must be an integer >= 1, got {slabs!r}")
    spacing = (np.prod(lengths) / n) ** (1.0 / dim)
    # a kept cell's vertex is in the box and its circumsphere (radius ~ spacing in dense
    # packs, up to ~ the largest radius next to big grains) must fit in the shell
    width = 2.0 * np.hypot(spacing, float(radii.max())) if margin is None else float(margin)
    box_volume = float(np.prod(lengths))
    max_points = max(20 * n, 20_000)
    box = Box(lengths, periodic=True)
    n_slabs = int(slabs)
    edges = lengths[0] * np.arange(n_slabs + 1) / n_slabs
    edges[-1] = lengths[0]
    bounds = []
    for i in range(n_slabs):
        lo, hi = np.zeros(dim), np.array(lengths, dtype=float)
        lo[0], hi[0] = edges[i], edges[i + 1]
        bounds.append((lo, hi, edges[i] if i else -np.inf, edges[i + 1] if i + 1 < n_slabs else np.inf))
    for _ in range(max_tries):
        parts = map_threads(partial(_slab_cells, centers, radii, box, width=width, regular=regular), bounds)
        g = np.concatenate([p.grains for p in parts]) if n_slabs > 1 else parts[0].grains
        s = np.concatenate([p.shifts for p in parts]) if n_slabs > 1 else parts[0].shifts
        pos = np.concatenate([p.positions for p in parts]) if n_slabs > 1 else parts[0].positions
        vol = np.concatenate([p.volumes for p in parts]) if n_slabs > 1 else parts[0].volumes
        proven = all(p.proven for p in parts)
        short = max(p.shortfall for p in parts)
        del parts
        if np.any(vol <= 1e-12 * vol.mean()):
            raise TessellationError(
                "flat (zero-volume) cells: the centres are degenerate (co-spherical or "
                "co-planar, e.g. an exact lattice); add a tiny random jitter"
            )
        complete = abs(vol.sum() - box_volume) <= 1e-9 * box_volume
        if proven and complete:
            break
        width = max(1.6 * width, width + 1.1 * short)
        if n * np.prod((lengths + 2 * width) / lengths) > max_points:
            break
    else:
        proven = complete = False
    if not (proven and complete):
        raise TessellationError(
            "periodic tessellation could not be proven: the image shell needed is too wide "
            f"(box {lengths.tolist()}, {n} grains, shell {width:.3g}); the box may be too "
            "small for its grains or the centres degenerate (exact lattice: add a tiny jitter)"
        )
    del vol
    # re-express each cell in the image where its centroid lies in the box
    centroid = pos.mean(axis=1)
    w = np.floor(centroid / lengths).astype(np.int64)
    s = s - w[:, None, :]
    pos = pos - (w * lengths)[:, None, :]
    used = np.zeros(n, dtype=bool)
    used[g.ravel()] = True
    return Cells(
        grains=g,
        shifts=s,
        positions=pos,
        neighbors=np.zeros((0, dim + 1), dtype=np.int64),
        exterior=np.zeros((0, dim + 1, dim)),
        margin=width,
        n_hidden=int(n - used.sum()),
    )


def finite_cells(
    points: np.ndarray,
    radii: np.ndarray,
    grain: np.ndarray,
    shift: np.ndarray,
    bounds: np.ndarray,
    *,
    regular: bool = False,
) -> Cells:
    """Cells of a finite point set whose centroids lie inside ``bounds``.

    Parameters
    ----------
    points : ndarray (M, d)
        Centres (for a periodic pack, the centres and their images); d = 2 or 3.
    radii : ndarray (M,)
    grain : ndarray of int (M,)
        Grain index of each point (identity for a finite pack).
    shift : ndarray of int (M, d)
        Periodic image of each point (zeros for a finite pack); ``(grain, shift)``
        identifies a point.
    bounds : ndarray (d, 2)
        ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]`` (no z row in 2D).
    regular : bool
        Regular tessellation instead of plain Delaunay.

    Returns
    -------
    Cells
        With ``neighbors`` (kept-cell indices, -1 at the boundary) and
        ``exterior`` points for boundary faces.
    """
    dim = points.shape[1]
    if len(points) < dim + 1:
        raise TessellationError(f"a tessellation needs at least {dim + 1} grains, got {len(points)}")
    simp, nbr = _triangulate(points, radii, regular)
    pos = points[simp]
    centroid = pos.mean(axis=1)
    lo, hi = bounds[:, 0], bounds[:, 1]
    keep = np.all((centroid >= lo) & (centroid <= hi), axis=1)
    if not keep.any():
        raise TessellationError(f"no Delaunay cell has its centroid inside the sub-box {bounds.ravel().tolist()}")
    new = np.full(len(simp), -1, dtype=np.int64)
    new[keep] = np.arange(int(keep.sum()))
    nb_all = nbr[keep]
    kept_nb = np.where(nb_all >= 0, new[np.maximum(nb_all, 0)], -1)
    # a point beyond each boundary face: the outside neighbour's centroid, or past the hull face
    pos_k = pos[keep]
    ext = np.full(pos_k.shape, np.nan)
    boundary = kept_nb < 0
    has_out = boundary & (nb_all >= 0)
    ext[has_out] = centroid[nb_all[has_out]]
    hull_face = boundary & (nb_all < 0)
    if hull_face.any():
        t, j = np.nonzero(hull_face)
        face = pos_k[t[:, None], face_vertices(dim)[j]]  # (m, d, d)
        fc = face.mean(axis=1)
        if dim == 3:
            normal = np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0])
        else:  # the edge direction turned by 90 degrees
            edge = face[:, 1] - face[:, 0]
            normal = np.column_stack([-edge[:, 1], edge[:, 0]])
        away = fc - pos_k[t, j]
        normal *= np.sign(np.einsum("ij,ij->i", normal, away))[:, None]
        normal /= np.linalg.norm(normal, axis=1)[:, None]
        ext[t, j] = fc + normal * (hi - lo).max()
    g = grain[simp[keep]]
    used = np.zeros(len(points), dtype=bool)
    used[simp.ravel()] = True
    inside = np.all((points >= lo) & (points <= hi), axis=1)
    return Cells(
        grains=g,
        shifts=shift[simp[keep]],
        positions=pos_k,
        neighbors=kept_nb,
        exterior=ext,
        n_hidden=int(np.count_nonzero(inside & ~used)),
    )
