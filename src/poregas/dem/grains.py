"""The grains a DEM run starts from: positions, radii and box, checked (shapes, walls, overlaps)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..packing.box import Box
from ..packing.neighbours import NeighbourList
from ..packing.packing import Packing

__all__ = ["Grains", "as_grains", "pair_overlaps", "spatial_order"]

#: Largest overlap accepted in a starting assembly, as a fraction of the smaller radius (as ``read_packing``).
MAX_OVERLAP = 0.05


@dataclass(frozen=True)
class Grains:
    """Grain centres ``x (n, d)``, radii ``r (n,)`` and the box (periodic and wall axes)."""

    x: np.ndarray
    r: np.ndarray
    box: Box

    @property
    def n(self) -> int:
        """Number of grains."""
        return int(self.r.size)

    @property
    def dim(self) -> int:
        """2 (disks) or 3 (spheres)."""
        return self.box.dim


def pair_overlaps(x: np.ndarray, r: np.ndarray, box: Box, skin: float = 0.0) -> tuple[np.ndarray, ...]:
    """Pairs closer than ``r_i + r_j + skin`` and their overlaps ``r_i + r_j - |l|`` (minimum image).

    Returns ``(i, j, overlap)`` with ``i < j``, sorted by ``(i, j)``. O(n) by the shared neighbour list.
    """
    i, j = NeighbourList(box, skin).build(x, r)
    a, b = np.minimum(i, j), np.maximum(i, j)
    order = np.lexsort((b, a))
    a, b = a[order], b[order]
    sep = box.minimum_image(x[b] - x[a])
    return a, b, r[a] + r[b] - np.sqrt(np.einsum("ij,ij->i", sep, sep))


def as_grains(source, *, max_overlap: float = MAX_OVERLAP) -> Grains:
    """The grains of a :class:`~poregas.packing.Packing` or an ``(x, r, box)`` tuple, checked.

    Refuses (one-line ValueError) non-finite or misshapen input, a grain whose
    centre is outside the walls (wall axes of the box) or that overlaps a wall
    or another grain by more than ``max_overlap`` of its (the smaller) radius,
    naming the grains. Periodic axes are wrapped. O(n).
    """
    if isinstance(source, Packing):
        x, r, box = source.centers, source.radii, source.box
    elif isinstance(source, tuple) and len(source) == 3:
        x, r, box = source
        if not isinstance(box, Box):
            raise TypeError(f"DEMSimulation: the box of (x, r, box) must be a Box, got {type(box).__name__}")
        packing = Packing(np.asarray(x, float), np.asarray(r, float), box)  # the packing's own shape checks
        x, r = packing.centers, packing.radii
    else:
        raise TypeError(f"DEMSimulation: grains must be a Packing or an (x, r, box) tuple, got {type(source).__name__}")
    if isinstance(max_overlap, bool) or not isinstance(max_overlap, (int, float)) or not 0 <= max_overlap < 1:
        raise ValueError(f"DEMSimulation: max_overlap must be in [0, 1), got {max_overlap!r}")
    x = box.wrap(np.array(x, dtype=np.float64))
    r = np.array(r, dtype=np.float64)
    lo, hi = box.origin, box.upper
    for k in np.flatnonzero(~box.periodic):
        gap = np.minimum(x[:, k] - lo[k], hi[k] - x[:, k]) - r
        worst = int(np.argmin(gap / r))
        if gap[worst] < -max_overlap * r[worst]:
            raise ValueError(
                f"DEMSimulation: grain {worst} overlaps the {'xyz'[k]} wall by {-gap[worst] / r[worst]:.3g} of its "
                f"radius (allowed: max_overlap = {max_overlap:g})")
    a, b, ov = pair_overlaps(x, r, box)
    if ov.size:
        rel = ov / np.minimum(r[a], r[b])
        worst = int(np.argmax(rel))
        if rel[worst] > max_overlap:
            raise ValueError(
                f"DEMSimulation: grains {a[worst]} and {b[worst]} overlap by {rel[worst]:.3g} of the smaller radius "
                f"(allowed: max_overlap = {max_overlap:g}; relax the assembly or pass a larger max_overlap)")
    return Grains(np.ascontiguousarray(x), np.ascontiguousarray(r), box)


def spatial_order(x: np.ndarray, r: np.ndarray, box: Box) -> np.ndarray:
    """A numbering of the grains cell by cell (cells of 4 mean radii, x slowest): ``perm`` with ``x[perm]``.

    Neighbours then lie close in memory. The DEM keeps the caller's numbering,
    so renumber before building a simulation: ``x[perm], r[perm]``. Measured on
    one thread (CPU time) for 100,000 dense spheres: 1.9 M particle-steps/s
    against 0.55 M in ``generate_packing``'s order (random in space). O(n log n).
    """
    rel = np.asarray(x, dtype=float) - box.origin
    cell = np.floor(rel / (4.0 * float(np.mean(r)))).astype(np.int64)
    return np.lexsort(cell.T[::-1])
