"""Water cut off from its sources, found level by level from what the water lost (a spanning forest kept up).

The water connected to the sources (the outlet, or the open faces) is held as a spanning forest rooted
at the source cells, built breadth first once, each cell with the list of its children. When water is
lost (cells turn gas), only the cells that hung below a lost cell -- the orphans -- can have been cut
off: an orphan with a neighbour still in the forest joins it, the orphans it reaches join through it,
and the orphans left have no path to a source. A level costs a visit of the cells it may have changed
and of the orphans, not a flood of all the water.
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
    Memory: about 10 bytes a grid cell and 16 bytes a ``water`` cell (int32 indices below 2^31 cells).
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
        self.first_child = np.empty(n, index)
        self.next_sibling = np.empty(n, index)
        self._lost, self._orphans, self._queue, self._cut = (np.empty(m, index) for _ in range(4))
        self.built = False

    def cut(self, phi: np.ndarray, changed: np.ndarray | None = None) -> np.ndarray:
        """Linear indices of the water cells (``water & (phi >= 0)``) with no path to a source cell; they leave.

        The first call grows the forest from the sources (one flood of the water); later calls drop the
        lost cells among ``changed`` and re-root their orphans (see the module notes). ``changed``: the
        linear indices of every cell whose ``phi`` may have fallen below 0 since the last call (a superset
        does no harm; None: every cell). The same cells as labelling the water and keeping the components
        that touch a source cell, in an order of their own.

        Raises
        ------
        ValueError
            If ``phi`` is not of the grid's size.
        """
        flat = np.ascontiguousarray(phi, dtype=float).ravel()
        if flat.size != self.state.size:
            raise ValueError(f"water forest: phi has {flat.size} cells but the grid has {self.state.size}")
        if not self.built:
            n_cut = build_forest(flat, self.water, self.source, self.shape, self.periodic, self.full, self.edge,
                                 self.state, self.first_child, self.next_sibling, self._queue, self._cut)
            self.built = True
        else:
            changed = np.arange(flat.size) if changed is None else np.asarray(changed, np.int64)
            n_cut = cut_forest(flat, changed, self.shape, self.periodic, self.full, self.edge, self.state,
                               self.first_child, self.next_sibling, self._lost, self._orphans, self._queue,
                               self._cut)
        return self._cut[:n_cut].astype(np.int64)
