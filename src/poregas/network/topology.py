"""Topology of a tessellation: throats (shared faces), grain edges and the pores ringing them.

Periodic faces and edges are identified under translation: each is written as
its vertices' ``(grain, image)`` codes relative to its canonical vertex (smallest
code), so two cells that share a face in any pair of images produce the same key.
A face key must occur exactly twice; anything else means the triangulation of
the translates disagreed (degenerate, e.g. co-spherical, input) and is refused.

Faces work for d-simplices of either dimension (triangles of tetrahedra in 3D,
edges of triangles in 2D). In 2D a grain edge *is* a face, so the edges and
the pores ringing them come from the faces (:func:`planar_edges`: two
triangles per edge, one at a finite boundary); in 3D :func:`cell_edges`
matches the six edges of every tetrahedron and orders the ring about each.
The key kernel takes 3-component image shifts; 2D shifts enter it with a zero
third component, which leaves every code's order (and so every key) the same.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .tessellation import EDGE_VERTICES, FACE_VERTICES_2D, Cells, TessellationError, _codes, face_vertices
from .threadpool import stable_lexsort


@dataclass
class Faces:
    """Throats: faces shared by two cells (triangles in 3D, edges in 2D).

    ``conns[:, 1]`` is seen from ``conns[:, 0]`` in image ``shift``; ``positions``
    are the face vertices in the frame of ``conns[:, 0]``. ``pore_throats[p, j]``
    is the throat across the face of pore p opposite its vertex j (-1 at a finite
    boundary). ``boundary`` lists ``(pore, j)`` of finite boundary faces.
    """

    conns: np.ndarray
    shift: np.ndarray
    grains: np.ndarray
    positions: np.ndarray
    pore_throats: np.ndarray
    boundary: np.ndarray


@dataclass
class Edges:
    """Grain pairs joined by a cell edge and the ring of cells around each edge.

    ``grains[e] = (a, b)`` with grain b in image ``shift[e]`` seen from grain a.
    The cells around edge e are ``ring_pores[ring_ptr[e]:ring_ptr[e + 1]]``, in
    cyclic order about the edge (a finite network's open ring starts after a
    missing cell, otherwise after the widest angular gap), each in
    image ``ring_shift`` relative to the first cell of that ring.
    """

    grains: np.ndarray
    shift: np.ndarray
    vector: np.ndarray
    ring_ptr: np.ndarray
    ring_pores: np.ndarray
    ring_shift: np.ndarray


def _small(shifts: np.ndarray) -> np.ndarray:
    """Image shifts as int8 (they are a few cells at most) to keep the per-face/edge copies small."""
    if shifts.size and int(np.abs(shifts).max()) > 30:
        raise TessellationError("image shifts beyond 30 boxes: the box is far too small for its grains")
    return shifts.astype(np.int8)


def _canonical(grains: np.ndarray, shifts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per simplex (last-but-one axis = its vertices): sorted relative codes, canonical vertex, its shift."""
    k = int(np.abs(shifts).max()) if shifts.size else 0
    code = _codes(grains, shifts, k)
    c = np.argmin(code, axis=-1)
    sc = np.take_along_axis(shifts, c[..., None, None], axis=-2)[..., 0, :]
    rel = shifts - sc[..., None, :]
    key = np.sort(_codes(grains, rel.astype(np.int64), 2 * k), axis=-1)
    return key, c, sc


def _stable_order(key: np.ndarray) -> np.ndarray:
    """``np.lexsort(key.T[::-1])`` (rows in ascending lexicographic order, stable), with fewer sort keys.

    Codes are >= 0, so the first two columns fold into one int64 key when their
    range allows: one key for edges, two for faces; sorted in bands of that key
    in threads (:func:`poregas.network.threadpool.stable_lexsort`, the same permutation).
    """
    if len(key) == 0:
        return np.zeros(0, dtype=np.int64)
    span = int(key.max()) + 1
    if span > 3_000_000_000:  # span**2 would overflow int64
        return stable_lexsort(key.T[::-1])
    hi = key[:, 0] * span + key[:, 1]
    return stable_lexsort(tuple(key[:, j] for j in range(key.shape[1] - 1, 1, -1)) + (hi,))


def _keys(cells: Cells, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """int8 shifts and, per (cell, sub-simplex ``local``): sorted relative codes, canonical vertex, its shift.

    2D shifts (T, 3, 2) are padded with a zero z component for the kernel; the
    canonical shifts returned have the cells' d components.
    """
    shifts = _small(cells.shifts)
    dim = shifts.shape[-1]
    k = int(np.abs(shifts).max()) if shifts.size else 0
    grains = np.ascontiguousarray(cells.grains, dtype=np.int64)
    padded = shifts if dim == 3 else np.concatenate([shifts, np.zeros(shifts.shape[:2] + (3 - dim,), np.int8)], axis=2)
    key, c, sc = _kernels.simplex_keys(grains, np.ascontiguousarray(padded), local, k)
    return shifts, key, c, (sc if dim == 3 else np.ascontiguousarray(sc[:, :dim]))


def periodic_faces(cells: Cells) -> Faces:
    """Match the d + 1 faces of every periodic cell with the cell on the other side.

    Keys are built by a numba kernel (no (T, 4, 3, 3) temporaries) and ordered as
    ``np.lexsort`` of the key rows, so the throat order is that of the plain
    NumPy formulation; the throats' arrays are gathered by a parallel kernel
    (one row per throat).
    """
    T, m = cells.grains.shape
    dim = cells.shifts.shape[-1]
    _, key, _, sc = _keys(cells, face_vertices(dim))
    order = _stable_order(key)
    if not _kernels.faces_pair_up(key, order):
        raise TessellationError(
            "periodic faces do not pair up (each face must border exactly two cells): the "
            "centres are degenerate (co-spherical, e.g. an exact lattice); add a tiny random jitter"
        )
    del key
    conns, shift, grains, positions, pore_throats = _kernels.pair_faces(
        order, face_vertices(dim), np.ascontiguousarray(cells.grains),
        np.ascontiguousarray(cells.positions, dtype=np.float64), np.ascontiguousarray(sc.reshape(T, m, dim)))
    return Faces(
        conns=conns,
        shift=shift,
        grains=grains,
        positions=positions,
        pore_throats=pore_throats,
        boundary=np.zeros((0, 2), dtype=np.int64),
    )


def finite_faces(cells: Cells) -> Faces:
    """Throats between kept cells of a finite tessellation, and its boundary faces."""
    T, m = cells.grains.shape
    dim = cells.positions.shape[-1]
    local = face_vertices(dim)
    nb = cells.neighbors
    t, j = np.nonzero((nb >= 0) & (nb > np.arange(T)[:, None]))
    u = nb[t, j]
    ju = np.argmax(nb[u] == t[:, None], axis=1)
    nt = len(t)
    pore_throats = np.full((T, m), -1, dtype=np.int64)
    pore_throats[t, j] = np.arange(nt)
    pore_throats[u, ju] = np.arange(nt)
    bt, bj = np.nonzero(nb < 0)
    return Faces(
        conns=np.column_stack([t, u]).astype(np.int64),
        shift=np.zeros((nt, dim), dtype=np.int64),
        grains=cells.grains[t[:, None], local[j]],
        positions=cells.positions[t[:, None], local[j]],
        pore_throats=pore_throats,
        boundary=np.column_stack([bt, bj]).astype(np.int64),
    )


def cell_edges(cells: Cells) -> Edges:
    """Unique grain edges of the tessellation with the cyclically ordered ring of cells around each.

    Works for periodic and finite cells alike (finite cells carry absolute image
    shifts of their points, periodic cells shifts in their own frame). Edge keys,
    ring angles and the cyclic ordering are numba kernels that reproduce the
    NumPy formulation (stable sorts, first widest gap) exactly; memory is a few
    tens of bytes per (cell, edge) occurrence. ``ring_shift`` is int8.
    """
    shifts, key, c, sc = _keys(cells, EDGE_VERTICES)
    occ = _stable_order(key)  # occurrences (pore * 6 + local edge) grouped by edge
    new = _kernels.new_rows(key, occ)
    del key
    edge_of = np.cumsum(new) - 1  # edge id of each sorted occurrence
    firsts = np.flatnonzero(new)
    del new
    n_occ = len(occ)
    ptr = np.append(firsts, n_occ).astype(np.int64)
    p = occ // 6
    va = EDGE_VERTICES.astype(np.int8)[occ % 6, c[occ]]
    # edge axis (same in every image) from each edge's first occurrence
    f = occ[firsts]
    pf, lf, cf = f // 6, f % 6, c[f]
    vector = cells.positions[pf, EDGE_VERTICES[lf, 1 - cf]] - cells.positions[pf, EDGE_VERTICES[lf, cf]]
    axis = vector / np.linalg.norm(vector, axis=1)[:, None]
    helper = np.where((np.abs(axis[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(axis, e1)
    del axis, helper
    # angle of each cell's centroid about its edge (image shifts cancel in the difference)
    positions = np.ascontiguousarray(cells.positions, dtype=np.float64)
    angle = _kernels.ring_angles(positions, p, va, edge_of, e1, e2)
    del va, e1, e2
    # finite networks: a missing cell between two ring members is the place to cut
    nbr = np.ascontiguousarray(cells.neighbors, dtype=np.int64) if cells.neighbors.size else np.zeros((0, 4), np.int64)
    ring = _kernels.order_rings(ptr, angle, p, nbr)
    del angle, p
    occ_sorted = occ[ring]
    del ring, occ
    first_sc = sc[occ_sorted[ptr[:-1]]]
    ring_shift = first_sc[edge_of] - sc[occ_sorted]
    del first_sc, edge_of
    ga = cells.grains[pf, EDGE_VERTICES[lf, cf]]
    gb = cells.grains[pf, EDGE_VERTICES[lf, 1 - cf]]
    shift_b = shifts[pf, EDGE_VERTICES[lf, 1 - cf]].astype(np.int64) - sc[f]
    return Edges(
        grains=np.column_stack([ga, gb]).astype(np.int64),
        shift=shift_b,
        vector=vector,
        ring_ptr=ptr,
        ring_pores=occ_sorted // 6,
        ring_shift=ring_shift,
    )


def planar_edges(cells: Cells, faces: Faces) -> Edges:
    """2D: the grain edges of a triangulation and the triangles on either side of each.

    In 2D every grain edge is a face: a throat (two triangles) or, in a finite
    network, a boundary edge (one kept triangle). Edge ``t < Nt`` is throat
    ``t``; the boundary edges follow in the order of ``faces.boundary``. Each
    ring lists the incidences (triangle, local edge) in triangle order, with
    image shifts relative to the first, found from the canonical vertex of
    each incidence as in :func:`cell_edges`. O(T) memory and time.
    """
    T = len(cells.grains)
    nt = len(faces.conns)
    pt = faces.pore_throats.ravel()
    inc_p, inc_j = np.divmod(np.arange(3 * T, dtype=np.int64), 3)
    edge = np.where(pt >= 0, pt, nt + np.cumsum(pt < 0) - 1)
    order = np.argsort(edge, kind="stable")
    count = np.bincount(edge, minlength=nt + len(faces.boundary))
    ptr = np.concatenate([[0], np.cumsum(count)]).astype(np.int64)
    p, j = inc_p[order], inc_j[order]
    local = FACE_VERTICES_2D[j]  # (M, 2)
    g = cells.grains[p[:, None], local]
    s = cells.shifts[p[:, None], local].astype(np.int64)  # (M, 2, 2)
    k = int(np.abs(s).max()) if s.size else 0
    c = np.argmin(_codes(g, s, k), axis=1)
    rows = np.arange(len(p))
    sc = s[rows, c]
    first = ptr[:-1]
    edge_of = np.repeat(np.arange(len(first)), count)
    ring_shift = sc[first][edge_of] - sc
    f = first
    pf, lf, cf = p[f], local[f], c[f]
    va, vb = lf[np.arange(len(f)), cf], lf[np.arange(len(f)), 1 - cf]
    vector = cells.positions[pf, vb] - cells.positions[pf, va]
    return Edges(
        grains=np.column_stack([cells.grains[pf, va], cells.grains[pf, vb]]).astype(np.int64),
        shift=(cells.shifts[pf, vb] - cells.shifts[pf, va]).astype(np.int64),
        vector=vector,
        ring_ptr=ptr,
        ring_pores=p.astype(np.int64),
        ring_shift=ring_shift.astype(np.int8),
    )
