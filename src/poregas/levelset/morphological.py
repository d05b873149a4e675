"""Morphological (inscribed-sphere) drainage on a PQS grid: the union of the balls that fit and reach the inlet.

At applied curvature ``kappa`` (the PQS convention, ``kappa = 1/r1 + 1/r2``,
``1/r`` in 2-D) the non-wetting phase occupies the union of the balls of radius
``r = (dim - 1) / kappa`` -- the sphere (disk) of that curvature -- whose centres
lie in the pore space at distance ``>= r`` from the grain surface (``-psi >= r``
at a cell centre) and are connected, through such centres, to the inlet layer
(Hilpert & Miller 2001; PoreSpy's ``simulations.drainage``). In 2-D with zero
contact angle this is the quasi-static drainage state itself (a meniscus is an
arc of radius r resting on two grains); in 3-D it is an inscribed-sphere bound:
it enters a throat at or above the PQS curvature (three touching spheres: 12.93
against Mayer-Stowe-Princen's 11.32; a slit of width w: 4/w against 2/w).

The grid, the solid and the reservoirs are those of a PQS run
(:class:`~poregas.levelset.domain.Solid`): the inlet layer is non-wetting, the
outlet layer wetting, Sw counts the cells off the two layers with PQS's
sub-cell volume fractions, breakthrough is non-wetting phase in PQS's
breakthrough layer. Wetting phase cut off from the outlet (from every open
face with ``open_faces``) is trapped as in PQS: its cells, and the cells
around them, keep their level set from then on, so a trapped cluster keeps its
volume and no ball is centred in it. Periodic axes of the grid other than the
flow axis wrap (balls and connectivity); PQS treats every axis as a wall.

The result is a :class:`~poregas.levelset.result.PQSResult` with a level set
``phi`` (the distance to the union of balls outside it, floored at psi), so a
run writes what a PQS run writes. Each level costs the balls of the centres
new at that level (numba, scan lines: a pore cell becomes a centre at most
once in a run, and a ball is written only on the sides of its centre with no
centre neighbour -- beyond one, every cell is nearer to that neighbour, so the
level set is the same bits as with whole balls; a centre amid centres writes
its own cell) out to 2.5 cells past their radius, or to half a cell with
``areas=False`` (all that Sw, trapping and breakthrough read: the same curve to
the bit); the volume pass over the x-slabs those balls reached; and the
trapping, without ``areas`` from the cells the balls took from the water
(:class:`~poregas.levelset.trapping.WaterForest`: only the water whose path
to the outlet ran through them is flooded again), with ``areas`` from a
labelling of the water, the interfacial areas and a labelling of the gas (the
components of each phase). A level with no new centre costs the measures only.

PoreSpy 3.2's ``simulations.drainage`` on the same image is this definition
when run with ``pc = 1/(dt - 1/2)`` (dt its distance to the nearest grain voxel
centre, so ``pc <= P`` is ``-psi >= 1/P`` voxels) and ``pc = inf`` on the outlet
layer: by default its balls are half a voxel larger than the pore they fit
(``pc = 2/dt``), and its invading phase may run along the outlet face and
re-enter the sample from there. What remains differs at the scale of a voxel:
PoreSpy dilates each centre by its own maximal ball (open, radius floor(dt)),
traps after the invasion through face neighbours, and counts voxel centres.
``benchmarks/bench_morphological.py`` compares the two curves and times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from poregas.driver import SteppingModel

from ._kernels.balls import (
    centre_sides,
    grow_connected,
    insert_balls,
    insert_balls_serial,
    wetting_cells,
)
from .domain import FACES, Solid
from .grid import Grid, as3d
from .ladder import CurvatureLadder
from .measures import phase_areas
from .memory import check_grid_memory
from .result import PQSResult
from .state import PQSParams
from .trapping import WaterForest

__all__ = [
    "MorphState",
    "MorphologicalDrainage",
    "ball_radius",
    "first_entry_curvature",
    "label_periodic",
    "run_morphological",
]


#: Grids of fewer cells run the balls and the volume pass on the calling thread: a level's work there is
#: a millisecond or less, and starting the threads costs more CPU than they save (bench_morphological).
PARALLEL_CELLS = 2**18


def ball_radius(kappa: float, dim: int) -> float:
    """The radius ``(dim - 1) / kappa`` of the ball (disk) of curvature ``kappa`` (sphere ``2/r``, disk ``1/r``)."""
    return (dim - 1) / kappa


def label_periodic(mask: np.ndarray, *, full_connectivity: bool,
                   periodic: tuple[bool, ...]) -> tuple[np.ndarray, int]:
    """Connected components of ``mask`` (face or all neighbours) with the ``periodic`` axes wrapped.

    The components of :func:`scipy.ndimage.label`, merged across each periodic
    axis (cell 0 neighbours cell n - 1, with the transverse offsets of the
    connectivity) and numbered again in order of first appearance.
    Cost: one labelling plus, per periodic axis, a pass over its two end slices.
    """
    structure = ndimage.generate_binary_structure(mask.ndim, mask.ndim if full_connectivity else 1)
    lab, n = ndimage.label(mask, structure=structure)
    if n == 0 or not any(periodic):
        return lab, n
    a_list, b_list = [], []
    for ax, wrap in enumerate(periodic):
        if not wrap or mask.shape[ax] < 2:
            continue
        lo, hi = np.take(lab, 0, axis=ax), np.take(lab, -1, axis=ax)
        others = [k for k in range(mask.ndim) if k != ax]
        offsets = [np.zeros(len(others), int)] if not full_connectivity else \
            [np.array(o) for o in np.ndindex(*(3,) * len(others))]
        for off in offsets:
            off = off - (1 if full_connectivity else 0)
            b = hi
            for t, (k, o) in enumerate(zip(others, off)):
                if o == 0:
                    continue
                b = np.roll(b, o, axis=t)
                if not periodic[k]:  # a wall axis: what rolled round has no neighbour
                    idx = [slice(None)] * b.ndim
                    idx[t] = slice(0, o) if o > 0 else slice(o, None)
                    b = b.copy()
                    b[tuple(idx)] = 0
            both = (lo > 0) & (b > 0)
            a_list.append(lo[both])
            b_list.append(b[both])
    a = np.concatenate(a_list) if a_list else np.zeros(0, int)
    b = np.concatenate(b_list) if b_list else np.zeros(0, int)
    if a.size == 0:
        return lab, n
    graph = coo_matrix((np.ones(a.size), (a, b)), shape=(n + 1, n + 1))
    _, comp = connected_components(graph, directed=False)
    # renumber: label 0 stays 0, components by their smallest old label
    roots = comp[1:]
    _, first = np.unique(roots, return_index=True)
    order = np.argsort(first)
    new_of_root = np.empty(order.size, np.int64)
    new_of_root[order] = np.arange(1, order.size + 1)
    uniq = np.unique(roots)
    table = np.zeros(n + 1, np.int64)
    table[1:] = new_of_root[np.searchsorted(uniq, roots)]
    return table[lab].astype(lab.dtype), int(order.size)


def first_entry_curvature(psi: np.ndarray, grid: Grid, inlet: str) -> float:
    """The curvature at which the first ball centred in the inlet layer fits: ``(dim - 1) / max(-psi)`` there.

    Raises
    ------
    ValueError
        If the inlet layer holds no pore cell.
    """
    ax, side = FACES[inlet]
    layer = np.take(psi, 0 if side == 0 else -1, axis=ax)
    if not (layer < 0).any():
        raise ValueError(f"morphological drainage: the inlet face {inlet} holds no pore cell")
    return (grid.dim - 1) / float(-layer.min())


@dataclass
class MorphState:
    """What a morphological run carries from level to level.

    Attributes
    ----------
    phi : ndarray
        Level set of the non-wetting phase (distance to the union of balls outside it, floored at psi).
    centred : ndarray of bool
        Cells whose ball is in ``phi``.
    trapped : ndarray of bool
        Wetting cells cut off from the outlet (no ball is centred there).
    frozen : ndarray of bool
        Cells whose ``phi`` no longer changes: the reservoir layers, the trapped cells and their neighbours.
    trap_kappa : ndarray
        The curvature at which each cell was trapped (inf where never).
    candidate : ndarray of bool
        Cells deep enough for the current ball (``-psi >= r``), off the outlet layer and not trapped.
    rows : list of dict
        The curve so far (:data:`~poregas.levelset.result.CURVE_COLUMNS`).
    n_candidates : int
        How many cells of the depth order have been made candidates.
    kappa, phase, entry_curvature, breakthrough
        As in :class:`~poregas.levelset.state.PQSState` (what :class:`CurvatureLadder` reads).
    """

    phi: np.ndarray
    centred: np.ndarray
    trapped: np.ndarray
    frozen: np.ndarray
    trap_kappa: np.ndarray
    candidate: np.ndarray
    rows: list[dict] = field(default_factory=list)
    n_candidates: int = 0
    kappa: float | None = None
    phase: str = "drainage"
    entry_curvature: float = float("nan")
    breakthrough: bool = False


class MorphologicalDrainage(SteppingModel):
    """Morphological drainage on the stepping driver: one curvature level a step (see the module notes).

    Parameters
    ----------
    psi : ndarray
        Grain level set on ``grid`` (psi > 0 in grains, a signed distance in the pore).
    grid : Grid
    inlet, outlet : str or None
        Faces as in :class:`~poregas.levelset.PQSSimulation` (``outlet=None`` needs ``open_faces``).
    open_faces : bool
        Wetting phase touching any face (of a wall axis) is connected (not trapped).
    curvature_start : float, optional
        First curvature; default the rung of ``dkappa`` at or below
        :func:`first_entry_curvature` (nothing enters before it).
    dkappa : float, optional
        Curvature increment (default ``0.02 / dx``, PQS's).
    kappa_max : float, optional
        Stop past this curvature; default at breakthrough.
    snapshot_every : int, optional
        Keep ``phi`` (float32) every this many steps and at the last one.
    periodic : sequence of bool, optional
        Axes that wrap; default the grid's periodic axes except the inlet's and outlet's.
    jump_sw : float
        A fall of Sw larger than this in one level is flagged ``haines`` (PQS's default 0.02).
    progress : bool
        tqdm bar over the levels.
    keep_before_entry : bool
        Keep ``(kappa, phi)`` of the last level before breakthrough (:attr:`before_entry`), for a PQS warm start.
    areas : bool
        Measure the interfacial areas (PQS's :func:`~poregas.levelset.phase_areas`) and count the
        components of each phase, the costliest part of a level; False writes NaN and -1 there, and
        ``phi`` is then a distance only within half a cell outside the non-wetting phase (the curve is
        the same bits).

    Notes
    -----
    Memory: the level set (8 bytes a cell), psi's 3-D view, six one-byte masks,
    and the labels (8 bytes a cell) with ``areas`` or the water forest (10 bytes
    a cell and 16 a pore cell) without: about 45 bytes a cell (twice the level
    set with ``keep_before_entry``).
    """

    name = "morphological"
    state_class = MorphState

    def __init__(self, psi: np.ndarray, grid: Grid, *, inlet: str = "x-", outlet: str | None = "x+",
                 open_faces: bool = False, curvature_start: float | None = None, dkappa: float | None = None,
                 kappa_max: float | None = None, snapshot_every: int | None = None,
                 periodic: tuple[bool, ...] | None = None, jump_sw: float = 0.02, progress: bool = False,
                 keep_before_entry: bool = False, areas: bool = True) -> None:
        check_grid_memory(grid.shape)
        psi = np.asarray(psi, dtype=float)
        if tuple(psi.shape) != tuple(grid.shape):
            raise ValueError(f"morphological drainage: psi has shape {psi.shape} but the grid is {grid.shape}")
        if not np.all(np.isfinite(psi)):
            raise ValueError("morphological drainage: psi contains NaN or inf")
        if not (psi < 0).any():
            raise ValueError("morphological drainage: psi has no pore cell (psi < 0)")
        if inlet not in FACES or FACES[inlet][0] >= grid.dim:
            raise ValueError(f"morphological drainage: inlet must be a face of the {grid.dim}-D grid "
                             f"({', '.join(f for f, (a, _) in FACES.items() if a < grid.dim)}), got {inlet!r}")
        if outlet is not None and (outlet not in FACES or FACES[outlet][0] >= grid.dim):
            raise ValueError(f"morphological drainage: outlet must be a face of the {grid.dim}-D grid or None, "
                             f"got {outlet!r}")
        if outlet is None and not open_faces:
            raise ValueError("morphological drainage: outlet=None needs open_faces=True")
        if outlet == inlet:
            raise ValueError("morphological drainage: inlet and outlet must be different faces")
        if dkappa is not None and not dkappa > 0:
            raise ValueError(f"morphological drainage: dkappa must be > 0, got {dkappa}")
        if curvature_start is not None and not curvature_start > 0:
            raise ValueError(f"morphological drainage: curvature_start must be > 0, got {curvature_start}")
        if kappa_max is not None and curvature_start is not None and kappa_max < curvature_start:
            raise ValueError(f"morphological drainage: kappa_max ({kappa_max:g}) is below curvature_start "
                             f"({curvature_start:g})")
        self.params = PQSParams(inlet=inlet, outlet=outlet, open_faces=open_faces, curvature_start=curvature_start,
                                dkappa=dkappa, kappa_max=kappa_max, jump_sw=jump_sw)
        self.grid = grid
        self.dx = grid.dx
        self.solid = Solid(psi, grid, self.params)
        self.dkappa = float(dkappa) if dkappa is not None else 0.02 / grid.dx
        if curvature_start is None:
            k0 = first_entry_curvature(psi, grid, inlet)
            curvature_start = max(1, int(np.floor(k0 / self.dkappa * (1 + 1e-12)))) * self.dkappa
        self.curvature_start = float(curvature_start)
        self.ladder = CurvatureLadder(self.curvature_start, self.dkappa, kappa_max, 0.0, "drainage")
        flow = {FACES[f][0] for f in (inlet, outlet) if f is not None}
        if periodic is None:
            periodic = tuple(bool(p) and ax not in flow for ax, p in enumerate(grid.periodic))
        periodic = tuple(bool(p) for p in periodic)
        if len(periodic) != grid.dim:
            raise ValueError(f"morphological drainage: periodic needs {grid.dim} flags, got {len(periodic)}")
        self.periodic = periodic
        self.snapshot_every = snapshot_every
        self.progress = progress
        self.keep_before_entry = keep_before_entry
        self.before_entry: tuple[float, np.ndarray] | None = None
        self.areas = bool(areas)
        # balls are written out to this many cells past their radius: what the areas' stencils read, or what
        # Sw, trapping and breakthrough read (a cell's volume fraction depends on phi only where phi < dx/2)
        self.band = 2.5 if self.areas else 0.5
        self.kept: dict[int, np.ndarray] = {}
        self._derive()

    def _derive(self) -> None:
        """Arrays derived from psi and the faces (never saved)."""
        solid = self.solid
        self.pore = self.solid.psi < 0
        # ball centres may sit in the pore off the outlet layer; deepest first (ties in index order)
        eligible = np.flatnonzero((self.pore & ~solid.outlet_layer).ravel())
        depth = -solid.psi.ravel()[eligible]
        order = np.argsort(-depth, kind="stable")
        self.order = eligible[order].astype(np.int64)
        self.neg_depth = -depth[order]
        self.inlet_u8 = solid.inlet_layer.ravel().view(np.uint8)
        self.shape3 = np.array(as3d(solid.psi).shape, np.int64)
        # the wetting phase escapes through the outlet layer, or with open faces through any face of a wall axis
        w_source = solid.outlet_layer.copy()
        if self.params.open_faces:
            from .domain import face_mask
            for f, (ax, _) in FACES.items():
                if ax < self.grid.dim and not self.periodic[ax]:
                    w_source |= face_mask(self.grid, f)
        self.w_source = w_source
        self.periodic3 = np.array(list(self.periodic) + [False] * (3 - self.grid.dim), np.uint8)
        self._forest: WaterForest | None = None  # the water connected to w_source, grown at the first level
        self._frozen_idx = np.zeros(0, np.int64)  # the frozen cells and their level set (set by restore)
        self._frozen_phi = np.zeros(0)
        self.parallel = self.pore.size >= PARALLEL_CELLS
        # the volume pass sums the x-slabs of the inner cells again only where balls were written
        self._inner_x = np.arange(self.shape3[0])[(solid.inner + (slice(None),) * 3)[0]]

    # ---------------------------------------------------------- the driver's hooks
    def identity(self) -> tuple[dict, dict[str, np.ndarray | None]]:
        """Faces, ladder, grid and psi."""
        params = {"method": "morphological", "inlet": self.params.inlet, "outlet": self.params.outlet,
                  "open_faces": self.params.open_faces, "curvature_start": self.curvature_start,
                  "dkappa": self.dkappa, "kappa_max": self.params.kappa_max, "grid": self.grid.to_dict(),
                  "periodic": list(self.periodic), "snapshot_every": self.snapshot_every,
                  "jump_sw": self.params.jump_sw}
        return params, {"psi": self.solid.psi}

    def prepare(self) -> MorphologicalDrainage:
        """Fresh start: the inlet layer non-wetting, every other pore cell wetting."""
        solid, grid = self.solid, self.grid
        ax, side = FACES[self.params.inlet]
        x = grid.axes()[ax] - grid.origin[ax]
        dist = x if side == 0 else grid.lengths[ax] - x
        shape = [1] * grid.dim
        shape[ax] = -1
        plane = (dist - grid.dx).reshape(shape)  # < 0 in the inlet layer only
        phi = np.maximum(np.broadcast_to(plane, grid.shape), solid.psi)
        phi[solid.outlet_layer] = np.maximum(phi[solid.outlet_layer], 0.5 * grid.dx)
        z = np.zeros(grid.shape, bool)
        self.state = MorphState(phi=np.ascontiguousarray(phi), centred=z.copy(), trapped=z.copy(),
                                frozen=solid.fixed.copy(), trap_kappa=np.full(grid.shape, np.inf),
                                candidate=z.copy())
        self.kept = {}
        self.before_entry = None
        self.restore()
        return self

    def restore(self) -> None:
        """The workspaces derived from the state: the frozen cells' level set, the water forest (grown anew)."""
        self._frozen_idx = np.flatnonzero(self.state.frozen)
        self._frozen_phi = self.state.phi.ravel()[self._frozen_idx]
        self._forest = None
        self._lost = np.zeros(self.pore.size, np.uint8)  # cells the balls took from water to gas (for the forest)
        self._slabs = np.zeros(self._inner_x.size)
        self._touched = np.ones(self._inner_x.size, np.uint8)

    def _touch(self, x: np.ndarray, reach: int) -> None:
        """Flag for the volume pass the x-slabs within ``reach`` cells of the x indices ``x`` (the balls' rows)."""
        nx = int(self.shape3[0])
        rows = (np.unique(x)[:, None] + np.arange(-reach, reach + 1)).ravel()
        rows = rows % nx if self.periodic3[0] else rows[(rows >= 0) & (rows < nx)]
        full = np.zeros(nx, bool)
        full[rows] = True
        self._touched |= full[self._inner_x].view(np.uint8)

    def _freeze(self, cells: np.ndarray) -> None:
        """Freeze ``cells`` (linear indices, repeats allowed): their level set is kept as it is from now on."""
        flat = self.state.frozen.ravel()
        cells = np.unique(cells)
        cells = cells[~flat[cells]]
        flat[cells] = True
        self._frozen_idx = np.concatenate([self._frozen_idx, cells])
        self._frozen_phi = np.concatenate([self._frozen_phi, self.state.phi.ravel()[cells]])

    def snapshots(self, row: dict) -> dict[str, dict[str, np.ndarray]]:
        """``phi`` (float32) after every ``snapshot_every``-th step."""
        s = row["step"]
        if self.snapshot_every and s % self.snapshot_every == 0:
            return {f"phi_{s:04d}": {"phi": self.kept[s]}}
        return {}

    def load_snapshots(self, snaps: dict[str, dict[str, np.ndarray]]) -> None:
        """The snapshots ``phi_NNNN`` of a resumed run."""
        self.kept = {int(name.split("_")[1]): arrays["phi"] for name, arrays in snaps.items()}

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """Curvature and Sw of the last level."""
        return {"kappa": f"{row['curvature']:.3f}", "sw": f"{row['sw']:.3f}"}

    def nw_connected_inside(self) -> bool:
        """Drainage only: the ladder never asks (no imbibition)."""
        return False

    def step(self, value: tuple[float | None, str]) -> dict:
        """The drainage state at curvature ``kappa``: new balls, then trapping; returns the level's row."""
        kappa, phase = value
        if kappa is None or phase != "drainage":
            raise ValueError("morphological drainage: the ladder must give drainage curvatures")
        st, dim = self.state, self.grid.dim
        if self.keep_before_entry and not st.breakthrough and st.kappa is not None:
            self.before_entry = (st.kappa, st.phi.copy())
        r = ball_radius(float(kappa), dim)
        st.kappa = float(kappa)
        # ball centres: pore cells at least r from the grain surface (new ones from the depth order), off the
        # outlet layer and the trapped water, connected through face neighbours to the inlet layer
        top = int(np.searchsorted(self.neg_depth, -r, side="right"))
        starts = self.order[st.n_candidates:top]
        st.n_candidates = max(top, st.n_candidates)
        cand = st.candidate.ravel()
        cand[starts] = ~st.trapped.ravel()[starts]
        out = np.empty(max(1, int(np.count_nonzero(cand)) - int(np.count_nonzero(st.centred))), np.int64)
        n = grow_connected(st.centred.ravel().view(np.uint8), cand.view(np.uint8), self.inlet_u8,
                           np.sort(starts), self.shape3, self.periodic3, out)
        if n:
            new = np.sort(out[:n])
            sides = centre_sides(st.centred.ravel().view(np.uint8), new, self.shape3, self.periodic3)
            idx = np.column_stack(np.unravel_index(new, tuple(self.shape3))).astype(np.int64)
            first = np.searchsorted(idx[:, 0], np.arange(self.shape3[0] + 1)).astype(np.int64)
            balls = insert_balls if self.parallel else insert_balls_serial
            balls(as3d(st.phi), self.solid.psi3, idx, sides, first, r, r + self.band * self.dx, self.dx,
                  self.periodic3, self._lost)
            st.phi.ravel()[self._frozen_idx] = self._frozen_phi  # the balls write every cell; frozen ones go back
            self._touch(idx[:, 0], int(np.floor((r + self.band * self.dx) / self.dx)))
        # no new ball: phi, and so the trapping and the wetting components, are those of the last level
        n_w = self._trap(st) if n or not st.rows else st.rows[-1]["components_w"]
        return self._row(n_w)

    def _trap(self, st: MorphState) -> int:
        """Freeze the water cut off from the outlet; returns the number of wetting components (-1 without areas).

        With ``areas`` the water is labelled (the count is wanted) and the cut components read off the labels;
        without, the :class:`~poregas.levelset.trapping.WaterForest` of the water finds them from what the
        water lost since the last level (the same cells, tested).
        """
        flat = st.trapped.ravel()
        n_w = -1
        if self.areas:
            water = (st.phi >= 0) & self.pore  # trapped clusters too: each its own component (frozen around it)
            lab, n_w = label_periodic(water, full_connectivity=True, periodic=self.periodic)
            ok = np.zeros(n_w + 1, bool)
            ok[np.unique(lab[self.w_source & (lab > 0)])] = True
            cut = np.flatnonzero((water & ~ok[lab] & ~st.trapped).ravel())
        else:
            if self._forest is None:
                self._forest = WaterForest(self.pore & ~st.trapped, self.w_source, periodic=self.periodic)
            changed = np.flatnonzero(self._lost.view(bool))
            self._lost[changed] = 0
            cut = self._forest.cut(st.phi, changed)
        if cut.size:
            flat[cut] = True
            st.candidate.ravel()[cut] = False
            st.trap_kappa.ravel()[cut] = st.kappa
            self._freeze(_dilate(cut, st.frozen.shape, self.periodic))
        return n_w

    def _row(self, n_w: int) -> dict:
        """The level's row: Sw, areas, components, events (PQS's measures); marks breakthrough."""
        st, solid, dx = self.state, self.solid, self.dx
        phi, psi = st.phi, solid.psi
        inner = solid.inner
        inner3 = inner + (slice(None),) * (3 - self.grid.dim)
        vw = wetting_cells(as3d(phi)[inner3], solid.psi3[inner3], dx, self._slabs, self._touched, self.parallel)
        sw = vw / solid.pore_volume if solid.pore_volume > 0 else float("nan")
        if self.areas:
            ff, fs = phase_areas(phi[inner], psi[inner], dx)
            n_n = label_periodic(phi < 0, full_connectivity=False, periodic=self.periodic)[1]
        else:
            ff = fs = float("nan")
            n_n = -1
        events = []
        prev = st.rows[-1] if st.rows else None
        if prev is not None and prev["sw"] - sw > self.params.jump_sw:
            events.append("haines")
        if not st.breakthrough and (phi[solid.break_layer] < 0).any():
            st.breakthrough = True
            st.entry_curvature = float(st.kappa)
            events.append("breakthrough")
        row = {"step": len(st.rows), "curvature": float(st.kappa), "sw": sw, "area_fluid_fluid": ff,
               "area_fluid_solid": fs, "components_w": n_w, "components_nw": int(n_n), "event": "+".join(events),
               "cycle": "drainage", "iterations": 0, "converged": True}
        st.rows.append(row)
        s = row["step"]
        if self.snapshot_every and s % self.snapshot_every == 0:
            self.kept[s] = phi.astype(np.float32)
        return row

    def conclude(self) -> PQSResult:
        """The :class:`PQSResult` of the levels run (iterations 0, every level converged)."""
        st = self.state
        return PQSResult.from_rows(st.rows, entry_curvature=st.entry_curvature, dx=self.dx, phi=st.phi,
                                   snapshots=self.kept, snapshot_every=self.snapshot_every)

    # ------------------------------------------------------------------ running
    def ladder_steps(self, max_steps: int | None = None) -> int | None:
        """Number of levels when the ladder is finite (capped at ``max_steps``), else None."""
        return self.ladder.total(cap=max_steps)

    def resumes(self) -> bool:
        """False: a morphological run is not checkpointed (a whole curve takes seconds); it starts afresh."""
        return False

    def run(self, schedule=None, *, max_steps: int | None = None, progress: bool | None = None,
            checkpoint: str | Path | None = None) -> MorphologicalDrainage:
        """Drive the levels with :func:`poregas.driver.run` (no checkpoint unless given); returns self."""
        return super().run(self.ladder if schedule is None else schedule, max_steps=max_steps or 1000,
                           progress=self.progress if progress is None else progress, checkpoint=checkpoint)


def _dilate(cells: np.ndarray, shape: tuple[int, ...], periodic: tuple[bool, ...]) -> np.ndarray:
    """Linear indices of ``cells`` and their neighbours (all of them), wrapping the periodic axes.

    Cost: 3^d index computations per cell (a cell may appear more than once).
    """
    where = np.unravel_index(cells, shape)
    modes = tuple("wrap" if p else "clip" for p in periodic)  # clipped: the cell itself, already in its block
    return np.concatenate([np.ravel_multi_index(tuple(w + o - 1 for w, o in zip(where, off)), shape, mode=modes)
                           for off in np.ndindex(*(3,) * len(shape))])


def run_morphological(psi: np.ndarray, grid: Grid, *, max_steps: int | None = None, **kwargs) -> PQSResult:
    """Morphological drainage in one call (see :class:`MorphologicalDrainage`); returns a :class:`PQSResult`.

    Examples
    --------
    A 2-D slit 11 cells wide is entered once the disk of radius 5.5 cells fits, at kappa = 2/11 = 0.1818
    (the first rung above it, 0.185, here); the disks centred on the middle row leave a sliver of
    ``5.5 - 1/0.185`` cells of water along each wall:

    >>> from poregas.levelset.solid import image_levelset
    >>> img = np.ones((30, 15), bool); img[:, 2:13] = False
    >>> res = run_morphological(image_levelset(img), Grid(img.shape, 1.0), curvature_start=0.17, dkappa=0.005)
    >>> round(res.entry_curvature, 3), round(float(res.curve["sw"][-1]), 6), round(2 * (5.5 - 1 / 0.185) / 11, 6)
    (0.185, 0.017199, 0.017199)
    """
    return MorphologicalDrainage(psi, grid, **kwargs).run(max_steps=max_steps).result
