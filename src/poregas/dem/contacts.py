"""The contacts of a DEM state as plain arrays: grain pairs, grain-wall contacts, intact and broken bonds.

These are what the fluid network (Eq. 6–9), the VTK writer and the
gas-injection fracture analysis read. Conventions: the pair ``(i, j)`` has
``i < j``; the normal points from ``i`` to ``j``; the normal force is
compression positive (negative only in a bond in tension); the shear force is
the tangential force on ``j`` (``i`` gets its opposite); the contact point lies
on the normal at ``r_i - overlap / 2`` from ``i``'s centre. A wall contact has
its grain, its face (a name of :data:`poregas.packing.box.FACES`), the normal
from the grain to the wall and the force the grain exerts on the wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..packing.box import face_names

__all__ = ["BrokenBonds", "Contacts", "broken_bonds", "contacts_of"]

_MODES = np.array(["", "tensile", "shear"])


@dataclass(frozen=True)
class Contacts:
    """Contacts of one state (grain pairs touching or bonded, and grain-wall contacts).

    Attributes
    ----------
    i, j : int64 (c,)
    point, normal, branch : float64 (c, d)
        Contact point, unit normal ``i -> j``, branch vector ``x_j - x_i`` (minimum image).
    overlap, normal_force : float64 (c,)
    shear_force : float64 (c, d)
        On ``j``.
    bonded : bool (c,)
        An intact bond holds the pair.
    wall_grain : int64 (w,)
    wall_face : str (w,)
    wall_point, wall_normal : float64 (w, d)
    wall_overlap, wall_normal_force : float64 (w,)
    wall_shear_force : float64 (w, d)
        On the wall.
    """

    i: np.ndarray
    j: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    branch: np.ndarray
    overlap: np.ndarray
    normal_force: np.ndarray
    shear_force: np.ndarray
    bonded: np.ndarray
    wall_grain: np.ndarray
    wall_face: np.ndarray
    wall_point: np.ndarray
    wall_normal: np.ndarray
    wall_overlap: np.ndarray
    wall_normal_force: np.ndarray
    wall_shear_force: np.ndarray

    @property
    def n(self) -> int:
        """Number of grain-grain contacts."""
        return int(self.i.size)

    def forces(self) -> np.ndarray:
        """Total force on ``j`` per pair: ``normal_force * normal + shear_force`` (c, d)."""
        return self.normal_force[:, None] * self.normal + self.shear_force

    def wall_forces(self) -> np.ndarray:
        """Total force on the wall per wall contact (w, d)."""
        return self.wall_normal_force[:, None] * self.wall_normal + self.wall_shear_force


@dataclass(frozen=True)
class BrokenBonds:
    """Bonds broken so far, in the order they broke (step, then bond index).

    Attributes
    ----------
    i, j : int64 (b,)
    step : int64 (b,)
        Time step at which the bond broke.
    time : float64 (b,)
    point : float64 (b, d)
        Contact point when it broke (the fracture's location).
    mode : str (b,)
        ``"tensile"`` or ``"shear"``.
    force : float64 (b,)
        The tensile normal force (resp. shear force magnitude) that broke it.
    """

    i: np.ndarray
    j: np.ndarray
    step: np.ndarray
    time: np.ndarray
    point: np.ndarray
    mode: np.ndarray
    force: np.ndarray

    @property
    def n(self) -> int:
        """Number of broken bonds."""
        return int(self.i.size)


def contacts_of(x, r, pint, pflt, bstate, wfs, wfn, wov, dim) -> Contacts:
    """The :class:`Contacts` of a state's arrays (see :mod:`poregas.dem._kernels` for their layout). O(n + m)."""
    d = dim
    bond = pint[:, 2]
    intact = np.zeros(len(pint), bool)
    has = bond >= 0
    intact[has] = bstate[bond[has], 0] == 1
    ov = pflt[:, 10]
    keep = (ov > 0) | intact
    i, j = pint[keep, 0], pint[keep, 1]
    nrm = pflt[keep, 3:3 + d]
    ovk = ov[keep]
    dist = r[i] + r[j] - ovk
    point = x[i] + (r[i] - 0.5 * ovk)[:, None] * nrm
    names = np.array(face_names(d))
    g, face = np.nonzero(wov > 0)
    k = face // 2
    side = face % 2
    wn = np.zeros((g.size, d))
    wn[np.arange(g.size), k] = np.where(side == 0, -1.0, 1.0)
    wov_k = wov[g, face]
    wpoint = x[g] + (r[g] - 0.5 * wov_k)[:, None] * wn
    return Contacts(
        i=i.copy(), j=j.copy(), point=point, normal=nrm.copy(), branch=dist[:, None] * nrm, overlap=ovk.copy(),
        normal_force=pflt[keep, 9].copy(), shear_force=pflt[keep, 0:d].copy(), bonded=intact[keep],
        wall_grain=g.astype(np.int64), wall_face=names[face] if g.size else np.array([], dtype=names.dtype),
        wall_point=wpoint, wall_normal=wn, wall_overlap=wov_k.copy(), wall_normal_force=wfn[g, face].copy(),
        wall_shear_force=wfs[g, face, 0:d].copy())


def broken_bonds(bij, bstate, bfloat, dim) -> BrokenBonds:
    """The :class:`BrokenBonds` of a state's bond arrays, in the order they broke. O(b log b)."""
    gone = np.flatnonzero(bstate[:, 0] == 0) if len(bstate) else np.zeros(0, np.int64)
    order = gone[np.lexsort((gone, bstate[gone, 1]))] if gone.size else gone
    return BrokenBonds(i=bij[order, 0].copy(), j=bij[order, 1].copy(), step=bstate[order, 1].copy(),
                       time=bfloat[order, 0].copy(), point=bfloat[order, 1:1 + dim].copy(),
                       mode=_MODES[bstate[order, 2]], force=bfloat[order, 4].copy())
