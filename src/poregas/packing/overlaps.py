"""Candidate overlapping pairs of a pack from the packer's cell list (:meth:`Packing.overlapping_pairs`)."""

from __future__ import annotations

import numpy as np

from . import _kernels as K
from .box import Box
from .neighbours import cell_order


def cell_list_candidates(centers: np.ndarray, radii: np.ndarray, box: Box) -> np.ndarray | None:
    """Pairs closer than ``ri + rj`` plus a round-off skin, ``i < j``, by the cell list; None where it
    does not apply (the two largest radii plus the skin reach half a periodic length).

    The cell list is :func:`poregas.packing._kernels.build_pairs` (cells of two mean radii, each pair found
    from its larger grain) over the grains in cell order (:func:`~poregas.packing.neighbours.cell_order`), at a
    skin of ``1e-12`` of the largest diameter; on wall axes the grid spans the centres (no wrap). O(N) time
    and memory for a dense pack.
    """
    r = radii
    skin = 2e-12 * float(r.max())
    per = box.periodic
    reach = float(np.sort(r)[-2:].sum()) + skin if r.size >= 2 else 0.0
    if per.any() and reach >= 0.5 * float(box.lengths[per].min()):
        return None
    lengths, periodic, origin = box.kernel_form()
    if not per.all():  # wall axes: the cell grid spans the centres (no wrap, plain separations there)
        lo = np.minimum(origin, centers.min(axis=0))
        hi = np.maximum(origin + lengths, centers.max(axis=0))
        origin = np.where(per, origin, lo)
        lengths = np.where(per, lengths, np.maximum(hi - lo, float(r.max())))
    k = cell_order(centers, origin, lengths, 2.0 * float(r.mean()) + skin)
    x, r = np.ascontiguousarray(centers[k]), r[k]
    pi = np.empty(2 * r.size + 64, np.int64)
    pj = np.empty_like(pi)
    while True:
        m = K.build_pairs(x, r, skin, lengths, periodic, origin, pi, pj)
        if m < 0:  # unreachable: centres are finite and the wall axes span them
            raise RuntimeError(f"packing: the cell list refused grain {-1 - m}")
        if m <= pi.size:
            break
        pi, pj = np.empty(int(m * 1.25) + 64, np.int64), np.empty(int(m * 1.25) + 64, np.int64)
    return np.sort(np.column_stack([k[pi[:m]], k[pj[:m]]]), axis=1)
