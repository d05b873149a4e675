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

import warnings
from dataclasses import asdict
from pathlib import Path

import numpy as np

from poregas.driver import SteppingModel

from .domain import FACES, Solid, check_flow_length, min_cells_along_flow
from .grid import Grid
from .ladder import CurvatureLadder
from .measures import connected_to, label_phase, phase_areas, volume_fraction, wetting_levelset
from .memory import check_grid_memory
from .relax import Workspace, compressible_model, relax, start_workspace
from .result import PQSResult
from .state import PQSParams, PQSState

__all__ = ["DEFAULT_MAX_STEPS", "PQSParams", "PQSSimulation", "initial_phi", "min_cells_along_flow", "run_pqs"]

#: cap on the number of curvature steps when none is given
DEFAULT_MAX_STEPS = 1000


def initial_phi(solid: Solid, params: PQSParams, mode: str) -> np.ndarray:
    """The initial fluid level set: a plane ``inlet_depth`` cells in (drainage from the inlet, imbibition
    from the outlet), or the seed mask's distance for drainage from ``nw_seed_mask``; floored at psi."""
    p, grid, dx = params, solid.grid, solid.grid.dx
    if solid.seed is not None and mode == "drainage":
        from .solid import image_levelset
        phi = image_levelset(~solid.seed, dx) if (~solid.seed).any() else np.full(solid.psi.shape, -p.band * dx)
    else:
        face = p.inlet if mode == "drainage" else (p.outlet or "x+")
        ax, side = FACES[face]
        x = grid.axes()[ax] - grid.origin[ax]
        dist = x if side == 0 else grid.lengths[ax] - x
        shape = [1] * grid.dim
        shape[ax] = -1
        plane = (dist - p.inlet_depth * dx).reshape(shape)
        phi = np.broadcast_to(plane if mode == "drainage" else -plane, grid.shape).copy()
    return np.maximum(phi, solid.psi)


class PQSSimulation(SteppingModel):
    """PQS drainage / imbibition on the stepping driver (:mod:`poregas.driver`): one curvature step a step.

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
    max_steps : int, optional
        Cap on the number of curvature steps (default 1000). Deprecated here:
        pass it to :meth:`run`.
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
        Eq. 3, ``band`` (half-width in cells), ``sw_tol`` and ``creep_tol`` (a
        step is steady when, for two windows of ``window`` iterations in a row,
        Sw's change plus what is still to come is below ``sw_tol``,
        :class:`~poregas.levelset.steady.VolumeTest`; with ``creep_tol``, e.g.
        0.01, when the interface has moved by less than ``creep_tol`` cells net
        since the start of one of the last three windows, no cell has changed
        sign and Sw has changed by less than ``sw_tol``:
        :class:`~poregas.levelset.steady.SteadyTest`, which finds creeping
        Haines jumps closer to their exact curvature but may run to
        ``max_iter`` where the interface wobbles), ``max_stride`` (up to
        this many rungs a step where Sw barely changes, default 1:
        :meth:`~poregas.levelset.ladder.CurvatureLadder.stride`), ``max_iter``
        per step, ``reinit_every`` (iterations between band rebuilds, default
        30: the cells off the interface drift from distances as they move with
        their own curvature, which shifts the discrete curvature at the
        interface; 60, or a rebuild only once the front has moved half a cell,
        settles finney75's creeping Haines jump at C = 2.2 at dx = 0.16, which 15
        and 30 keep),
        ``cfl`` (time step as a fraction of the CFL + curvature limit
        ``1 / (|a| d / dx + 2 d b / dx^2)``), ``stages`` (1, the default:
        explicit Euler steps; N >= 2: RKL2 super steps of up to N stages
        over the same pseudo-time, :func:`~poregas.levelset.relax.super_steps`;
        windows, rebuilds and ``max_iter`` count pseudo-time in Euler steps,
        the row's ``iterations`` the rate evaluations), ``super_cfl`` (a super
        step's cap as a fraction of the pressure term's CFL step ``dx / (|a| d)``,
        default ``cfl``; at 1.2 it settles creeping menisci that Euler steps carry
        to a Haines jump, at 0.6-0.9 on finney75 at dx 0.16 the super steps fall
        back to Euler steps), ``jump_sw`` (Sw change that
        flags a Haines / Melrose event), ``freeze`` (default 0: off; X > 0:
        after a step's first rebuild interval only the band cells within 3
        cells of an interface cell that moved by more than X cells over the
        last interval evolve, the others keep their values, and while those
        are under half the band it is rebuilt only around them,
        :func:`~poregas.levelset.relax.live_band`,
        :func:`~poregas.levelset.relax.local_rebuild`; not under Eq. 3; at
        1e-3 it loses finney75's creeping Haines jumps at C = 3.0, dx 0.16,
        and C = 2.8, dx 0.08, so it is an option).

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

    The state of a run is one :class:`~poregas.levelset.state.PQSState`; the
    solid (psi, pore volume, face masks) is :attr:`solid`, a
    :class:`~poregas.levelset.domain.Solid` whose psi can be replaced between
    steps; relaxation is :func:`~poregas.levelset.relax.relax`; the schedule is
    :attr:`ladder`, a :class:`~poregas.levelset.ladder.CurvatureLadder`.
    """

    name = "PQS"
    state_class = PQSState

    def __init__(self, psi: np.ndarray, grid: Grid, *, cycle: str = "drainage", inlet: str | None = "x-",
                 outlet: str | None = "x+", open_faces: bool = False, curvature_start: float | None = None,
                 dkappa: float | None = None, kappa_max: float | None = None, kappa_min: float = 0.0,
                 max_steps: int | None = None, checkpoint_dir: str | Path | None = None, progress: bool = False,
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
                                kappa_min=kappa_min, **options)
        p = self.params
        if cycle not in ("drainage", "imbibition", "both"):
            raise ValueError(f"PQS: cycle must be 'drainage', 'imbibition' or 'both', got {cycle!r}")
        for name in ("inlet", "outlet"):
            face = getattr(p, name)
            if face is not None and face not in FACES:
                raise ValueError(f"PQS: {name} must be one of {sorted(FACES)} or None, got {face!r}")
            if face is not None and FACES[face][0] >= grid.dim:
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
        if max_steps is not None:
            warnings.warn("PQSSimulation(max_steps=...) is deprecated: the step cap is an argument of run() "
                          "(PQSSimulation(...).run(max_steps=...))", DeprecationWarning, stacklevel=2)
            if max_steps < 1:
                raise ValueError(f"PQS: max_steps must be >= 1, got {max_steps}")
        if p.b <= 0:
            raise ValueError(f"PQS: b must be > 0, got {p.b}")
        if not (isinstance(p.stages, (int, np.integer)) and p.stages >= 1):
            raise ValueError(f"PQS: stages must be an integer >= 1, got {p.stages!r}")
        if p.super_cfl is not None and not p.super_cfl > 0:
            raise ValueError(f"PQS: super_cfl must be > 0, got {p.super_cfl!r}")
        if (cycle != "imbibition" and curvature_start is not None and kappa_max is not None
                and kappa_max < curvature_start):
            raise ValueError(f"PQS: kappa_max ({kappa_max:g}) is below curvature_start ({curvature_start:g}); "
                             "drainage would stop after its first step")
        check_flow_length(grid, p)
        self.grid = grid
        self.dx = grid.dx
        self.dkappa = float(dkappa) if dkappa is not None else 0.02 / grid.dx
        self.max_steps = max_steps
        self.checkpoint_dir = Path(checkpoint_dir) if checkpoint_dir is not None else None
        self.progress = progress
        self.snapshot_every = snapshot_every
        self.seed = None if nw_seed_mask is None else np.asarray(nw_seed_mask, dtype=bool)
        if self.seed is not None:
            if self.seed.shape != psi.shape:
                raise ValueError(f"PQS: nw_seed_mask has shape {self.seed.shape}, expected {psi.shape}")
            if not (self.seed & (psi < 0)).any():
                raise ValueError("PQS: nw_seed_mask has no cell in pore space")
        self.solid = Solid(psi, grid, p, self.seed)
        self.ladder = CurvatureLadder(p.curvature_start, self.dkappa, p.kappa_max, p.kappa_min, p.cycle,
                                      p.max_stride, p.jump_sw)
        self.state: PQSState | None = None
        self.work: Workspace | None = None
        self.kept: dict[int, np.ndarray] = {}
        self.work_iterations = 0

    @property
    def psi(self) -> np.ndarray:
        """The grain level set (of :attr:`solid`)."""
        return self.solid.psi

    @property
    def phi(self) -> np.ndarray:
        """The fluid level set of the current state."""
        return self.state.phi

    @property
    def rows(self) -> list[dict]:
        """The curve so far, one row per finished step."""
        return [] if self.state is None else self.state.rows

    # ---------------------------------------------------------- the driver's hooks
    def identity(self) -> tuple[dict, dict[str, np.ndarray | None]]:
        """Parameters, grid, dkappa, snapshot_every; psi and the seed mask (the cap on steps is not part of it)."""
        params = {"params": asdict(self.params), "dkappa": self.dkappa, "grid": self.grid.to_dict(),
                  "snapshot_every": self.snapshot_every}
        return params, {"psi": self.solid.psi, "nw_seed_mask": self.seed}

    def prepare(self) -> PQSSimulation:
        """Fresh start: the initial interface (planar, or the seed mask) and its workspace."""
        phase = self.ladder.first_phase
        phi = initial_phi(self.solid, self.params, phase)
        self.state = PQSState(phi=phi, trap_kappa=np.full(phi.shape, np.inf), phase=phase)
        self.kept = {}
        self.work = start_workspace(self.state, self.solid, self.params, fresh=True)
        return self

    def restore(self) -> None:
        """Rebuild the workspace of a state loaded from a checkpoint."""
        self.work = start_workspace(self.state, self.solid, self.params, fresh=False)

    def load_snapshots(self, snaps: dict[str, dict[str, np.ndarray]]) -> None:
        """The snapshots ``phi_NNNN`` of a resumed run."""
        self.kept = {int(name.split("_")[1]): arrays["phi"] for name, arrays in snaps.items()}

    def snapshots(self, row: dict) -> dict[str, dict[str, np.ndarray]]:
        """``phi`` (float32) after every ``snapshot_every``-th step."""
        s = row["step"]
        if self.snapshot_every and s % self.snapshot_every == 0:
            return {f"phi_{s:04d}": {"phi": self.kept[s]}}
        return {}

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """Curvature and Sw of the last step."""
        return {"kappa": f"{row['curvature']:.3f}", "sw": f"{row['sw']:.3f}"}

    def step(self, value: tuple[float | None, str]) -> dict:
        """Run one curvature step ``(kappa, phase)`` of the ladder to steady state; return its row.

        ``kappa = None`` is the Eq. 3 step from the initial interface. A step of
        more than one rung (``max_stride > 1``) that is not quiet
        (:func:`quiet_step`) is undone and run as one rung instead; the row's
        iterations count both.
        """
        kappa, phase = value
        st, p = self.state, self.params
        wasted = 0
        if kappa is not None and st.kappa is not None and abs(kappa - st.kappa) > 1.5 * self.dkappa:
            saved = (st.phi.copy(), st.trap_kappa.copy(), st.breakthrough, st.entry_curvature, st.kappa, st.phase)
            row = self._relax_at(kappa, phase, give_up=p.jump_sw * self.solid.pore_volume)
            if row is not None and quiet_step(row, st.rows[-1], saved[1], st.trap_kappa, p.jump_sw):
                return self._keep(row)
            wasted = self.work_iterations
            st.phi, st.trap_kappa, st.breakthrough, st.entry_curvature, st.kappa, st.phase = saved
            kappa = st.kappa + (self.dkappa if phase == "drainage" else -self.dkappa)
        row = self._relax_at(kappa, phase)
        row["iterations"] += wasted
        return self._keep(row)

    def _relax_at(self, kappa: float | None, phase: str, give_up: float = np.inf) -> dict | None:
        """Relax the state at ``kappa`` (None: the Eq. 3 step) in ``phase``; the row, not yet kept.

        None when the step gave up (:func:`~poregas.levelset.relax.relax`'s ``give_up``, in cells);
        :attr:`work_iterations` holds its iterations either way.
        """
        st, p = self.state, self.params
        st.phase = phase
        if kappa is None:
            eq3 = compressible_model(st, self.solid, p)
            iters, conv, a = relax(self.work, st, self.solid, p, eq3[0], compressible=eq3)
            kappa = a / p.b
        else:
            iters, conv, _ = relax(self.work, st, self.solid, p, p.b * kappa, give_up=give_up)
        self.work_iterations = iters
        if self.work.gave_up:
            return None
        st.kappa = float(kappa)
        return self._measure(iters, conv)

    def _keep(self, row: dict) -> dict:
        """Append ``row`` to the curve and keep the snapshot it asks for."""
        st = self.state
        st.rows.append(row)
        s = row["step"]
        if self.snapshot_every and s % self.snapshot_every == 0:
            self.kept[s] = st.phi.astype(np.float32)
        return row

    def conclude(self) -> PQSResult:
        """Assemble the :class:`PQSResult`."""
        st = self.state
        return PQSResult.from_rows(st.rows, entry_curvature=st.entry_curvature, dx=self.dx, phi=st.phi,
                                   snapshots=self.kept, snapshot_every=self.snapshot_every)

    # ------------------------------------------------------------------ running
    def ladder_steps(self, max_steps: int | None = None) -> int | None:
        """Number of steps of the curvature ladder, or None when it ends at an event (breakthrough).

        Known when the ladder is finite (:meth:`CurvatureLadder.total`), capped at
        ``max_steps`` (default as in :meth:`run`). Imbibition may end earlier, when
        the non-wetting phase has left the sample.
        """
        return self.ladder.total(cap=max_steps or self.max_steps or DEFAULT_MAX_STEPS)

    def run(self, schedule=None, *, max_steps: int | None = None, progress: bool | None = None,
            checkpoint: str | Path | None = None) -> PQSSimulation:
        """Drive the run with :func:`poregas.driver.run`; returns self (see ``.result``).

        Parameters
        ----------
        schedule : CurvatureLadder, optional
            Default :attr:`ladder` (from the constructor's curvature options).
        max_steps : int, optional
            Cap on the number of steps (default: the constructor's, else 1000).
        progress : bool, optional
            tqdm bar over the steps (total: :meth:`ladder_steps`); default the constructor's.
        checkpoint : path, optional
            Checkpoint folder; default the constructor's ``checkpoint_dir``.

        While the numba kernels compile (the first run on a machine, 60-110 s)
        the bar says so. An interrupt (KeyboardInterrupt) propagates; the
        checkpoint of the last finished step is kept, so running again with the
        same folder resumes.
        """
        if max_steps is None:
            max_steps = self.max_steps or DEFAULT_MAX_STEPS
        if checkpoint is None:
            checkpoint = self.checkpoint_dir
        return super().run(self.ladder if schedule is None else schedule, max_steps=max_steps,
                           progress=self.progress if progress is None else progress, checkpoint=checkpoint)

    def iterate(self, schedule=None, *, max_steps: int | None = None,
                checkpoint: str | Path | None = None):
        """The rows of the run one by one (:func:`poregas.driver.iterate`), with :meth:`run`'s defaults.

        Each row is yielded after its checkpoint is written; nothing is concluded.
        """
        return super().iterate(self.ladder if schedule is None else schedule,
                               max_steps=max_steps or self.max_steps or DEFAULT_MAX_STEPS,
                               checkpoint=self.checkpoint_dir if checkpoint is None else checkpoint)

    def resumes(self) -> bool:
        """Does ``checkpoint_dir`` hold this run's checkpoint (so :meth:`run` resumes it)?

        Raises
        ------
        poregas.io.checkpoint.CheckpointMismatch
            If it holds the checkpoint of another run.
        """
        return self.checkpoint_dir is not None and self.checkpointer(self.checkpoint_dir).matches()

    def nw_connected_inside(self) -> bool:
        """Is any non-wetting phase connected to its source left inside the sample?"""
        nw = self.state.phi < 0
        lab, n = label_phase(nw, full_connectivity=False)
        ok = connected_to(lab, n, self.solid.nw_source)
        return bool((ok[lab] & nw & self.solid.interior & ~self.solid.fixed).any())

    def _measure(self, iters: int, converged: bool) -> dict:
        """The row of the step just relaxed: Sw, areas, components, events; marks breakthrough in the state."""
        p, dx, st, solid = self.params, self.dx, self.state, self.solid
        phi, psi = st.phi, solid.psi
        inner = solid.inner
        vw = float((volume_fraction(wetting_levelset(phi, psi), dx) * solid.interior).sum())
        sw = vw / solid.pore_volume if solid.pore_volume > 0 else float("nan")
        ff, fs = phase_areas(phi[inner], psi[inner], dx)
        n_w, n_n = self.work.counts
        events = []
        prev = st.rows[-1] if st.rows else None
        if prev is not None:
            dsw = sw - prev["sw"]
            if st.phase == "drainage" and -dsw > p.jump_sw:
                events.append("haines")
            if st.phase == "imbibition" and dsw > p.jump_sw:
                events.append("melrose")
            if st.phase == "imbibition" and n_n > prev["components_nw"]:
                events.append("snap-off")
        if not st.breakthrough and (phi[solid.break_layer] < 0).any():
            st.breakthrough = True
            # a drainage step that ran out of iterations with the front still advancing
            # would have reached the outlet at its own curvature: the entry is the first
            # step of that unbroken chain
            entry = float(st.kappa)
            for r in reversed(st.rows):
                if r["cycle"] != "drainage" or r["converged"]:
                    break
                entry = r["curvature"]
            st.entry_curvature = entry
            events.append("breakthrough")
        if not converged:
            events.append("unconverged")
        return {"step": len(st.rows), "curvature": float(st.kappa), "sw": sw,
                "area_fluid_fluid": ff, "area_fluid_solid": fs, "components_w": n_w,
                "components_nw": n_n, "event": "+".join(events), "cycle": st.phase,
                "iterations": int(iters), "converged": bool(converged)}


def quiet_step(row: dict, prev: dict, trap_before: np.ndarray, trap_after: np.ndarray, jump_sw: float) -> bool:
    """Is a step of several rungs as good as the rungs one by one: no event, Sw within ``jump_sw`` of the
    previous row and no water newly trapped (trapped water keeps the curvature it was cut off at)?

    In drainage Sw falls rung by rung, so a total change within ``jump_sw`` holds no Haines jump of a rung.
    Cost: one pass over ``trap_kappa``.
    """
    if row["event"] or abs(row["sw"] - prev["sw"]) > jump_sw:
        return False
    return bool(np.array_equal(np.isinf(trap_before), np.isinf(trap_after)))


def run_pqs(psi: np.ndarray, grid: Grid, *, max_steps: int | None = None, **kwargs) -> PQSResult:
    """Run a PQS drainage / imbibition schedule in one call; see :class:`PQSSimulation`.

    ``max_steps`` caps the number of steps (default 1000); the other keywords go to the constructor.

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
    return PQSSimulation(psi, grid, **kwargs).run(max_steps=max_steps).result
