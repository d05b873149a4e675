"""The former all-NumPy periodic_faces and cell_edges, kept as the reference the numba path must match exactly."""

from __future__ import annotations

import numpy as np

from poregas.network.tessellation import EDGE_VERTICES, FACE_VERTICES, Cells, TessellationError
from poregas.network.topology import Edges, Faces, _canonical, _small


def reference_periodic_faces(cells: Cells) -> Faces:
    """Match the four faces of every periodic cell with the cell on the other side."""
    T = len(cells.grains)
    fg = cells.grains[:, FACE_VERTICES]  # (T, 4, 3)
    fs = _small(cells.shifts)[:, FACE_VERTICES]  # (T, 4, 3, 3)
    key, _, sc = _canonical(fg, fs)
    key = key.reshape(-1, 3)
    order = np.lexsort(key.T[::-1])
    sk = key[order]
    first, second = sk[0::2], sk[1::2]
    paired = len(sk) % 2 == 0 and np.array_equal(first, second)
    if paired and len(first) > 1:
        paired = not np.any(np.all(second[:-1] == first[1:], axis=1))
    if not paired:
        raise TessellationError(
            "periodic faces do not pair up (each face must border exactly two cells): the "
            "centres are degenerate (co-spherical, e.g. an exact lattice); add a tiny random jitter"
        )
    ia, ib = order[0::2], order[1::2]
    pa, ja = ia // 4, ia % 4
    pb, jb = ib // 4, ib % 4
    sc = sc.reshape(T, 4, 3)
    nt = len(ia)
    pore_throats = np.empty((T, 4), dtype=np.int64)
    pore_throats[pa, ja] = np.arange(nt)
    pore_throats[pb, jb] = np.arange(nt)
    return Faces(
        conns=np.column_stack([pa, pb]).astype(np.int64),
        shift=(sc[pa, ja].astype(np.int64) - sc[pb, jb]),
        grains=fg[pa, ja],
        positions=cells.positions[pa[:, None], FACE_VERTICES[ja]],
        pore_throats=pore_throats,
        boundary=np.zeros((0, 2), dtype=np.int64),
    )



def reference_cell_edges(cells: Cells) -> Edges:
    """Unique grain edges of the tessellation with the cyclically ordered ring of cells around each.

    Works for periodic and finite cells alike (finite cells carry absolute image
    shifts of their points, periodic cells shifts in their own frame). Memory:
    a few tens of bytes per (cell, edge) occurrence, temporaries freed as soon
    as they are used.
    """
    eg = cells.grains[:, EDGE_VERTICES]  # (T, 6, 2)
    es = _small(cells.shifts)[:, EDGE_VERTICES]  # (T, 6, 2, 3)
    key, c, sc = _canonical(eg, es)
    key = key.reshape(-1, 2)
    c = c.reshape(-1).astype(np.int8)
    sc = sc.reshape(-1, 3)
    occ = np.lexsort(key.T[::-1])  # occurrences (pore * 6 + local edge) grouped by edge
    sk = key[occ]
    del key
    new = np.ones(len(sk), dtype=bool)
    new[1:] = np.any(sk[1:] != sk[:-1], axis=1)
    del sk
    edge_of = np.cumsum(new) - 1  # edge id of each sorted occurrence
    ne = int(edge_of[-1]) + 1
    firsts = np.flatnonzero(new)
    del new
    p = occ // 6
    va = EDGE_VERTICES[occ % 6, c[occ]]
    # edge axis (same in every image) from each edge's first occurrence
    pf, lf, cf = p[firsts], occ[firsts] % 6, c[occ[firsts]]
    vector = cells.positions[pf, EDGE_VERTICES[lf, 1 - cf]] - cells.positions[pf, EDGE_VERTICES[lf, cf]]
    axis = vector / np.linalg.norm(vector, axis=1)[:, None]
    helper = np.where((np.abs(axis[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(axis, e1)
    del axis, helper
    # angle of each cell's centroid about its edge (image shifts cancel in the difference)
    d = cells.positions.mean(axis=1)[p] - cells.positions[p, va]
    del va
    angle = np.arctan2(np.einsum("ij,ij->i", d, e2[edge_of]), np.einsum("ij,ij->i", d, e1[edge_of]))
    del d, e1, e2
    ring = np.lexsort((angle, edge_of))
    edge_sorted = edge_of[ring]
    del edge_of
    ptr = np.zeros(ne + 1, dtype=np.int64)
    np.add.at(ptr, edge_sorted + 1, 1)
    ptr = np.cumsum(ptr)
    # start each ring after its widest angular gap (finite networks: after a missing cell)
    ang = angle[ring]
    del angle
    nxt = np.arange(1, len(ang) + 1)
    last = ptr[1:] - 1
    nxt[last] = ptr[:-1]
    gap_after = ang[nxt] - ang
    gap_after[last] += 2.0 * np.pi
    del ang
    if cells.neighbors.size:  # finite: a missing cell between two ring members is the place to cut
        pore_sorted = p[ring]
        linked = np.any(cells.neighbors[pore_sorted] == pore_sorted[nxt][:, None], axis=1)
        gap_after[~linked] += 4.0 * np.pi
        del pore_sorted, linked
    widest = np.lexsort((-gap_after, edge_sorted))[ptr[:-1]]  # per edge: index of its widest gap
    del gap_after, nxt
    size = np.diff(ptr)
    local = np.arange(len(ring)) - ptr[:-1][edge_sorted]
    start = (widest - ptr[:-1] + 1) % size
    rank = (local - start[edge_sorted]) % size[edge_sorted]
    del local
    ring = ring[np.lexsort((rank, edge_sorted))]
    del rank
    occ_sorted = occ[ring]
    del ring
    first_sc = sc[occ_sorted[ptr[:-1]]]
    ring_shift = first_sc[edge_sorted].astype(np.int64) - sc[occ_sorted]
    f = occ[firsts]
    ga = eg.reshape(-1, 2)[f, c[f]]
    gb = eg.reshape(-1, 2)[f, 1 - c[f]]
    shift_b = es.reshape(-1, 2, 3)[f, 1 - c[f]].astype(np.int64) - sc[f]
    return Edges(
        grains=np.column_stack([ga, gb]).astype(np.int64),
        shift=shift_b,
        vector=vector,
        ring_ptr=ptr,
        ring_pores=(occ_sorted // 6).astype(np.int64),
        ring_shift=ring_shift,
    )
