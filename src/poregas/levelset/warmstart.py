"""The warm start of a PQS drainage: a morphological pass gives the PQS ladder's start and its first region.

:func:`warm_start` runs :class:`~poregas.levelset.morphological.MorphologicalDrainage`
to breakthrough, starts PQS on the last rung below :func:`warm_start_point` (a lower
bound of the PQS entry from the inscribed-sphere one) and seeds it with the
morphological region just below that rung; :func:`~poregas.levelset.job.run_plan`
repeats the run cold when its first step already breaks through.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..packing.box import FACES
from .ladder import _TOL
from .morphological import MorphologicalDrainage, ball_radius

if TYPE_CHECKING:
    from .job import PQSPlan

__all__ = ["SEED_FRACTION", "WarmStart", "warm_start", "warm_start_point"]


@dataclass
class WarmStart:
    """The morphological pass of a warm-started PQS run (:func:`warm_start`).

    Attributes
    ----------
    morph_entry : float
        Breakthrough curvature of the morphological pass (NaN: none within the ladder).
    bound : float
        The curvature below which PQS is started (:func:`warm_start_point`).
    start : float or None
        The first PQS curvature (None: no warm start, the cold ladder runs).
    fraction : float
        The fraction of the inscribed-sphere entry used for ``bound``.
    seed : ndarray of bool or None
        The initial non-wetting region: the morphological one at ``start`` plus the inlet slab.
    seconds : float
        The two morphological passes.
    fallback : bool
        True when the first PQS step already broke through (its entry lies below ``start``) and the
        cold ladder was run instead.
    """

    morph_entry: float
    bound: float
    start: float | None
    fraction: float
    seed: np.ndarray | None
    seconds: float
    fallback: bool = False

    def summary(self) -> dict:
        """The scalars of ``summary.json`` (``warm_*``)."""
        return {"warm_morph_entry": self.morph_entry, "warm_bound": self.bound, "warm_start_curvature": self.start,
                "warm_fraction": self.fraction, "warm_seed_cells": None if self.seed is None else int(self.seed.sum()),
                "warm_seconds": self.seconds, "warm_fallback": self.fallback}


def warm_start_point(morph_entry: float, dim: int, dx: float, fraction: float | None = None) -> float:
    """A lower bound of the PQS entry curvature from the morphological one: where a warm start may begin.

    The inscribed-sphere entry ``kappa_m`` (ball radius ``r_m = (d-1)/kappa_m``
    whose centre sits on a cell centre) is an upper bound of the PQS entry,
    not a lower one, so the ladder must start below a lower bound: the ball
    through the same throat is at most ``sqrt(d)/2`` cells larger off the
    cell centres (the depth is 1-Lipschitz), and a meniscus passes a throat of
    inscribed radius ``r`` at a curvature of at least ``1/r`` in 3-D
    (Mayer-Stowe-Princen: ``kappa = P/A`` of the throat's effective section and
    ``A <= P r``; a slit reaches it) and exactly ``1/r`` in 2-D. So the bound is
    ``fraction (d-1) / (r_m + sqrt(d) dx / 2)`` with ``fraction`` 1 in 2-D and
    1/2 in 3-D by default; a larger fraction starts nearer the entry, and a run
    whose first step already breaks through is repeated cold (:func:`run_plan`).
    O(1).

    Examples
    --------
    >>> round(float(warm_start_point(4.0, 2, 0.05)), 4)  # r_m = 0.25: 1 / (0.25 + 0.0354)
    3.5044
    """
    f = (1.0 if dim == 2 else 0.5) if fraction is None else float(fraction)
    r_m = ball_radius(morph_entry, dim)
    return f * (dim - 1) / (r_m + 0.5 * np.sqrt(dim) * dx)


def _rung_below(start: float | None, dkappa: float, bound: float) -> float:
    """The last rung ``start + k dkappa`` (float sums, as :class:`CurvatureLadder` climbs) at or below ``bound``;
    with no start, the last multiple of ``dkappa`` at or below it (at least one step)."""
    if start is None:
        return max(1, int(np.floor(bound / dkappa * (1 + 1e-12)))) * dkappa
    k = float(start)
    while k + dkappa <= bound + _TOL:
        k += dkappa
    return k


def warm_start(plan: PQSPlan) -> WarmStart:
    """The morphological pass of a warm start: its entry, the PQS start below it and the region invaded there.

    Two passes of :class:`~poregas.levelset.morphological.MorphologicalDrainage`
    on the plan's grid, faces and ladder, every axis a wall as in PQS (areas not
    measured): one to breakthrough for the entry ``kappa_m``, one to the start
    ``kappa_s``, the last rung of the PQS ladder at or below
    :func:`warm_start_point` (never below the ladder's own start), and one level
    at :data:`SEED_FRACTION` of it for the seed. Why PQS from that region comes
    to the state a cold run has at ``kappa_s``: the union of balls of curvature
    ``kappa' = 0.8 kappa_s`` connected to the inlet has menisci of curvature at
    most ``kappa'`` (sphere caps, and concave seams where balls meet), so under
    ``kappa_s`` the whole front is pushed forward (F >= b (kappa_s - kappa') > 0)
    as the cold run's plane is; every such ball can be swept in from the inlet
    by a family of such unions, so the cold PQS state at ``kappa_s`` contains the
    seed, and the warm front stops where the cold one does, against the grains.
    On the grid PQS states are not unique (contact lines pin cell by cell), so
    Sw at ``kappa_s`` may differ by a few 0.01 while the entry curvature is the
    cold run's (gap2d, tested). Caveats: water trapped before ``kappa_s`` is
    trapped at the volume the morphological pass leaves (an upper bound of
    PQS's), and ``kappa_s`` must lie below the PQS entry, which :func:`run_plan`
    checks (a first step that breaks through: the cold run instead).
    """
    t0 = time.perf_counter()
    c, geo = plan.config, plan.geometry
    k_start, dk, k_max, _ = plan.ladder
    faces = {k: plan.bounds[k] for k in ("inlet", "outlet", "open_faces") if k in plan.bounds}
    walls = (False,) * geo.dim
    fraction = (1.0 if geo.dim == 2 else 0.5) if c.warm_fraction is None else c.warm_fraction
    common = dict(dkappa=dk, periodic=walls, areas=False, **faces)
    first = MorphologicalDrainage(geo.psi, geo.grid, curvature_start=k_start, kappa_max=k_max, **common)
    entry = first.run(max_steps=c.max_steps).result.entry_curvature
    if not np.isfinite(entry):
        return WarmStart(float("nan"), float("nan"), None, fraction, None, time.perf_counter() - t0)
    bound = warm_start_point(entry, geo.dim, geo.grid.dx, fraction)
    start = _rung_below(k_start, dk, bound)
    seed_kappa = SEED_FRACTION * start
    second = MorphologicalDrainage(geo.psi, geo.grid, curvature_start=min(seed_kappa, first.curvature_start),
                                   dkappa=seed_kappa, kappa_max=seed_kappa, periodic=walls, areas=False, **faces)
    phi = second.run(max_steps=1).result.phi
    ax, side = FACES[faces.get("inlet", "x-")]
    x = geo.grid.axes()[ax] - geo.grid.origin[ax]
    depth = x if side == 0 else geo.grid.lengths[ax] - x
    shape = [1] * geo.dim
    shape[ax] = -1
    slab = np.broadcast_to((depth < _INLET_DEPTH * geo.grid.dx).reshape(shape), geo.grid.shape)
    seed = (phi < 0) | slab
    return WarmStart(float(entry), float(bound), float(start), fraction, seed, time.perf_counter() - t0)


#: The warm seed is the morphological region at this fraction of the start curvature: its caps (curvature
#: 0.8 kappa_s) are pushed by F = 0.2 b kappa_s, so PQS advances them until they rest on the grains as a cold
#: front does; balls of kappa_s itself are neutral (F = 0) wherever they do not touch a grain and stay put
#: (gap2d, 8 cells across the gap: entry 4.8 from them, 4.3 cold and from the 0.8 seed).
SEED_FRACTION = 0.8

#: cells of the planar start of a cold PQS run (``PQSParams.inlet_depth``): the warm seed includes them
_INLET_DEPTH = 3.0
