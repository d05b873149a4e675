"""Relaxation of one PQS step: Eq. 2 (or Eq. 3) evolved in a narrow band until steady, with trapping.

Plain functions over a :class:`~poregas.levelset.state.PQSState` (phi, trap
curvatures, phase), a :class:`~poregas.levelset.domain.Solid` (psi, faces) and
a :class:`Workspace` of the arrays derived from them (the band, the frozen
cells), which is rebuilt from the state and never saved.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from . import _kernels
from .domain import Solid
from .grid import as3d
from .measures import connected_to, label_phase, region_volume
from .reinit import BandScratch, reinit_with_band
from .state import PQSParams, PQSState
from .steady import SteadyTest, VolumeTest

#: half-width (cells, a cube) of the evolved neighbourhood of a moving interface cell: one more than the
#: reach of Eq. 2's stencil, so that every cell whose update reads a moving cell evolves
FREEZE_REACH = 3

#: the band is rebuilt only around the evolved cells (:func:`local_rebuild`) when they are fewer than this
#: fraction of the band
LOCAL_FRACTION = 0.5


@dataclass
class Workspace:
    """Arrays derived from the state and the solid: the band, its scratch and the frozen cells.

    Memory: about 17 bytes a grid cell (scratch, marks, frozen mask) plus the band lists.
    """

    scratch: BandScratch
    mark: np.ndarray
    fixed_idx: np.ndarray
    fixed_val: np.ndarray | None = None
    band_all: np.ndarray | None = None
    band: np.ndarray | None = None
    coords: np.ndarray | None = None
    active3: np.ndarray | None = None
    frozen: np.ndarray | None = None
    grow_only: tuple[np.ndarray, np.ndarray] | None = None
    counts: tuple[int, int] = (0, 0)
    kappa_now: float = 0.0
    last_a: float = field(default=float("nan"))
    gave_up: bool = False
    live_cells: np.ndarray | None = None
    moving: np.ndarray | None = None
    compressible: bool = False
    local: tuple[np.ndarray, ...] | None = None


def start_workspace(state: PQSState, solid: Solid, params: PQSParams, *, fresh: bool) -> Workspace:
    """The workspace of ``state``: trapping labelled, band built (the whole grid reinitialised when ``fresh``).

    The reservoir cells are a Dirichlet condition: their values are recorded here
    and never change again.
    """
    ws = Workspace(scratch=BandScratch.for_grid(state.phi.size), mark=np.zeros(state.phi.size, np.uint8),
                   fixed_idx=np.flatnonzero(solid.fixed.ravel()))
    ws.kappa_now = 0.0 if state.kappa is None else state.kappa
    update_trapping(ws, state, solid)
    if fresh:
        rebuild_band(ws, state, solid, params, full=True, keep=False)
    ws.fixed_val = state.phi.ravel()[ws.fixed_idx].copy()
    return ws


def rebuild_band(ws: Workspace, state: PQSState, solid: Solid, params: PQSParams, *, full: bool = False,
                 keep: bool = True) -> None:
    """Rebuild the band in place (whole grid when ``full``), then the list of cells to evolve.

    ``keep``: the cells next to the interface keep their values, so the zero
    level set does not move.
    """
    dx = solid.grid.dx
    live, ws.live_cells = ws.live_cells, None
    if full or ws.band_all is None:
        _, ws.band_all = reinit_with_band(state.phi, dx, params.band * dx, (False,) * 3, keep,
                                          out=state.phi, scratch=ws.scratch, floor=solid.psi)
    elif live is not None and live.size < LOCAL_FRACTION * ws.band.size:
        ws.band_all = local_rebuild(ws, state, solid, params, live, keep)
    else:
        _, ws.band_all = reinit_with_band(state.phi, dx, params.band * dx, (False,) * 3, keep,
                                          out=state.phi, scratch=ws.scratch, scan=ws.band_all, floor=solid.psi)
    if ws.fixed_val is not None:
        state.phi.ravel()[ws.fixed_idx] = ws.fixed_val
    # evolve where the stencil (two cells) stays inside the rebuilt band; cells more
    # than 1.5 cells deep in a grain only feed stencils and keep their distances
    ws.band, ws.coords = _kernels.build_band(as3d(state.phi), solid.psi3, ws.band_all, ws.active3,
                                             (params.band - 2.5) * dx, 1.5 * dx, ws.mark)


def local_rebuild(ws: Workspace, state: PQSState, solid: Solid, params: PQSParams, live: np.ndarray,
                  keep: bool) -> np.ndarray:
    """The band rebuilt only where the cells ``live`` (the only ones evolved since the last rebuild) can have
    changed it; returns the new band.

    A rebuilt value depends on the interface cells within the band's half-width
    ``w`` (``params.band`` cells), so only cells within ``w + 1`` cells of a live
    cell can change (the region U); they are rebuilt from every interface cell
    within ``w + 1`` cells of U (the band cells scanned), into a scratch copy, and
    only U is written back. Elsewhere the band keeps the values its last rebuild
    gave it (the frozen cells and the interface cells there did not change).
    Cost: four dilations of grid masks (:func:`~poregas.levelset._kernels.moving.dilate`, three passes over
    the grid each) and a rebuild of the scanned part of the band.
    """
    dx, n = solid.grid.dx, state.phi.size
    if ws.local is None:
        ws.local = (np.zeros(n, np.uint8), np.zeros(n, np.uint8), np.zeros(n, np.uint8), np.empty(n))
    near, far, scratch, out = ws.local
    grow = int(np.ceil(params.band)) + 1
    shape3 = as3d(state.phi).shape
    near[:] = 0
    near[live] = 1
    _kernels.dilate(near.reshape(shape3), grow, scratch.reshape(shape3))
    far[:] = near
    _kernels.dilate(far.reshape(shape3), grow, scratch.reshape(shape3))
    band_all = ws.band_all
    scan = band_all[far[band_all] == 1]
    _, part = reinit_with_band(state.phi, dx, params.band * dx, (False,) * 3, keep, out=out.reshape(state.phi.shape),
                               scratch=ws.scratch, scan=scan, floor=solid.psi)
    flat = state.phi.ravel()
    for cells in (scan, part):
        inside = cells[near[cells] == 1]
        flat[inside] = out[inside]
    keep_mask = scratch
    keep_mask[:] = 0
    keep_mask[band_all[near[band_all] == 0]] = 1
    keep_mask[part[near[part] == 1]] = 1
    return np.flatnonzero(keep_mask)


def update_trapping(ws: Workspace, state: PQSState, solid: Solid) -> bool:
    """Label both phases, freeze trapped components; True if the frozen set changed.

    In drainage each wetting cell cut off from the outlet records the current
    curvature in ``state.trap_kappa``. Cost: two ``scipy.ndimage.label`` passes.
    """
    phi, psi = state.phi, solid.psi
    nw = phi < 0
    w = (phi >= 0) & (psi < 0)
    lab_n, n_n = label_phase(nw, full_connectivity=False)
    lab_w, n_w = label_phase(w, full_connectivity=True)
    ok_n = connected_to(lab_n, n_n, solid.nw_source)
    ok_w = connected_to(lab_w, n_w, solid.w_source)
    trapped_w = w & ~ok_w[lab_w]
    ws.grow_only = None
    if state.phase == "drainage":
        # remember the curvature at which each wetting cell was cut off from the outlet
        new = trapped_w & np.isinf(state.trap_kappa)
        state.trap_kappa[new] = ws.kappa_now
    else:
        # imbibition: a trapped wetting component keeps its volume while the applied
        # curvature is above the one it was trapped at; below it, zero-contact-angle
        # films feed it, so pendular rings swell and merge (Melrose events)
        comp_kappa = np.asarray(ndimage.minimum(state.trap_kappa, lab_w, index=np.arange(n_w + 1)))
        comp_kappa[0] = np.inf
        swelling = trapped_w & ~(ws.kappa_now > comp_kappa[lab_w])
        trapped_w &= ~swelling
        if swelling.any():  # its water can grow but not drain: phi may only rise there
            ws.grow_only = (np.flatnonzero(swelling), phi.ravel()[swelling.ravel()].copy())
    trapped = (nw & ~ok_n[lab_n]) | trapped_w
    if trapped.any():
        trapped = ndimage.binary_dilation(trapped, iterations=2)
    frozen = trapped | solid.fixed
    ws.counts = (int(n_w), int(n_n))
    changed = ws.frozen is None or not np.array_equal(frozen, ws.frozen)
    ws.frozen = frozen
    ws.active3 = np.ascontiguousarray(as3d(~frozen)).astype(np.uint8)
    return changed


def time_step(a: float, solid: Solid, params: PQSParams) -> float:
    """``cfl`` times the CFL + curvature limit ``1 / (|a| d / dx + 2 d b / dx^2)``."""
    d, dx, b = solid.grid.dim, solid.grid.dx, params.b
    return params.cfl / (abs(a) * d / dx + 2.0 * d * b / dx**2)


def super_steps(a: float, n_iter: int, solid: Solid, params: PQSParams) -> tuple[int, int]:
    """``(stages, super steps)`` of RKL2 that cover the pseudo-time of ``n_iter`` explicit steps with the fewest
    rate evaluations, at most ``params.stages`` stages a super step.

    A super step of ``s`` stages reaches ``(s^2 + s - 2) / 4`` curvature-limited Euler steps (Meyer, Balsara &
    Aslam 2014) but no more than ``super_cfl`` (default ``cfl``) times the pressure term's CFL step
    ``dx / (|a| d)``, which bounds the gain to about ``2 b / (|a| dx)`` explicit steps a super step. At 1.2
    times that step a creeping meniscus settles that Euler steps (at ``cfl`` 1.2 or 0.6) and super steps of
    half the length carry on to its Haines jump (finney75 at dx 0.16, C = 3.0).
    """
    d, dx = solid.grid.dim, solid.grid.dx
    span = n_iter * time_step(a, solid, params)
    par = time_step(0.0, solid, params)
    reach = params.cfl if params.super_cfl is None else params.super_cfl
    hyp = np.inf if a == 0.0 else reach * dx / (abs(a) * d)
    best = (n_iter, 1, n_iter)  # Euler: n_iter evaluations
    for s in range(2, params.stages + 1):
        m = max(1, int(np.ceil(span / min(par * (s * s + s - 2) / 4.0, hyp) - 1e-9)))
        best = min(best, (m * s, s, m))
    return best[1], best[2]


def advance(ws: Workspace, state: PQSState, solid: Solid, params: PQSParams, a: float, n_iter: int,
            kcap: float, work: np.ndarray) -> tuple[int, np.ndarray]:
    """Evolve Eq. 2 over the pseudo-time of ``n_iter`` explicit steps: Euler steps, or with ``params.stages``
    >= 2 the RKL2 super steps that cover the same pseudo-time (:func:`super_steps`); with ``params.freeze``
    only the moving part of the band (:func:`live_band`), whose region it then updates (:func:`mark_moving`).

    Returns the rate evaluations (sweeps over the band) and the scratch (grown when the band outgrew it).
    """
    p, dx = params, solid.grid.dx
    dt = time_step(a, solid, p)
    need = ws.band.size * (1 if p.stages == 1 else 4)
    if work.size < need:
        work = np.empty(2 * need)
    band, coords = live_band(ws, p)
    freezing = p.freeze > 0.0 and not ws.compressible
    before = state.phi.ravel()[band] if freezing else None
    s, m = super_steps(a, n_iter, solid, p)
    if s == 1:
        _kernels.evolve(as3d(state.phi), solid.psi3, band, coords, a, p.b, dx, dt, n_iter, kcap, work)
        evaluations = n_iter
    else:
        _kernels.evolve_rkl2(as3d(state.phi), solid.psi3, band, coords, a, p.b, dx, n_iter * dt / m, s, m, kcap,
                             work)
        evaluations = m * s
    if freezing:
        mark_moving(ws, state, solid, p, band, before)
    return evaluations, work


def live_band(ws: Workspace, params: PQSParams) -> tuple[np.ndarray, np.ndarray]:
    """The band cells to evolve over the next iterations, and their ``(i, j, k)``.

    The whole band at a step's start (``ws.moving`` is None), without
    ``params.freeze`` or under Eq. 3; otherwise only the band cells in
    ``ws.moving``, the region around the interface cells that moved by more
    than ``freeze`` cells over the last rebuild interval
    (:func:`mark_moving`). Sets ``ws.live_cells`` (None: all). Cost: one pass over the band.
    """
    if ws.moving is None or not params.freeze > 0.0:
        ws.live_cells = None
        return ws.band, ws.coords
    pick = np.flatnonzero(ws.moving.ravel()[ws.band])
    ws.live_cells = ws.band[pick]
    return ws.live_cells, ws.coords[pick]


def mark_moving(ws: Workspace, state: PQSState, solid: Solid, params: PQSParams, cells: np.ndarray,
                before: np.ndarray) -> None:
    """``ws.moving``: 1 within :data:`FREEZE_REACH` cells of the interface cells among ``cells`` that moved by
    more than ``params.freeze`` cells since ``before`` (their values then), else 0.

    Cells outside it keep their values (frozen) until the region reaches them;
    it grows by up to :data:`FREEZE_REACH` cells a rebuild interval, as fast
    as a disturbance spreads by Eq. 2's curvature term over one (about 2.4
    cells at ``cfl`` 1.2). Cost: one pass over ``cells`` and three over the grid.
    """
    if ws.moving is None:
        ws.moving = np.zeros(as3d(state.phi).shape, np.uint8)
    if ws.local is None:
        n = state.phi.size
        ws.local = (np.zeros(n, np.uint8), np.zeros(n, np.uint8), np.zeros(n, np.uint8), np.empty(n))
    _kernels.moving_region(as3d(state.phi), cells, before, params.freeze * solid.grid.dx, FREEZE_REACH, ws.moving,
                           ws.local[2].reshape(ws.moving.shape))


def curvature_cap(solid: Solid) -> float:
    """Largest curvature the kernel lets a cell feel: (dimensions that have extent - 1) / dx."""
    return max(1, sum(n > 1 for n in solid.grid.shape) - 1) / solid.grid.dx


def compressible_model(state: PQSState, solid: Solid, params: PQSParams) -> tuple[float, float, float]:
    """``(a0, K, Vm)`` of Eq. 3 for the first drainage step from the initial interface.

    ``Vm = V0 (1 + volume_gain)``; ``a0`` defaults to the curvature of a meniscus
    twice the mean depth of the pore cells.
    """
    v0 = region_volume(state.phi, solid.grid.dx)
    vm = v0 * (1.0 + params.volume_gain) if v0 > 0 else solid.pore_volume * 0.05
    if params.a0 is not None:
        a0 = params.a0
    else:  # a pore-scale pressure: the curvature of a meniscus twice the mean pore-cell depth
        depth = float(np.mean(-solid.psi[solid.psi < 0]))
        a0 = params.b * 0.5 / depth
    return a0, params.bulk_modulus, vm


def relax(ws: Workspace, state: PQSState, solid: Solid, params: PQSParams, a: float,
          compressible: tuple[float, float, float] | None = None, give_up: float = np.inf) -> tuple[int, bool, float]:
    """Evolve Eq. 2 at pressure ``a`` (or Eq. 3 with ``compressible = (a0, K, Vm)``) until steady.

    Steady: for two windows of ``params.window`` iterations in a row the
    non-wetting volume's change over the window plus the change still to come
    is below ``sw_tol`` of the pore volume
    (:class:`~poregas.levelset.steady.VolumeTest`), or with ``creep_tol`` the
    zero level set has moved by less than ``creep_tol`` cells net since the
    start of one of the last three windows, no cell has changed sign and the
    volume has changed by less than ``sw_tol`` since then
    (:class:`~poregas.levelset.steady.SteadyTest`); and the trapped set has
    not changed. Updates ``state.phi`` (and
    ``state.trap_kappa``) in place. With a finite ``give_up`` the step stops
    early (``ws.gave_up``, not converged) once the non-wetting volume has
    changed by more than ``give_up`` cells or the trapped set has changed.

    Returns
    -------
    iterations : int
    converged : bool
        False when ``max_iter`` iterations ran out first.
    a : float
        The final pressure (for Eq. 3, ``a_I``; the step's curvature is ``a / b``).

    Notes
    -----
    Cost: per iteration, the band cells (numba, all cores); per ``reinit_every``
    iterations a band rebuild; per window one volume sum over the grid; a full
    reinitialisation and a labelling of both phases at the start.
    """
    p, dx = params, solid.grid.dx
    ws.kappa_now = a / p.b
    update_trapping(ws, state, solid)
    rebuild_band(ws, state, solid, p, full=True)  # a step depends on phi alone: resumed runs repeat it exactly
    chunk = p.reinit_every if compressible is None else max(1, p.reinit_every // 4)
    vol_tol = p.sw_tol * solid.pore_volume
    test = VolumeTest(vol_tol) if p.creep_tol is None else SteadyTest(p.creep_tol, vol_tol)
    cells0 = region_volume(state.phi, dx) / dx**solid.grid.dim
    test.start(state.phi, ws.band, cells0)
    ws.gave_up = False
    ws.moving, ws.compressible = None, compressible is not None  # every band cell evolves at first
    since_check = iters = windows = sweeps = 0
    work = np.empty(0)
    kcap = curvature_cap(solid)
    while iters < p.max_iter:
        if compressible is not None:
            a0, K, vm = compressible
            vol = region_volume(state.phi, dx)
            a = a0 * np.exp(min(K * (1.0 - vol / vm), 50.0))
            ws.kappa_now = a / p.b
        n, work = advance(ws, state, solid, p, a, chunk, kcap, work)
        sweeps += n
        if ws.grow_only is not None:
            idx, floor = ws.grow_only
            flat = state.phi.ravel()
            flat[idx] = np.maximum(flat[idx], floor)
        iters += chunk
        since_check += chunk
        rebuild_band(ws, state, solid, p)
        if since_check < p.window:
            continue
        windows += 1
        since_check = 0
        cells = region_volume(state.phi, dx) / dx**solid.grid.dim
        steady = test.steady(state.phi, ws.band, cells, dx)
        if abs(cells - cells0) > give_up:
            ws.gave_up = True
            return sweeps, False, a
        if steady or windows % 5 == 0 or np.isfinite(give_up):
            if update_trapping(ws, state, solid):
                if np.isfinite(give_up):
                    ws.gave_up = True
                    return sweeps, False, a
                rebuild_band(ws, state, solid, p)
                test.hold()
                steady = False
            if steady:
                ws.last_a = a
                return sweeps, True, a
    update_trapping(ws, state, solid)
    ws.last_a = a
    return sweeps, False, a
