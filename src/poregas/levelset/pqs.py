"""Progressive quasi-static (PQS) drainage and imbibition by the level-set method (Eq. 2-4).

Sign conventions
----------------
* ``psi > 0`` inside grains, ``psi < 0`` in pore space (DESIGN.md).
* ``phi < 0`` in the non-wetting phase, ``phi > 0`` in the wetting phase and in
  the grains. The outward normal of the non-wetting region is
  ``grad phi / |grad phi|`` and ``kappa = div(grad phi / |grad phi|)`` is positive
  for a convex non-wetting blob (``2/r`` for a sphere, ``1/r`` for a disk).
* Eq. 2 is ``phi_t + F |grad phi| = 0`` with ``F = a - b kappa``: ``F > 0`` pushes
  the non-wetting phase outward. Eq. 3 uses ``a = a0 exp(K (1 - V/Vm))``, Eq. 4 a
  fixed ``a = b kappa_step``; the steady state is the Young-Laplace balance.
* After every update ``phi = max(phi, psi)``: the non-wetting region
  ``{phi < 0}`` stays in pore space (zero contact angle); this is the paper's
  ``phi <= psi`` with the sign of phi flipped.

Boundaries: the inlet face holds a fixed layer of cells that is a non-wetting
reservoir; the outlet face a fixed wetting layer (a water-wet membrane). With
``open_faces=True`` every box face counts as connected to both reservoirs, so
nothing that touches a face is trapped (Fig. 14); the wetting layer then sits on
the outlet face, or on the face opposite the inlet when ``outlet=None``, so
that water can come back in imbibition. The other faces are mirror planes. A component of either phase that is not
connected to its reservoir is trapped: its cells (and two cells around them)
stop moving until it reconnects.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from poregas.io.checkpoint import Checkpointer, run_identity
from poregas.progress import compile_notice

from . import _kernels
from .grid import Grid, as3d
from .memory import check_grid_memory
from .measures import (
    connected_to,
    label_phase,
    phase_areas,
    region_volume,
    volume_fraction,
    wetting_levelset,
)
from .reinit import BandScratch, reinit_with_band
from .result import CURVE_COLUMNS, PQSResult

_FACES = {"x-": (0, 0), "x+": (0, 1), "y-": (1, 0), "y+": (1, 1), "z-": (2, 0), "z+": (2, 1)}


def min_cells_along_flow(inlet_depth: float = 3.0) -> int:
    """Fewest cells from inlet to outlet a run needs: the two reservoir layers, the initial interface
    ``inlet_depth`` cells in, one free cell and the breakthrough layer ``inlet_depth`` cells before the outlet."""
    return 2 * int(np.ceil(inlet_depth)) + 2


def _check_flow_length(grid: Grid, p: PQSParams) -> None:
    """Refuse a grid too short along the inlet's axis for the interface, the stencil and the reservoirs."""
    if p.inlet is None:
        return
    ax = _FACES[p.inlet][0]
    need = min_cells_along_flow(p.inlet_depth)
    if grid.shape[ax] < need:
        raise ValueError(f"PQS: the grid has {grid.shape[ax]} cells along {'xyz'[ax]} (inlet {p.inlet}); at least "
                         f"{need} are needed (reservoir layers, the interface {p.inlet_depth:g} cells in and the "
                         f"breakthrough layer {p.inlet_depth:g} cells before the far face)")


@dataclass(frozen=True)
class PQSParams:
    """Numerical and physical parameters of a run (all lengths in grid units of length)."""

    cycle: str = "drainage"
    inlet: str | None = "x-"
    outlet: str | None = "x+"
    open_faces: bool = False
    curvature_start: float | None = None
    dkappa: float | None = None
    kappa_max: float | None = None
    kappa_min: float = 0.0
    max_steps: int = 1000
    b: float = 1.0
    a0: float | None = None
    bulk_modulus: float = 2.0
    volume_gain: float = 0.25
    band: float = 5.0
    inlet_depth: float = 3.0
    sw_tol: float = 1e-4
    window: int = 60
    reinit_every: int = 20
    max_iter: int = 40000
    cfl: float = 1.2
    jump_sw: float = 0.02


class PQSSimulation:
    """The PQS driver: ``prepare`` -> ``step`` (one curvature step) -> ``conclude``.

    Parameters
    ----------
    psi : ndarray
        Grain level set on ``grid`` (:func:`~poregas.levelset.grain_levelset`).
    grid : Grid
    cycle : {"drainage", "imbibition", "both"}
    inlet, outlet : str or None
        Faces "x-", "x+", "y-", "y+", "z-", "z+". ``outlet=None`` needs
        ``open_faces=True``; ``inlet=None`` needs ``nw_seed_mask`` (the seed is
        then the fixed non-wetting reservoir).
    open_faces : bool
        All faces open to flow (no trapping at the faces; Fig. 14 case).
    curvature_start : float, optional
        First curvature of Eq. 4. Default: drainage begins with the slightly
        compressible model (Eq. 3) from a planar interface ``inlet_depth`` cells
        in from the inlet; its steady ``a_I / b`` is the first curvature.
    dkappa : float, optional
        Curvature increment (default ``0.02 / dx``).
    kappa_max : float, optional
        Drainage stops past this curvature; default: at breakthrough (the
        non-wetting phase reaches the outlet / the opposite face).
    kappa_min : float
        Imbibition stops below this curvature (or when the connected
        non-wetting phase has left the sample).
    max_steps : int
        Cap on the number of curvature steps.
    checkpoint_dir : path, optional
        Folder for a checkpoint written after each step
        (:class:`~poregas.io.checkpoint.Checkpointer`; snapshots go to their own
        files there, once). A checkpoint of the same run (same parameters,
        ``psi``, seed mask and poregas version) is resumed; one of another run
        is refused with :class:`~poregas.io.checkpoint.CheckpointMismatch` (a
        ValueError).
    progress : bool
        tqdm progress bar over steps.
    nw_seed_mask : ndarray of bool, optional
        Initial non-wetting region instead of the planar interface.
    snapshot_every : int, optional
        Keep ``phi`` every this many steps (and the last step).
    **options
        Fields of :class:`PQSParams`: ``b`` (interfacial-tension coefficient),
        ``a0``, ``bulk_modulus`` K and ``volume_gain`` (Vm = V0 (1 + gain)) of
        Eq. 3, ``band`` (half-width in cells), ``sw_tol`` (a step is steady
        when, for two windows of ``window`` iterations in a row, the change of
        Sw over the window plus the change still to come -- the geometric
        series of the shrinking changes -- is below ``sw_tol``), ``max_iter``
        per step, ``reinit_every`` (iterations between band rebuilds: the
        cells off the interface drift from distances as they move with their
        own curvature, which shifts the discrete curvature at the interface),
        ``cfl`` (time step as a fraction of the CFL + curvature limit
        ``1 / (|a| d / dx + 2 d b / dx^2)``), ``jump_sw`` (Sw change that
        flags a Haines / Melrose event).

    Notes
    -----
    Each iteration updates only the band cells within ``band - 2.5`` cells of
    the interface (numba, all cores: cost follows the interface area); every
    ``reinit_every`` iterations the band is rebuilt in place from the previous
    band (the two signs at once, one per core). Per step there is one
    full-grid pass (reinitialisation and ``scipy.ndimage.label`` of both
    phases, repeated every few windows for trapping). Memory: about 100 bytes
    per grid cell at the peak (:data:`~poregas.levelset.memory.PQS_BYTES_PER_CELL`,
    measured 87-95), 100 per band cell and 4 per cell for each snapshot kept; a
    grid that would not fit in the machine's memory is refused before anything
    grid-sized is allocated. The progress bar counts the steps of the curvature
    ladder when it is finite (:meth:`ladder_steps`).
    """

    def __init__(self, psi: np.ndarray, grid: Grid, *, cycle: str = "drainage", inlet: str | None = "x-",
                 outlet: str | None = "x+", open_faces: bool = False, curvature_start: float | None = None,
                 dkappa: float | None = None, kappa_max: float | None = None, kappa_min: float = 0.0,
                 max_steps: int = 1000, checkpoint_dir: str | Path | None = None, progress: bool = False,
                 nw_seed_mask: np.ndarray | None = None, snapshot_every: int | None = None, **options) -> None:
        check_grid_memory(grid.shape)
        psi = np.asarray(psi, dtype=float)
        if tuple(psi.shape) != tuple(grid.shape):
            raise ValueError(f"PQS: psi has shape {psi.shape} but the grid is {grid.shape}")
        if not np.all(np.isfinite(psi)):
            raise ValueError("PQS: psi contains NaN or inf")
        if not (psi < 0).any():
            raise ValueError("PQS: psi has no pore cell (psi < 0)")
        unknown = set(options) - set(PQSParams.__dataclass_fields__)
        if unknown:
            raise TypeError(f"PQS: unknown option(s) {sorted(unknown)}")
        self.params = PQSParams(cycle=cycle, inlet=inlet, outlet=outlet, open_faces=open_faces,
                                curvature_start=curvature_start, dkappa=dkappa, kappa_max=kappa_max,
                                kappa_min=kappa_min, max_steps=max_steps, **options)
        p = self.params
        if cycle not in ("drainage", "imbibition", "both"):
            raise ValueError(f"PQS: cycle must be 'drainage', 'imbibition' or 'both', got {cycle!r}")
        for name in ("inlet", "outlet"):
            face = getattr(p, name)
            if face is not None and face not in _FACES:
                raise ValueError(f"PQS: {name} must be one of {sorted(_FACES)} or None, got {face!r}")
            if face is not None and _FACES[face][0] >= grid.dim:
                raise ValueError(f"PQS: {name} {face!r} does not exist on a {grid.dim}-D grid")
        if outlet is None and not open_faces:
            raise ValueError("PQS: outlet=None needs open_faces=True (otherwise the wetting phase has no exit)")
        if inlet is None and nw_seed_mask is None:
            raise ValueError("PQS: inlet=None needs nw_seed_mask (the non-wetting source)")
        if inlet is not None and outlet is not None and inlet == outlet:
            raise ValueError("PQS: inlet and outlet must be different faces")
        if cycle == "imbibition" and curvature_start is None and kappa_max is None:
            raise ValueError("PQS: cycle='imbibition' needs curvature_start (or kappa_max)")
        if dkappa is not None and not dkappa > 0:
            raise ValueError(f"PQS: dkappa must be > 0, got {dkappa}")
        if max_steps < 1:
            raise ValueError(f"PQS: max_steps must be >= 1, got {max_steps}")
        if p.b <= 0:
            raise ValueError(f"PQS: b must be > 0, got {p.b}")
        if (cycle != "imbibition" and curvature_start is not None and kappa_max is not None
                and kappa_max < curvature_start):
            raise ValueError(f"PQS: kappa_max ({kappa_max:g}) is below curvature_start ({curvature_start:g}); "
                             "drainage would stop after its first step")
        _check_flow_length(grid, p)
        self.grid = grid
        self.dx = grid.dx
        self.psi = psi
        self.psi3 = np.ascontiguousarray(as3d(psi))
        self.dkappa = float(dkappa) if dkappa is not None else 0.02 / grid.dx
        self.checkpoint_dir = Path(checkpoint_dir) if checkpoint_dir is not None else None
        self.progress = progress
        self.snapshot_every = snapshot_every
        self.seed = None if nw_seed_mask is None else np.asarray(nw_seed_mask, dtype=bool)
        if self.seed is not None:
            if self.seed.shape != psi.shape:
                raise ValueError(f"PQS: nw_seed_mask has shape {self.seed.shape}, expected {psi.shape}")
            if not (self.seed & (psi < 0)).any():
                raise ValueError("PQS: nw_seed_mask has no cell in pore space")
        self._setup_faces()
        self._ckpt = None if self.checkpoint_dir is None else Checkpointer(self.checkpoint_dir, self._identity())
        self.rows: list[dict] = []
        self.snapshots: dict[int, np.ndarray] = {}
        self.entry_curvature = float("nan")
        self.result: PQSResult | None = None

    # ------------------------------------------------------------------ setup
    def _face_mask(self, face: str) -> np.ndarray:
        ax, side = _FACES[face]
        m = np.zeros(self.grid.shape, dtype=bool)
        idx = [slice(None)] * self.grid.dim
        idx[ax] = 0 if side == 0 else -1
        m[tuple(idx)] = True
        return m

    def _setup_faces(self) -> None:
        p, shape = self.params, self.grid.shape
        self.inlet_layer = self._face_mask(p.inlet) if p.inlet else np.zeros(shape, bool)
        w_face = p.outlet
        if w_face is None and p.open_faces and p.inlet:
            w_face = p.inlet[0] + ("+" if p.inlet[1] == "-" else "-")
        self.outlet_layer = self._face_mask(w_face) if w_face else np.zeros(shape, bool)
        fixed = self.inlet_layer | self.outlet_layer
        if p.inlet is None:
            fixed |= self.seed
        self.fixed = fixed
        # where the phases are connected to their reservoirs
        all_faces = np.zeros(shape, bool)
        for f, (ax, _) in _FACES.items():
            if ax < self.grid.dim:
                all_faces |= self._face_mask(f)
        self.nw_source = all_faces if p.open_faces else (self.inlet_layer if p.inlet else self.seed)
        self.w_source = all_faces if p.open_faces else self.outlet_layer
        # breakthrough layer: inlet_depth cells in from the outlet (or from the face opposite the inlet)
        target = w_face or "x+"
        ax, side = _FACES[target]
        depth = min(int(round(p.inlet_depth)), shape[ax] - 1)
        idx = [slice(None)] * self.grid.dim
        idx[ax] = depth if side == 0 else shape[ax] - 1 - depth
        self.break_layer = np.zeros(shape, bool)
        self.break_layer[tuple(idx)] = True
        interior = ~(self.inlet_layer | self.outlet_layer)
        inner = [slice(None)] * self.grid.dim
        for face in (p.inlet, w_face):
            if face is not None:
                ax, side = _FACES[face]
                lo, hi = inner[ax].start, inner[ax].stop
                inner[ax] = slice(1, hi) if side == 0 else slice(lo, -1)
        self.inner = tuple(inner)
        self.interior = interior
        self.pore_volume = float((volume_fraction(self.psi, self.dx) * interior).sum())

    def _initial_phi(self, mode: str) -> np.ndarray:
        p, dx = self.params, self.dx
        if self.seed is not None and mode == "drainage":
            from .solid import image_levelset
            phi = image_levelset(~self.seed, dx) if (~self.seed).any() else np.full(self.psi.shape, -p.band * dx)
        else:
            face = p.inlet if mode == "drainage" else (p.outlet or "x+")
            ax, side = _FACES[face]
            x = self.grid.axes()[ax] - self.grid.origin[ax]
            dist = x if side == 0 else self.grid.lengths[ax] - x
            shape = [1] * self.grid.dim
            shape[ax] = -1
            plane = (dist - p.inlet_depth * dx).reshape(shape)
            phi = np.broadcast_to(plane if mode == "drainage" else -plane, self.grid.shape).copy()
        return np.maximum(phi, self.psi)

    # ---------------------------------------------------------------- driver
    def prepare(self) -> PQSSimulation:
        """Set up the initial interface, or load the checkpoint of an interrupted run."""
        p = self.params
        self.phase = "imbibition" if p.cycle == "imbibition" else "drainage"
        self.kappa = None
        self.done = False
        self.breakthrough = False
        if self._load_checkpoint():
            return self
        self.phi = self._initial_phi(self.phase)
        self._start_arrays(fresh=True)
        return self

    def _start_arrays(self, fresh: bool) -> None:
        self.phi = np.ascontiguousarray(self.phi, dtype=float)
        if fresh or getattr(self, "trap_kappa", None) is None:
            self.trap_kappa = np.full(self.phi.shape, np.inf)
        self._kappa_now = 0.0 if self.kappa is None else self.kappa
        self.scratch = BandScratch.for_grid(self.phi.size)
        self.mark = np.zeros(self.phi.size, np.uint8)
        self.band_all = None
        self.fixed_idx = np.flatnonzero(self.fixed.ravel())
        self.fixed_val = None
        self._update_trapping()
        if fresh:
            self._reinit(full=True, keep=False)
        # reservoir cells are a Dirichlet condition: their values never change again
        self.fixed_val = self.phi.ravel()[self.fixed_idx].copy()

    def _next_kappa(self) -> float | None:
        """Curvature of the next step, or None when the run is over."""
        p = self.params
        if self.kappa is None:
            if p.curvature_start is not None:
                return float(p.curvature_start)
            if self.phase == "imbibition":
                return float(p.kappa_max)
            return None  # Eq. 3 first step
        if self.phase == "drainage":
            over = (p.kappa_max is not None and self.kappa + self.dkappa > p.kappa_max + 1e-12) or (
                p.kappa_max is None and self.breakthrough)
            if not over:
                return self.kappa + self.dkappa
            if p.cycle != "both":
                return "stop"
            self.phase = "imbibition"
        nxt = self.kappa - self.dkappa
        if nxt < p.kappa_min - 1e-12 or not self._nw_connected_inside():
            return "stop"
        return nxt

    def step(self) -> dict | None:
        """Run one curvature step to steady state; return its row (None when finished)."""
        if self.done:
            return None
        if len(self.rows) >= self.params.max_steps:
            self.done = True
            return None
        kappa = self._next_kappa()
        if isinstance(kappa, str):
            self.done = True
            return None
        if kappa is None:
            kappa, iters, conv = self._relax_compressible()
        else:
            iters, conv = self._relax(self.params.b * kappa)
        self.kappa = float(kappa)
        row = self._measure(iters, conv)
        self.rows.append(row)
        s = row["step"]
        if self.snapshot_every and s % self.snapshot_every == 0:
            self.snapshots[s] = self.phi.astype(np.float32)
            if self._ckpt is not None:
                self._ckpt.add_snapshot(f"phi_{s:04d}", {"phi": self.snapshots[s]})
        self._save_checkpoint()
        return row

    def conclude(self) -> PQSResult:
        """Assemble the :class:`PQSResult`."""
        curve = {k: np.array([r[k] for r in self.rows], dtype=object if k in ("event", "cycle") else None)
                 for k in CURVE_COLUMNS}
        if not self.rows:
            curve = {k: np.zeros(0) for k in CURVE_COLUMNS}
        if self.snapshot_every and self.rows:
            self.snapshots.setdefault(self.rows[-1]["step"], self.phi.astype(np.float32))
        self.result = PQSResult(curve=curve, entry_curvature=self.entry_curvature, dx=self.dx,
                                phi=self.phi.copy(), snapshots=dict(self.snapshots))
        return self.result

    def ladder_steps(self) -> int | None:
        """Number of steps of the curvature ladder, or None when it ends at an event (breakthrough).

        Known when the ladder is finite: drainage from ``curvature_start`` to
        ``kappa_max`` (then, for ``cycle="both"``, down to ``kappa_min``) in steps of
        ``dkappa``, counted as :meth:`step` adds them; capped at ``max_steps``.
        Imbibition may end earlier, when the non-wetting phase has left the sample.
        """
        p = self.params
        start = p.curvature_start
        if start is None and p.cycle == "imbibition":
            start = p.kappa_max
        if start is None or (p.cycle != "imbibition" and p.kappa_max is None):
            return None
        k, n = float(start), 1
        if p.cycle != "imbibition":
            while n < p.max_steps and not k + self.dkappa > p.kappa_max + 1e-12:
                k, n = k + self.dkappa, n + 1
        if p.cycle != "drainage":
            while n < p.max_steps and not k - self.dkappa < p.kappa_min - 1e-12:
                k, n = k - self.dkappa, n + 1
        return min(n, p.max_steps)

    def run(self) -> PQSSimulation:
        """prepare, step until the schedule ends, conclude; returns self (see ``.result``).

        With ``progress``, a tqdm bar over the steps (total: :meth:`ladder_steps`);
        while the numba kernels compile (the first run on a machine, 60-110 s)
        the bar says so (:func:`poregas.progress.compile_notice`). An interrupt
        (KeyboardInterrupt) propagates; the checkpoint of the last finished step
        is kept, so running again with the same ``checkpoint_dir`` resumes.
        """
        bar = None
        if self.progress:
            from tqdm import tqdm
            bar = tqdm(total=self.ladder_steps(), desc="PQS steps", unit="step")
        try:
            with compile_notice(bar, enabled=bar is not None):
                self.prepare()
                if bar is not None and self.rows:
                    bar.update(len(self.rows))
                while True:
                    row = self.step()
                    if row is None:
                        break
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(kappa=f"{row['curvature']:.3f}", sw=f"{row['sw']:.3f}")
        finally:
            if bar is not None:
                bar.close()
        self.conclude()
        return self

    # -------------------------------------------------------------- physics
    def _reinit(self, full: bool = False, keep: bool = True) -> None:
        """Rebuild the band in place (whole grid when ``full``), then the list of cells to evolve.

        ``keep``: the cells next to the interface keep their values, so the zero
        level set does not move.
        """
        scan = None if full or self.band_all is None else self.band_all
        _, self.band_all = reinit_with_band(self.phi, self.dx, self.params.band * self.dx, (False,) * 3, keep,
                                            out=self.phi, scratch=self.scratch, scan=scan, floor=self.psi)
        if self.fixed_val is not None:
            self.phi.ravel()[self.fixed_idx] = self.fixed_val
        # evolve where the stencil (two cells) stays inside the rebuilt band; cells more
        # than 1.5 cells deep in a grain only feed stencils and keep their distances
        self.band, self.coords = _kernels.build_band(as3d(self.phi), self.psi3, self.band_all, self.active3,
                                                     (self.params.band - 2.5) * self.dx, 1.5 * self.dx, self.mark)

    def _dt(self, a: float) -> float:
        d, dx, b = self.grid.dim, self.dx, self.params.b
        return self.params.cfl / (abs(a) * d / dx + 2.0 * d * b / dx**2)

    def _kcap(self) -> float:
        return max(1, sum(n > 1 for n in self.grid.shape) - 1) / self.dx

    def _relax(self, a: float, compressible: tuple[float, float, float] | None = None) -> tuple[int, bool]:
        """Evolve Eq. 2 at pressure ``a`` (or Eq. 3) until steady; returns (iterations, converged)."""
        p, dx = self.params, self.dx
        self._kappa_now = a / p.b
        self._update_trapping()
        self._reinit(full=True)  # a step depends on phi alone: resumed runs repeat it exactly
        chunk = p.reinit_every if compressible is None else max(1, p.reinit_every // 4)
        ref_vol = region_volume(self.phi, dx)
        last_settled = False
        last_dv = np.nan
        since_check = iters = windows = 0
        work = np.empty(0)
        while iters < p.max_iter:
            if compressible is not None:
                a0, K, vm = compressible
                vol = region_volume(self.phi, dx)
                a = a0 * np.exp(min(K * (1.0 - vol / vm), 50.0))
                self._kappa_now = a / p.b
            dt = self._dt(a)
            if work.size < self.band.size:
                work = np.empty(2 * self.band.size)
            _kernels.evolve(as3d(self.phi), self.psi3, self.band, self.coords, a, p.b, dx, dt, chunk,
                            self._kcap(), work)
            if self.grow_only is not None:
                idx, floor = self.grow_only
                flat = self.phi.ravel()
                flat[idx] = np.maximum(flat[idx], floor)
            iters += chunk
            since_check += chunk
            self._reinit()
            if since_check < p.window:
                continue
            windows += 1
            # steady: the Sw change over the window plus what is still to come (geometric series of the
            # shrinking changes) is below sw_tol, twice in a row (grid-pinned contact lines creep in bursts)
            vol = region_volume(self.phi, dx)
            dv = (vol - ref_vol) / dx**self.grid.dim  # cells, as pore_volume
            ratio = dv / last_dv if last_dv != 0.0 else 0.0
            to_come = 0.0 if ratio <= 0.0 else (abs(dv) * ratio / (1.0 - ratio) if ratio < 1.0 else np.inf)
            settled = dv == 0.0 or abs(dv) + to_come < p.sw_tol * self.pore_volume
            steady = settled and last_settled
            last_settled = settled
            last_dv = dv
            ref_vol = vol
            if steady or windows % 5 == 0:
                if self._update_trapping():
                    self._reinit()
                    steady = False
                if steady:
                    self._last_a = a
                    return iters, True
            since_check = 0
        self._update_trapping()
        self._last_a = a
        return iters, False

    def _relax_compressible(self) -> tuple[float, int, bool]:
        """Eq. 3 from the initial interface; returns (a_I / b, iterations, converged)."""
        p = self.params
        v0 = region_volume(self.phi, self.dx)
        vm = v0 * (1.0 + p.volume_gain) if v0 > 0 else self.pore_volume * 0.05
        if p.a0 is not None:
            a0 = p.a0
        else:  # a pore-scale pressure: the curvature of a meniscus twice the mean pore-cell depth
            depth = float(np.mean(-self.psi[self.psi < 0]))
            a0 = p.b * 0.5 / depth
        iters, conv = self._relax(a0, compressible=(a0, p.bulk_modulus, vm))
        return self._last_a / p.b, iters, conv

    def _update_trapping(self) -> bool:
        """Label both phases, freeze trapped components; True if the frozen set changed."""
        phi, psi = self.phi, self.psi
        nw = phi < 0
        w = (phi >= 0) & (psi < 0)
        lab_n, n_n = label_phase(nw, full_connectivity=False)
        lab_w, n_w = label_phase(w, full_connectivity=True)
        ok_n = connected_to(lab_n, n_n, self.nw_source)
        ok_w = connected_to(lab_w, n_w, self.w_source)
        trapped_w = w & ~ok_w[lab_w]
        self.grow_only = None
        if self.phase == "drainage":
            # remember the curvature at which each wetting cell was cut off from the outlet
            new = trapped_w & np.isinf(self.trap_kappa)
            self.trap_kappa[new] = self._kappa_now
        else:
            # imbibition: a trapped wetting component keeps its volume while the applied
            # curvature is above the one it was trapped at; below it, zero-contact-angle
            # films feed it, so pendular rings swell and merge (Melrose events)
            comp_kappa = np.asarray(ndimage.minimum(self.trap_kappa, lab_w, index=np.arange(n_w + 1)))
            comp_kappa[0] = np.inf
            swelling = trapped_w & ~(self._kappa_now > comp_kappa[lab_w])
            trapped_w &= ~swelling
            if swelling.any():  # its water can grow but not drain: phi may only rise there
                self.grow_only = (np.flatnonzero(swelling), phi.ravel()[swelling.ravel()].copy())
        trapped = (nw & ~ok_n[lab_n]) | trapped_w
        if trapped.any():
            trapped = ndimage.binary_dilation(trapped, iterations=2)
        frozen = trapped | self.fixed
        self.counts = (int(n_w), int(n_n))
        changed = not hasattr(self, "_frozen") or not np.array_equal(frozen, self._frozen)
        self._frozen = frozen
        self.active3 = np.ascontiguousarray(as3d(~frozen)).astype(np.uint8)
        return changed

    def _nw_connected_inside(self) -> bool:
        """Is any non-wetting phase connected to its source left inside the sample?"""
        nw = self.phi < 0
        lab, n = label_phase(nw, full_connectivity=False)
        ok = connected_to(lab, n, self.nw_source)
        return bool((ok[lab] & nw & self.interior & ~self.fixed).any())

    def _measure(self, iters: int, converged: bool) -> dict:
        p, dx = self.params, self.dx
        phi, psi = self.phi, self.psi
        inner = self.inner
        vw = float((volume_fraction(wetting_levelset(phi, psi), dx) * self.interior).sum())
        sw = vw / self.pore_volume if self.pore_volume > 0 else float("nan")
        ff, fs = phase_areas(phi[inner], psi[inner], dx)
        n_w, n_n = self.counts
        events = []
        prev = self.rows[-1] if self.rows else None
        if prev is not None:
            dsw = sw - prev["sw"]
            if self.phase == "drainage" and -dsw > p.jump_sw:
                events.append("haines")
            if self.phase == "imbibition" and dsw > p.jump_sw:
                events.append("melrose")
            if self.phase == "imbibition" and n_n > prev["components_nw"]:
                events.append("snap-off")
        if not self.breakthrough and (phi[self.break_layer] < 0).any():
            self.breakthrough = True
            # a drainage step that ran out of iterations with the front still advancing
            # would have reached the outlet at its own curvature: the entry is the first
            # step of that unbroken chain
            entry = float(self.kappa)
            for r in reversed(self.rows):
                if r["cycle"] != "drainage" or r["converged"]:
                    break
                entry = r["curvature"]
            self.entry_curvature = entry
            events.append("breakthrough")
        if not converged:
            events.append("unconverged")
        return {"step": len(self.rows), "curvature": float(self.kappa), "sw": sw,
                "area_fluid_fluid": ff, "area_fluid_solid": fs, "components_w": n_w,
                "components_nw": n_n, "event": "+".join(events), "cycle": self.phase,
                "iterations": int(iters), "converged": bool(converged)}

    # ----------------------------------------------------------- checkpoint
    def _identity(self) -> str:
        """sha256 of everything that determines the run: parameters, grid, psi, seed and poregas version."""
        params = {"run": "pqs", "params": asdict(self.params), "dkappa": self.dkappa, "grid": self.grid.to_dict(),
                  "snapshot_every": self.snapshot_every}
        return run_identity(params, {"psi": self.psi, "nw_seed_mask": self.seed})

    def resumes(self) -> bool:
        """Does ``checkpoint_dir`` hold this run's checkpoint (so :meth:`prepare` resumes it)?

        Raises
        ------
        poregas.io.checkpoint.CheckpointMismatch
            If it holds the checkpoint of another run.
        """
        return self._ckpt is not None and self._ckpt.matches()

    def _save_checkpoint(self) -> None:
        if self._ckpt is None:
            return
        state = {"rows": self.rows, "kappa": self.kappa, "phase": self.phase, "entry": self.entry_curvature,
                 "breakthrough": self.breakthrough}
        self._ckpt.save(state, {"phi": self.phi, "trap_kappa": self.trap_kappa})

    def _load_checkpoint(self) -> bool:
        found = None if self._ckpt is None else self._ckpt.load()
        if found is None:
            if self._ckpt is not None:
                self._ckpt.clear()  # snapshots of an unfinished fresh start
            return False
        state, arrays = found
        self.phi = arrays["phi"]
        self.trap_kappa = arrays.get("trap_kappa")
        self.snapshots = {int(name.split("_")[1]): self._ckpt.load_snapshot(name)["phi"]
                          for name in self._ckpt.snapshot_names}
        self.rows = state["rows"]
        self.kappa = state["kappa"]
        self.phase = state["phase"]
        self.entry_curvature = float("nan") if state["entry"] is None else float(state["entry"])
        self.breakthrough = state["breakthrough"]
        self._start_arrays(fresh=False)
        return True

def run_pqs(psi: np.ndarray, grid: Grid, **kwargs) -> PQSResult:
    """Run a PQS drainage / imbibition schedule in one call; see :class:`PQSSimulation`.

    Returns
    -------
    PQSResult

    Examples
    --------
    A 2-D slit of width 0.5 (walls y < 0.25 and y > 0.75) is entered at kappa = 2/w = 4:

    >>> g = Grid(shape=(30, 25), dx=0.04)
    >>> y = g.coords()[1]
    >>> psi = np.maximum(0.25 - y, y - 0.75)
    >>> res = run_pqs(psi, g, curvature_start=3.5, dkappa=0.1)
    >>> 3.9 < res.entry_curvature < 4.2
    True
    """
    return PQSSimulation(psi, grid, **kwargs).run().result
