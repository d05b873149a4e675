"""The solid of a PQS run: grain level set psi, pore volume and the face masks of the reservoirs.

A :class:`Solid` is replaceable: :meth:`Solid.replace_psi` swaps in the level
set of moved grains (the coupled PQS moves grains between steps) and updates
everything derived from psi.
"""

from __future__ import annotations

import numpy as np

from ..packing.box import FACES
from .grid import Grid, as3d
from .measures import volume_fraction
from .state import PQSParams



def min_cells_along_flow(inlet_depth: float = 3.0) -> int:
    """Fewest cells from inlet to outlet a run needs: the two reservoir layers, the initial interface
    ``inlet_depth`` cells in, one free cell and the breakthrough layer ``inlet_depth`` cells before the outlet."""
    return 2 * int(np.ceil(inlet_depth)) + 2


def check_flow_length(grid: Grid, p: PQSParams) -> None:
    """Refuse a grid too short along the inlet's axis for the interface, the stencil and the reservoirs."""
    if p.inlet is None:
        return
    ax = FACES[p.inlet][0]
    need = min_cells_along_flow(p.inlet_depth)
    if grid.shape[ax] < need:
        raise ValueError(f"PQS: the grid has {grid.shape[ax]} cells along {'xyz'[ax]} (inlet {p.inlet}); at least "
                         f"{need} are needed (reservoir layers, the interface {p.inlet_depth:g} cells in and the "
                         f"breakthrough layer {p.inlet_depth:g} cells before the far face)")


def face_mask(grid: Grid, face: str) -> np.ndarray:
    """Boolean mask of the layer of cells on ``face``."""
    ax, side = FACES[face]
    m = np.zeros(grid.shape, dtype=bool)
    idx = [slice(None)] * grid.dim
    idx[ax] = 0 if side == 0 else -1
    m[tuple(idx)] = True
    return m


class Solid:
    """Grains and boundaries of a PQS run.

    Parameters
    ----------
    psi : ndarray
        Grain level set (``psi > 0`` in grains), float, on ``grid``.
    grid : Grid
    params : PQSParams
        Its ``inlet``, ``outlet``, ``open_faces`` and ``inlet_depth`` place the layers.
    seed : ndarray of bool, optional
        Initial non-wetting region; the fixed reservoir when ``params.inlet`` is None.

    Attributes
    ----------
    psi, psi3 : ndarray
        psi and its C-contiguous 3-D view (for the kernels).
    pore_volume : float
        Pore cells (volume fractions) outside the reservoir layers.
    inlet_layer, outlet_layer, fixed, nw_source, w_source, break_layer, interior : ndarray of bool
        The non-wetting / wetting reservoir layers, the cells never evolved, where
        each phase counts as connected, the breakthrough layer and the cells off
        the reservoir layers.
    inner : tuple of slice
        The grid without the reservoir layers (for interface areas).

    Memory: eight boolean masks (8 bytes a cell) and psi3 (8 bytes a cell when psi is not contiguous).
    """

    def __init__(self, psi: np.ndarray, grid: Grid, params: PQSParams, seed: np.ndarray | None = None) -> None:
        self.grid = grid
        self.params = params
        self.seed = seed
        self._faces()
        self.replace_psi(psi)

    def replace_psi(self, psi: np.ndarray) -> None:
        """Use the grain level set ``psi`` (same shape) from now on; updates ``psi3`` and ``pore_volume``.

        Cost: one pass over the grid.
        """
        psi = np.asarray(psi, dtype=float)
        if tuple(psi.shape) != tuple(self.grid.shape):
            raise ValueError(f"PQS: psi has shape {psi.shape} but the grid is {self.grid.shape}")
        self.psi = psi
        self.psi3 = np.ascontiguousarray(as3d(psi))
        self.pore_volume = float((volume_fraction(self.psi, self.grid.dx) * self.interior).sum())

    @property
    def wetting_face(self) -> str | None:
        """The face of the wetting layer: the outlet, or with open faces and no outlet the face opposite the inlet."""
        p = self.params
        if p.outlet is None and p.open_faces and p.inlet:
            return p.inlet[0] + ("+" if p.inlet[1] == "-" else "-")
        return p.outlet

    def _faces(self) -> None:
        p, grid, shape = self.params, self.grid, self.grid.shape
        self.inlet_layer = face_mask(grid, p.inlet) if p.inlet else np.zeros(shape, bool)
        w_face = self.wetting_face
        self.outlet_layer = face_mask(grid, w_face) if w_face else np.zeros(shape, bool)
        fixed = self.inlet_layer | self.outlet_layer
        if p.inlet is None:
            fixed |= self.seed
        self.fixed = fixed
        all_faces = np.zeros(shape, bool)
        for f, (ax, _) in FACES.items():
            if ax < grid.dim:
                all_faces |= face_mask(grid, f)
        self.nw_source = all_faces if p.open_faces else (self.inlet_layer if p.inlet else self.seed)
        self.w_source = all_faces if p.open_faces else self.outlet_layer
        # breakthrough layer: inlet_depth cells in from the outlet (or from the face opposite the inlet)
        ax, side = FACES[w_face or "x+"]
        depth = min(int(round(p.inlet_depth)), shape[ax] - 1)
        idx = [slice(None)] * grid.dim
        idx[ax] = depth if side == 0 else shape[ax] - 1 - depth
        self.break_layer = np.zeros(shape, bool)
        self.break_layer[tuple(idx)] = True
        inner = [slice(None)] * grid.dim
        for face in (p.inlet, w_face):
            if face is not None:
                ax, side = FACES[face]
                lo, hi = inner[ax].start, inner[ax].stop
                inner[ax] = slice(1, hi) if side == 0 else slice(lo, -1)
        self.inner = tuple(inner)
        self.interior = ~(self.inlet_layer | self.outlet_layer)
