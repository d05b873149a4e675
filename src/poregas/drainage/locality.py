"""Pore renumbering along a Morton (Z-order) curve, for the cache locality of drainage's serial passes.

The union-find and invasion passes of :mod:`poregas.drainage._kernels` visit
pores in invasion order and follow throats to their neighbours; with the
pores numbered in the tessellation's order, neighbours lie far apart in
memory and most visits miss the cache at 10^6 grains. Numbering the pores
along a Morton curve of their centres puts neighbours a few entries apart.
The drainage result does not depend on the pore numbering (the invasion queue is
keyed by throat, the union-find answers are set properties), so ``drain`` runs its
passes on the renumbered graph and maps the per-pore answers back: the same
result, bit for bit.
"""

from __future__ import annotations

import numpy as np

#: Bits of each coordinate in the Morton code, by dimension (3 x 21 and 2 x 16 bits of a uint64).
MORTON_BITS = {2: 16, 3: 21}

# magic-number bit spreading: the bits of a coordinate moved d - 1 places apart
_SPREAD = {
    3: (
        (32, 0x1F00000000FFFF),
        (16, 0x1F0000FF0000FF),
        (8, 0x100F00F00F00F00F),
        (4, 0x10C30C30C30C30C3),
        (2, 0x1249249249249249),
    ),
    2: ((8, 0x00FF00FF), (4, 0x0F0F0F0F), (2, 0x33333333), (1, 0x55555555)),
}


def morton_order(points: np.ndarray) -> np.ndarray:
    """Permutation of ``points`` (n, d), d = 2 or 3, along a Morton curve: ``points[order]`` are in Z-order.

    Each coordinate is scaled to ``MORTON_BITS[d]``-bit integers over the
    points' bounding box and the bits interleaved (x lowest) by magic-number
    spreading; ties (points in one cell of the grid) keep their index order.
    Costs about 5 d vectorised passes over n uint64 values and one stable sort
    (about 1 s for 6 x 10^6 points).

    >>> morton_order(np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])).tolist()
    [1, 2, 3, 0]
    """
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in MORTON_BITS:
        raise ValueError(
            f"morton_order: points must have shape (n, 2) or (n, 3), got {points.shape}"
        )
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    if not np.all(np.isfinite(points)):
        raise ValueError("morton_order: points must be finite")
    dim = points.shape[1]
    lo, hi = points.min(axis=0), points.max(axis=0)
    scale = ((1 << MORTON_BITS[dim]) - 1) / np.where(hi > lo, hi - lo, 1.0)
    code = np.zeros(len(points), dtype=np.uint64)
    for a in range(dim):
        q = ((points[:, a] - lo[a]) * scale[a]).astype(np.uint64)
        for shift, mask in _SPREAD[dim]:
            q = (q | (q << np.uint64(shift))) & np.uint64(mask)
        code |= q << np.uint64(a)
    return np.argsort(code, kind="stable")
