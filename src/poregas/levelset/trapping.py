"""Water cut off from its sources, found level by level from what the water lost (a spanning forest kept up).

The water connected to the sources (the outlet, or the open faces) is held as a spanning forest rooted
at the source cells, built breadth first once. When water is lost (cells turn gas), only the cells
whose path to a root went through a lost cell -- the orphans -- can have been cut off: an orphan with
a neighbour still in the forest joins it, the orphans it reaches join through it, and the orphans
left have no path to a source. Water cut off can only be where the water was lost, so a level costs
a pass over the forest's parent links and a flood of its orphans, not a flood of all the water.
"""

from __future__ import annotations

import numpy as np

from ._kernels.trapping import boundary_cells, build_forest, cut_forest

__all__ = ["WaterForest"]


class WaterForest:
    """The water of a grid connected to its source cells, as the water shrinks from call to call.

    Parameters
    ----------
    water : ndarray of bool
        Cells that may hold water (pore, not trapped), on the grid (2-D or 3-D).
    source : ndarray of bool
        Cells where the water escapes (the roots), the shape of ``water``.
    periodic : sequence of bool
        Axes that wrap.
    full_connectivity : bool
        Water connects through all neighbours (True) or the face ones.

    Notes
    -----
    Water is ``water & (phi >= 0)`` for the ``phi`` of each :meth:`cut`; between calls it may only be
    lost: ``phi`` never rises from below 0 to 0 or above, and the cells :meth:`cut` returns stay out.
    Memory: about 10 bytes a grid cell and 20 bytes a ``water`` cell (int32 indices below 2^31 cells).
    """

    def __init__(self, water: np.ndarray, source: np.ndarray, *, periodic, full_connectivity: bool = True) -> None:
        water = np.asarray(water, bool)
        if np.shape(source) != water.shape:
            raise ValueError(f"water forest: source has shape {np.shape(source)} but water is {water.shape}")
        if len(periodic) != water.ndim:
            raise ValueError(f"water forest: periodic needs {water.ndim} flags, got {len(periodic)}")
        shape = water.shape + (1,) * (3 - water.ndim)
        n = water.size
        index = np.int32 if n < 2**31 - 1 else np.int64
        m = max(1, int(np.count_nonzero(water)))
        self.shape = np.array(shape, np.int64)
        self.periodic = np.array(list(periodic) + [False] * (3 - water.ndim), np.uint8)
        self.full = bool(full_connectivity)
        self.water = np.ascontiguousarray(water).ravel().view(np.uint8)
        self.source = np.flatnonzero(np.asarray(source, bool).ravel()).astype(index)
        self.edge = boundary_cells(self.shape)
        self.state = np.zeros(n, np.uint8)
        self.parent = np.empty(n, index)
        self.slot = np.empty(n, index)
        self.order = np.empty(2 * m, index)
        self.orphans = np.empty(2 * m, index)
        self._cut = np.empty(m, index)
        self.n_order = -1  # not built

    def cut(self, phi: np.ndarray) -> np.ndarray:
        """Linear indices of the water cells (``water & (phi >= 0)``) with no path to a source cell; they leave.

        The first call grows the forest from the sources (one flood of the water); later calls drop the
        lost cells and re-root their orphans (see the module notes). The same cells as labelling the water
        and keeping the components that touch a source cell, in an order of their own.

        Raises
        ------
        ValueError
            If ``phi`` is not of the grid's size.
        """
        flat = np.ascontiguousarray(phi, dtype=float).ravel()
        if flat.size != self.state.size:
            raise ValueError(f"water forest: phi has {flat.size} cells but the grid has {self.state.size}")
        if self.n_order < 0:
            self.n_order, n_cut = build_forest(flat, self.water, self.source, self.shape, self.periodic, self.full,
                                               self.edge, self.state, self.parent, self.order, self._cut)
        else:
            self.n_order, n_cut = cut_forest(flat, self.shape, self.periodic, self.full, self.edge, self.state,
                                             self.parent, self.order, self.n_order, self.slot, self.orphans,
                                             self._cut)
        return self._cut[:n_cut].astype(np.int64)
