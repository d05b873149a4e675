"""The neighbour list shared by the packing generator and the DEM: cell list + Verlet skin.

Contract
--------
``NeighbourList(box, skin)`` lists, at each :meth:`~NeighbourList.build`, every
pair of grains whose centres are closer than ``r_i + r_j + skin`` (minimum image
along periodic axes, plain separation along wall axes), each pair once:
``i`` ascending, ``j`` in cell-scan order, each pair found from its larger grain
(ties: the smaller index). The pairs are indices only; force kernels apply the
minimum image themselves (:func:`poregas.packing._kernels.minimum_image`). The
list stays valid while no grain has moved more than ``skin / 2`` since the build
(two grains then approach by at most ``skin``); :meth:`~NeighbourList.needs_rebuild`
says when one has (minimum-image displacement, so a grain wrapped across a
periodic face has not "moved" by a box length).

* 2D and 3D, periodic or wall per axis (:class:`~poregas.packing.box.Box`).
  On a wall axis cells clamp at the walls and nothing wraps; a grain whose
  centre lies outside ``[origin, origin + L]`` along a wall axis, or has a
  non-finite coordinate, is refused with a ``ValueError`` naming the grain, the
  axis and its coordinate (a numba caller gets ``-1 - i`` from
  :func:`~poregas.packing._kernels.build_pairs` instead).
* Periodic axes need ``r_1 + r_2 + skin < L / 2`` (``r_1, r_2`` the two largest
  radii), so that a pair has one image within reach; refused otherwise.
* The build is serial (measured faster here than a threaded two-pass build, see
  :mod:`poregas.packing._kernels`): the same pairs in the same order for any
  number of threads.
* Cost: O(n) time and memory for dense packs (cells of edge ``2 mean(r) + skin``,
  enlarged in dilute systems to at most 8 cells per grain; each grain scans the
  cells within ``2 r_i + skin``, so a wide size distribution costs
  O(sum r_i^d)); measured 2.3-2.5 us per grain per build for 100,000 random
  grains at fraction 0.64 on this loaded machine.

Numba callers (the FIRE loop of :mod:`~poregas.packing.generate`, the DEM step)
call the kernels directly: ``_kernels.build_pairs(x, r, skin, *box.kernel_form(),
pi, pj)`` and ``_kernels.needs_rebuild(x, x_ref, skin, lengths, periodic)``.
"""

from __future__ import annotations

import numpy as np

from . import _kernels as K
from .box import Box

__all__ = ["NeighbourList", "cell_order"]

_PAIRS_PER_GRAIN = {2: 6, 3: 12}  # first guess of the pair-array size of a dense pack


def cell_order(x: np.ndarray, origin: np.ndarray, lengths: np.ndarray, edge: float) -> np.ndarray:
    """Permutation sorting grains by cell of a grid of cells at least ``edge`` wide (row-major), stable.

    Grains in this order sit close in memory to their neighbours, so a build over them reads
    memory in order (10^6 grains: 0.8 s against 6.6 s in random order). Positions below
    ``origin`` or past ``origin + lengths`` count in the first or last cell. O(n log n).
    """
    nc = np.maximum(1, np.floor(lengths / edge)).astype(np.int64)
    c = np.clip(((x - origin) / lengths * nc).astype(np.int64), 0, nc - 1)
    return np.argsort(np.ravel_multi_index(tuple(c.T), tuple(nc)), kind="stable")


class NeighbourList:
    """Verlet neighbour list of grains in a box: cell list, skin, rebuild rule.

    Parameters
    ----------
    box : Box
        The cell: lengths, origin and per-axis periodic flags (2D or 3D).
    skin : float
        Verlet skin (>= 0, same length unit as the box); pairs closer than
        ``r_i + r_j + skin`` are listed.

    Examples
    --------
    >>> import numpy as np
    >>> from poregas.packing import Box, NeighbourList
    >>> nl = NeighbourList(Box([10.0, 10.0], periodic=[True, False]), skin=0.5)
    >>> i, j = nl.build(np.array([[0.5, 5.0], [9.6, 5.0], [5.0, 5.0]]), np.ones(3))
    >>> i.tolist(), j.tolist()
    ([0], [1])
    >>> nl.needs_rebuild(np.array([[0.5, 5.0], [9.6, 5.0], [5.0, 5.3]]))
    True
    """

    def __init__(self, box: Box, skin: float) -> None:
        if not isinstance(box, Box):
            raise TypeError(f"neighbour list: box must be a Box, got {type(box).__name__}")
        if isinstance(skin, bool) or not isinstance(skin, (int, float, np.integer, np.floating)):
            raise TypeError(f"neighbour list: skin must be a number, got {type(skin).__name__} {skin!r}")
        if not np.isfinite(skin) or skin < 0:
            raise ValueError(f"neighbour list: skin must be finite and >= 0, got {skin!r}")
        self.box = box
        self.skin = float(skin)
        self._kbox = box.kernel_form()
        self._pi = np.empty(0, np.int64)
        self._pj = np.empty(0, np.int64)
        self._m = 0
        self._x_ref: np.ndarray | None = None

    @property
    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """``(i, j)`` of the last build (int64 views, length = number of pairs)."""
        return self._pi[: self._m], self._pj[: self._m]

    def build(self, x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """List the pairs closer than ``r_i + r_j + skin`` and remember ``x`` for :meth:`needs_rebuild`.

        Parameters
        ----------
        x : ndarray, shape (n, d)
            Grain centres (periodic axes: any image; wall axes: inside the box).
        r : ndarray, shape (n,)
            Radii, finite and >= 0.

        Returns
        -------
        i, j : ndarray of int64
            The pairs (see the module's contract for their order). O(n) for dense packs.

        Raises
        ------
        ValueError
            Wrong shapes, bad radii, a box too small for the radii on a periodic
            axis, or a grain outside the box along a wall axis / not finite (named).
        """
        x, r = self._check(x, r)
        lengths, periodic, origin = self._kbox
        if self._pi.size == 0:
            cap = max(64, _PAIRS_PER_GRAIN[x.shape[1]] * x.shape[0])
            self._pi, self._pj = np.empty(cap, np.int64), np.empty(cap, np.int64)
        while True:
            m = K.build_pairs(x, r, self.skin, lengths, periodic, origin, self._pi, self._pj)
            if m < 0:
                raise ValueError(self._outside_message(x, -1 - m))
            if m <= self._pi.size:
                break
            cap = int(m * 1.25) + 64
            self._pi, self._pj = np.empty(cap, np.int64), np.empty(cap, np.int64)
        self._m = int(m)
        self._x_ref = x.copy()
        return self.pairs

    def needs_rebuild(self, x: np.ndarray) -> bool:
        """True when some grain moved more than ``skin / 2`` since the last build (or there was none).

        Displacements are minimum-image along periodic axes. Exactly ``skin / 2``
        keeps the list. O(n d).
        """
        if self._x_ref is None:
            return True
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.shape != self._x_ref.shape:
            raise ValueError(f"neighbour list: x has shape {x.shape}, the last build had {self._x_ref.shape}")
        lengths, periodic, _ = self._kbox
        return bool(K.needs_rebuild(x, self._x_ref, self.skin, lengths, periodic))

    def _check(self, x, r) -> tuple[np.ndarray, np.ndarray]:
        d = self.box.dim
        x = np.ascontiguousarray(x, dtype=np.float64)
        r = np.ascontiguousarray(r, dtype=np.float64).reshape(-1)
        if x.ndim != 2 or x.shape[1] != d:
            raise ValueError(f"neighbour list: x must have shape (n, {d}) for a {d}D box, got {x.shape}")
        if r.size != x.shape[0]:
            raise ValueError(f"neighbour list: {x.shape[0]} positions but {r.size} radii")
        if not np.all(np.isfinite(r)) or np.any(r < 0):
            k = int(np.flatnonzero(~np.isfinite(r) | (r < 0))[0])
            raise ValueError(f"neighbour list: radii must be finite and >= 0 (r[{k}] = {r[k]})")
        if r.size >= 2 and self.box.periodic.any():
            reach = float(np.sort(r)[-2:].sum()) + self.skin
            lengths = self.box.lengths[self.box.periodic]
            if reach >= 0.5 * lengths.min():
                k = int(np.flatnonzero(self.box.periodic)[np.argmin(lengths)])
                raise ValueError(
                    f"neighbour list: the two largest radii plus the skin ({reach:.6g}) must be less than half "
                    f"the periodic box length L{'xyz'[k]} = {self.box.lengths[k]:.6g}"
                )
        return x, r

    def _outside_message(self, x: np.ndarray, i: int) -> str:
        lo, hi = self.box.origin, self.box.upper
        if not np.all(np.isfinite(x[i])):
            return f"neighbour list: grain {i} has a non-finite position {x[i].tolist()}"
        k = int(np.argmax(~self.box.periodic & ((x[i] < lo) | (x[i] > hi))))  # the kernel's test
        return (
            f"neighbour list: grain {i} lies outside the box along the wall axis {'xyz'[k]}: "
            f"{'xyz'[k]} = {x[i, k]:.6g} not in [{lo[k]:.6g}, {hi[k]:.6g}]"
        )
