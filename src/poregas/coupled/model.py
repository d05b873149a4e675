"""PQS drainage coupled with grain displacement (the paper's steps 1-4) on the stepping driver.

:class:`CoupledPQS` is a :class:`~poregas.levelset.PQSSimulation` whose step,
after the PQS step has converged at its curvature, moves the grains
(:mod:`poregas.coupled.displacement`), rebuilds psi around the moved grains
only (:func:`~poregas.levelset.solid.grain_levelset_update`), keeps
``phi = max(phi, psi)`` and carries on from the current interface. The grain
centres are part of the state (:class:`CoupledState`), hence of the
checkpoint: a resumed run rebuilds psi from them and ends with the same bytes.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..levelset.grid import Grid
from ..levelset.pqs import PQSSimulation
from ..levelset.relax import start_workspace
from ..levelset.solid import grain_levelset, grain_levelset_update
from ..levelset.state import PQSState
from ..packing.packing import Packing
from .displacement import apply_moves, gas_forces
from .result import CoupledResult

__all__ = ["CoupledPQS", "CoupledState"]


@dataclass
class CoupledState(PQSState):
    """:class:`~poregas.levelset.state.PQSState` plus the grains.

    Attributes
    ----------
    positions : ndarray, shape (steps + 1, n, d)
        Grain centres while each step relaxed; the last entry is the current one.
    moved : ndarray of bool, shape (steps, n)
        Grains moved after each step.
    wetted : ndarray, shape (steps, n)
        Gas-wetted fraction r of each grain at each converged step.
    """

    positions: np.ndarray | None = None
    moved: np.ndarray | None = None
    wetted: np.ndarray | None = None


class CoupledPQS(PQSSimulation):
    """Drainage PQS with kinematic grain displacement after every converged step.

    Parameters
    ----------
    packing : Packing
        The grains (2-D disks or 3-D spheres; any box).
    grid : Grid
        The PQS grid (every axis a wall with reservoirs on the inlet / outlet faces, as in PQS).
    c_move : float
        C of s = 4 r (1 - r) C f, a length (0: stationary grains, the plain PQS run bit for bit).
    psi : ndarray, optional
        ``grain_levelset(packing, grid)`` when already built.
    min_ratio : float
        Step 4's overlap rule: no centre distance below ``min_ratio (r_i + r_j)`` (paper: 0.8).
    offset, n_points : optional
        Where the phase is read outside each grain and how many surface points
        (:func:`~poregas.coupled.displacement.gas_forces`).
    **pqs_options
        :class:`~poregas.levelset.PQSSimulation`'s keywords (faces, ladder, checkpoint_dir, ...);
        ``cycle`` must be "drainage".

    Notes
    -----
    Cost per step: the PQS step, the surface quadrature (about 4 points a cell
    of grain surface, multilinear interpolation), the overlap test (O(m n)
    for m moving grains) and, when a grain moved, the incremental psi, one
    pass over the grid for the pore volume and a fresh workspace (trapping
    labels), which a resumed run builds the same way.
    """

    name = "coupled-PQS"
    state_class = CoupledState

    def __init__(self, packing: Packing, grid: Grid, *, c_move: float, psi: np.ndarray | None = None,
                 min_ratio: float = 0.8, offset: float | None = None, n_points: int | None = None,
                 **pqs_options) -> None:
        if packing.dim != grid.dim:
            raise ValueError(f"coupled PQS: the packing is {packing.dim}-D but the grid is {grid.dim}-D")
        if not np.isfinite(c_move) or c_move < 0:
            raise ValueError(f"coupled PQS: c_move must be a finite number >= 0, got {c_move}")
        if pqs_options.get("cycle", "drainage") != "drainage":
            raise ValueError("coupled PQS: only cycle='drainage' moves grains (the paper's steps follow drainage steps)")
        if not 0 <= min_ratio < 2:
            raise ValueError(f"coupled PQS: min_ratio must be in [0, 2), got {min_ratio}")
        psi0 = grain_levelset(packing, grid) if psi is None else np.asarray(psi, float)
        super().__init__(psi0, grid, **pqs_options)
        self.packing0 = packing
        self.psi0 = self.solid.psi
        self.c_move = float(c_move)
        self.min_ratio = float(min_ratio)
        self.offset = offset
        self.n_points = n_points
        self.packing = packing

    def identity(self) -> tuple[dict, dict]:
        """The PQS identity (with the initial psi) plus C, the overlap ratio, the quadrature and the grains."""
        params, arrays = super().identity()
        params |= {"c_move": self.c_move, "min_ratio": self.min_ratio, "offset": self.offset,
                   "n_points": self.n_points, "box": self.packing0.box.to_dict()}
        arrays |= {"psi": self.psi0, "centers": np.asarray(self.packing0.centers), "radii": np.asarray(self.packing0.radii)}
        return params, arrays

    def prepare(self) -> CoupledPQS:
        """Fresh start: the PQS start with the grains at their initial positions."""
        if self.solid.psi is not self.psi0:
            self.solid.replace_psi(self.psi0)
        self.packing = self.packing0
        super().prepare()
        base = self.state
        n, d = self.packing0.n, self.packing0.dim
        self.state = CoupledState(**{k: getattr(base, k) for k in PQSState.__dataclass_fields__},
                                  positions=np.asarray(self.packing0.centers, float)[None].copy(),
                                  moved=np.zeros((0, n), bool), wetted=np.zeros((0, n)))
        return self

    def restore(self) -> None:
        """After a resume: psi from the saved grain positions (the full build, equal to the incremental), then the workspace."""
        x = np.asarray(self.state.positions[-1], float)
        self.packing = Packing(x, self.packing0.radii, self.packing0.box)
        if np.array_equal(x, self.packing0.centers):
            self.solid.replace_psi(self.psi0)
        else:
            self.solid.replace_psi(grain_levelset(self.packing, self.grid))
        super().restore()

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """Curvature, Sw and the grains moved after the last step."""
        return super().progress_postfix(row) | {"moved": str(row.get("grains_moved", 0))}

    def step(self, value) -> dict:
        """The PQS step at ``value`` (converged interface), then steps 1-4 and the psi / phi update; its row."""
        row = super().step(value)
        st = self.state
        x = np.asarray(st.positions[-1], float)
        forces = gas_forces(st.phi, self.grid, x, self.packing0.radii, self.c_move, offset=self.offset,
                            n_points=self.n_points)
        new, moved = apply_moves(x, self.packing0.radii, forces.displacement, self.packing0.box,
                                 min_ratio=self.min_ratio)
        if moved.any():
            new_pack = Packing(new, self.packing0.radii, self.packing0.box)
            new = np.asarray(new_pack.centers, float)
            psi = grain_levelset_update(self.solid.psi, self.packing, new_pack, moved, self.grid)
            self.solid.replace_psi(psi)
            np.maximum(st.phi, self.solid.psi, out=st.phi)
            self.packing = new_pack
            self.work = start_workspace(st, self.solid, self.params, fresh=False)
        st.positions = np.concatenate([st.positions, new[None]])
        st.moved = np.concatenate([st.moved, moved[None]])
        st.wetted = np.concatenate([st.wetted, forces.wetted_fraction[None]])
        row["grains_moved"] = int(moved.sum())
        row["max_displacement"] = float(np.linalg.norm(new - x, axis=1).max())
        return row

    def conclude(self) -> CoupledResult:
        """The :class:`CoupledResult`: the PQS result and the grain history."""
        res = super().conclude()
        st = self.state
        return CoupledResult(pqs=res, positions=st.positions.copy(), moved=st.moved.copy(),
                             wetted_fraction=st.wetted.copy(), radii=np.asarray(self.packing0.radii, float),
                             box=self.packing0.box, c_move=self.c_move, length_scale=self.packing0.mean_radius)
