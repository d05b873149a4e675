"""Narrow-band reinitialisation of a level set to a signed distance."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import _kernels
from .grid import as3d


def reinitialize(
    phi: np.ndarray,
    dx: float = 1.0,
    *,
    width: float | None = None,
    periodic: bool | Sequence[bool] = False,
    keep_interface: bool = False,
    refine: int = 0,
) -> np.ndarray:
    """Signed distance to the zero level set of ``phi`` in a narrow band.

    Cells next to a sign change get a closest point on the interface from
    sub-cell crossings along each axis (quadratic interpolation with a minmod
    limited second difference, exact for planes). An exact Euclidean feature
    transform (separable lower envelopes, Felzenszwalb & Huttenlocher 2012)
    gives every cell its nearest interface cell, and the cell's value is its
    distance to the tangent plane at that cell's closest point (blending into
    the distance to the point itself more than 1.4 cells off the normal; 1
    cell once refined).
    ``refine`` Jacobi sweeps over the 26 neighbours then move each cell to the
    nearest closest point among its neighbours' interface cells. The sign of
    ``phi`` is kept. Every pass runs over independent grid lines on all cores.

    Parameters
    ----------
    phi : ndarray, 2-D or 3-D
        Level set; only its sign and its values next to sign changes are used.
    dx : float
        Cell size.
    width : float, optional
        Band half-width (length units); cells farther from the interface get
        ``+-width``. Default ``6 * dx``.
    periodic : bool or sequence of bool
        Periodic axes (the interface wraps around).
    keep_interface : bool
        Keep the values of the cells next to the interface (so the zero level
        set does not move at all) and rebuild only the rest of the band.
    refine : int
        Sweeps towards the nearest closest point (each costs about 80 % of the
        ``refine=0`` time). Mean band error on the benchmark below: 0.014,
        0.009, 0.0075, 0.0066 cells for 0..3 sweeps.

    Returns
    -------
    ndarray of float64, same shape as ``phi``

    Notes
    -----
    Cost is a few sweeps of the grid, shared by the cores, whatever the band
    width; memory is about 30 bytes per cell besides the output. On the
    200^3 grain level set of ``benchmarks/bench_levelset.py`` (2 cores) it
    takes 0.5 s with a mean band error of 0.014 cells; scikit-fmm's
    ``distance`` takes 8.2 s in a 6-cell narrow band, with an error of 0.063.
    Inside :class:`~poregas.levelset.PQSSimulation` the band is rebuilt from
    the previous band instead (:func:`reinit_with_band`: cost proportional to
    the band).

    Examples
    --------
    >>> x = np.arange(8.0)
    >>> reinitialize(3.0 * (x - 3.5)).tolist()   # a steep level set becomes |distance|
    [-3.5, -2.5, -1.5, -0.5, 0.5, 1.5, 2.5, 3.5]
    """
    arr = np.asarray(phi, dtype=float)
    if arr.ndim == 1:
        return reinitialize(arr[:, None], dx, width=width, periodic=periodic, keep_interface=keep_interface,
                            refine=refine)[:, 0]
    if arr.ndim not in (2, 3):
        raise ValueError(f"reinitialize: phi must be 1-, 2- or 3-D, got {arr.ndim}-D")
    if not np.all(np.isfinite(arr)):
        raise ValueError("reinitialize: phi contains NaN or inf")
    if not np.isfinite(dx) or dx <= 0:
        raise ValueError(f"reinitialize: dx must be finite and > 0, got {dx}")
    if int(refine) != refine or refine < 0:
        raise ValueError(f"reinitialize: refine must be an integer >= 0, got {refine}")
    width = 6.0 * dx if width is None else float(width)
    if width <= 0:
        raise ValueError(f"reinitialize: width must be > 0, got {width}")
    per = np.broadcast_to(np.asarray(periodic, dtype=bool), (arr.ndim,))
    per3 = tuple(bool(p) for p in per) + (False,) * (3 - arr.ndim)
    a3 = np.ascontiguousarray(as3d(arr))
    out = np.empty_like(a3)
    _kernels.reinit_transform(a3, dx, width / dx, per3[0], per3[1], per3[2], keep_interface, out, int(refine))
    return out.reshape(arr.shape)


@dataclass
class BandScratch:
    """Scratch arrays of :func:`reinit_with_band`, kept between calls.

    ``slot`` (int32, all -1) and ``best`` (float, all +inf) have the grid's
    size; ``rows``, ``src``, ``d2`` and ``cand`` hold one row of band cells
    per sign and grow when a band outgrows them.
    """

    slot: np.ndarray
    best: np.ndarray
    rows: np.ndarray
    src: np.ndarray
    d2: np.ndarray
    cand: np.ndarray

    @classmethod
    def for_grid(cls, size: int, capacity: int | None = None) -> BandScratch:
        """Scratch for a grid of ``size`` cells, first sized for ``capacity`` band cells per sign."""
        s = cls(np.full(size, -1, np.int32), np.full(size, np.inf), *([np.empty(0)] * 4))
        s.reserve(max(4096, size // 16) if capacity is None else capacity)
        return s

    def reserve(self, capacity: int) -> None:
        """Room for ``capacity`` band cells per sign (and their candidates)."""
        self.rows = np.empty((2, capacity), np.int64)
        self.src = np.empty((2, capacity), np.int64)
        self.d2 = np.empty((2, capacity))
        self.cand = np.empty((2, 2 * capacity + 32), np.int64)  # band cells and the rejected ring


def reinit_with_band(
    phi: np.ndarray, dx: float, width: float, periodic: tuple[bool, bool, bool], keep_interface: bool,
    *, out: np.ndarray | None = None, scratch: BandScratch | None = None, scan: np.ndarray | None = None,
    floor: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`reinitialize` on validated input by closest-point propagation, with the band (engine use).

    Interface cells get their closest points as in :func:`reinitialize`; the
    points are carried outward layer by layer through the 26-neighbourhood
    (each cell keeps the nearest offer of the layer before it), into the
    cells of each sign at once, one sign per core. Cost is proportional to
    the band.

    ``scan``: cells that may hold the interface (the previous band), or the
    whole grid. ``out`` may be ``phi`` itself when ``scan`` is given and every
    other cell holds ``+-width``; ``scratch`` is kept between calls;
    ``floor`` bounds the result from below. Returns the distances and the
    flat indices of the band cells.
    """
    a3 = as3d(phi)
    o3 = np.empty_like(a3) if out is None else as3d(out)
    scratch = BandScratch.for_grid(a3.size) if scratch is None else scratch
    scan = np.zeros(0, np.int64) if scan is None else scan
    fl = as3d(floor) if floor is not None else np.zeros((1, 1, 1))
    while True:
        band, ok = _kernels.band_rebuild(a3, dx, width / dx, *periodic, keep_interface, o3, scratch.slot,
                                         scratch.best, scan, fl, floor is not None, scratch.rows, scratch.src,
                                         scratch.d2, scratch.cand)
        if ok:
            return o3.reshape(phi.shape), band
        scratch.reserve(max(2 * scratch.rows.shape[1], scan.size))
