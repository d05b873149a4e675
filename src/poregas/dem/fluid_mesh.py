"""Fluid domains of a grain assembly: the periodic Delaunay cells of the grain centres and the throats between them.

A fluid domain is a Delaunay cell (triangle of disk centres in 2D, tetrahedron
of sphere centres in 3D) of the periodic tessellation of
:func:`poregas.network.tessellation.periodic_cells`; two domains sharing a
face (an edge in 2D) are joined by a throat
(:func:`poregas.network.topology.periodic_faces`). The mesh keeps only the
topology (grain indices and integer image shifts of each cell's vertices and
of each throat's face), so the geometry follows the grains as they move:
:meth:`FluidMesh.positions` rebuilds the vertex positions from the current
centres and box lengths, unwrapping grains that crossed a periodic face since
the build.

A periodic axis may be *sealed* for the fluid (``sealed_axis``): the throats
crossing the cell's face on that axis are removed, so the fluid sample has
two faces (``"y-"`` and ``"y+"`` for axis 1) while the grains stay periodic.
The domains that lost such a throat touch the face: those below the top face
(``"<axis>+"``) and those above the bottom face (``"<axis>-"``). A face's
domains can then be held at a prescribed pressure; a face without one is
impermeable.

Walled samples: a box with rigid walls on one axis k (the DEM's walls, the
other axes periodic) gets its fluid domains closed against the walls. Ghost
vertices of radius 0 are laid on the lower wall plane (a row in 2D, a
triangular lattice in 3D, spacing at most the smallest grain radius), and the
tessellation is taken periodic on axis k with period the wall distance, so
the ghosts' images lie on the upper wall. Consecutive ghosts are then joined
by Delaunay faces (a grain centre is at least about one radius from a wall,
farther than half the spacing), which no other face can cross: the faces
whose vertices are all ghosts are the wall, removed as throats, and the
domains on them (``wall_faces``) are closed against it, their pore volume
taken from the wall plane. Ghosts (indices ``n_grains`` and up) carry no
grain surface (radius 0), so the sector and open areas of every face are
right; the positions of the ghosts follow the walls
(:meth:`FluidMesh.points`). The wall faces of each wall are that face's
domains (``face_domains["y-"]``, ``["y+"]`` in 2D), held at a prescribed
pressure for a drained wall, else the wall is impermeable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..network import geometry
from ..network.tessellation import face_vertices, periodic_cells
from ..network.topology import periodic_faces
from ..packing.box import Box
from . import _kernels_fluid

__all__ = ["FluidMesh", "ThroatFaces", "build_fluid_mesh", "pore_volumes", "signed_volumes", "throat_gaps",
           "wall_ghosts"]

AXES = "xyz"


@dataclass(frozen=True)
class ThroatFaces:
    """What the throats' faces are made of, fixed for a mesh (:attr:`FluidMesh.throat_faces`).

    Attributes
    ----------
    local : ndarray of int64 (M, d)
        Local vertex indices, in domain ``throat_conns[:, 0]``, of each throat's face.
    grains : ndarray of int64 (M, d)
        Grain (vertex) of each face vertex.
    real : ndarray of bool (M, d)
        True for a real grain, False for a wall ghost (all True when unwalled).
    count : ndarray of float64 (M,)
        Real grains on each face (>= 1): the face's throat drag is shared by them.
    """

    local: np.ndarray
    grains: np.ndarray
    real: np.ndarray
    count: np.ndarray


@dataclass
class FluidMesh:
    """Topology of the fluid domains (plain arrays; geometry from :meth:`positions`).

    Attributes
    ----------
    cell_grains : ndarray of int64 (T, d + 1)
        Grain of each domain vertex.
    cell_shifts : ndarray of int64 (T, d + 1, d)
        Image of each vertex in the domain's frame.
    throat_conns : ndarray of int64 (M, 2)
        Domains joined by each throat; the second seen from the first in image ``throat_shift``.
    throat_shift : ndarray of int64 (M, d)
    throat_local : ndarray of int64 (M,)
        Local index j of the face of ``throat_conns[:, 0]`` the throat is (the face opposite vertex j).
    x_build : ndarray (N, d)
        Grain centres at the build, for unwrapping later positions.
    orientation : ndarray (T,)
        Sign of each domain's signed volume at the build (an inverted domain changes it).
    face_domains : dict str -> ndarray of int64
        Domains touching each sealed face (``"y-"``, ``"y+"``); empty when nothing is sealed.
    sealed_axis : int
        The sealed axis (the wall axis of a walled sample), or -1.
    n_grains : int
        Real grains N of a walled mesh (vertex indices N and up are wall ghosts); -1 when unwalled.
    wall_axis : int
        Axis of the walls, or -1.
    ghost_frac : ndarray (G, d), optional
        Ghost positions on the lower wall as fractions of the lateral lengths (0 on the wall axis).
    wall_faces : ndarray of int64 (F, 3), optional
        ``(domain, local face, side)`` of every domain face lying on a wall (side 0 lower, 1 upper).
    """

    cell_grains: np.ndarray
    cell_shifts: np.ndarray
    throat_conns: np.ndarray
    throat_shift: np.ndarray
    throat_local: np.ndarray
    x_build: np.ndarray
    orientation: np.ndarray
    face_domains: dict
    sealed_axis: int = -1
    n_grains: int = -1
    wall_axis: int = -1
    ghost_frac: np.ndarray | None = None
    wall_faces: np.ndarray | None = None

    @property
    def walled(self) -> bool:
        """True when the domains are closed against walls on ``wall_axis``."""
        return self.wall_axis >= 0

    def points(self, x: np.ndarray, r: np.ndarray, lengths: np.ndarray, origin: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        """Grain centres and radii with the wall ghosts appended (at the lower wall ``origin[wall_axis]``).

        What :meth:`positions` and the geometry take for a walled mesh; ``(x, r)`` unchanged when unwalled.
        O(N + G).
        """
        if not self.walled:
            return x, r
        g = origin + self.ghost_frac * lengths
        g[:, self.wall_axis] = origin[self.wall_axis]
        return np.concatenate([x, g]), np.concatenate([r, np.zeros(len(g))])

    def wall_force(self, pos: np.ndarray, pressure: np.ndarray) -> np.ndarray:
        """Normal force (2,) of the fluid on the lower and upper wall, pushing each outward (positive).

        ``sum p A`` over the domain faces on the wall (a face's whole area: ghosts have no grain on it);
        2D per unit thickness. O(F).
        """
        out = np.zeros(2)
        if not self.walled or not len(self.wall_faces):
            return out
        dom, loc, side = self.wall_faces.T
        face = pos[dom[:, None], face_vertices(self.dim)[loc]]
        if self.dim == 2:
            area = np.linalg.norm(face[:, 1] - face[:, 0], axis=1)
        else:
            area = 0.5 * np.linalg.norm(np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0]), axis=1)
        return np.bincount(side, weights=pressure[dom] * area, minlength=2)

    @property
    def dim(self) -> int:
        """Dimension d (2 or 3)."""
        return int(self.cell_shifts.shape[2])

    @property
    def n_domains(self) -> int:
        """Number of fluid domains T."""
        return len(self.cell_grains)

    @property
    def n_throats(self) -> int:
        """Number of throats M (sealed ones removed)."""
        return len(self.throat_conns)

    def positions(self, x: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Vertex positions (T, d + 1, d) of every domain for grain centres ``x`` in a cell of ``lengths``.

        Grains that crossed a periodic face since the build (by less than half
        a cell) are unwrapped. O(T d^2).
        """
        wrap = np.rint((self.x_build - x) / lengths).astype(np.int64)
        return x[self.cell_grains] + (self.cell_shifts + wrap[self.cell_grains]) * lengths

    @cached_property
    def throat_faces(self) -> ThroatFaces:
        """The throats' face vertices, grains and real-grain masks; computed once per mesh, O(M d).

        The mesh's arrays are not to be modified after this is first read (a new topology is a new mesh).

        Raises
        ------
        ValueError
            A throat's face has only wall ghosts (a wall face left as a throat).
        """
        local = np.ascontiguousarray(face_vertices(self.dim)[self.throat_local])
        grains = np.ascontiguousarray(self.cell_grains[self.throat_conns[:, 0][:, None], local])
        real = grains < self.n_grains if self.walled else np.ones(grains.shape, bool)
        count = real.sum(axis=1).astype(np.float64)
        if np.any(count == 0):
            raise ValueError("FluidMesh: a throat's face has no real grain (a wall face left as a throat)")
        return ThroatFaces(local=local, grains=grains, real=real, count=count)

    def face_points(self, pos: np.ndarray) -> np.ndarray:
        """Vertex positions (M, d, d) of each throat's face, in the frame of ``throat_conns[:, 0]``."""
        local = face_vertices(self.dim)[self.throat_local]
        return pos[self.throat_conns[:, 0][:, None], local]

    def face_grains(self) -> np.ndarray:
        """Grains (M, d) of each throat's face."""
        local = face_vertices(self.dim)[self.throat_local]
        return self.cell_grains[self.throat_conns[:, 0][:, None], local]

    def domain_grains_count(self, n_grains: int) -> np.ndarray:
        """Number of domains each grain is a vertex of (n_grains,)."""
        return np.bincount(self.cell_grains.ravel(), minlength=n_grains)


def signed_volumes(pos: np.ndarray) -> np.ndarray:
    """Signed volume (area in 2D) of d-simplices ``pos`` (T, d + 1, d): ``det(edges) / d!``."""
    e = pos[:, 1:] - pos[:, :1]
    return np.linalg.det(e) / (2.0 if pos.shape[2] == 2 else 6.0)


def _throat_local(pore_throats: np.ndarray, conns: np.ndarray) -> np.ndarray:
    """Local face index of each throat in its first domain (the first j with ``pore_throats[a, j] == t``)."""
    m = len(conns)
    local = np.full(m, -1, np.int64)
    rows = pore_throats[conns[:, 0]]  # (M, d + 1)
    hit = rows == np.arange(m)[:, None]
    local[:] = np.argmax(hit, axis=1)
    if not hit.any(axis=1).all():
        raise ValueError("build_fluid_mesh: a throat is missing from its domain's face list (degenerate tessellation)")
    return local


def build_fluid_mesh(x: np.ndarray, r: np.ndarray, box: Box, *, sealed_axis: int | None = None) -> FluidMesh:
    """The fluid domains and throats of grains ``x`` (N, d), radii ``r`` in a periodic ``box``.

    Parameters
    ----------
    x : ndarray (N, d)
        Grain centres (wrapped into the cell or not).
    r : ndarray (N,)
    box : Box
        Periodic on every axis, or walls on one axis and periodic on the others (a walled sample, see the
        module docstring; ``sealed_axis`` is then the wall axis).
    sealed_axis : int, optional
        Axis whose periodic face the fluid may not cross (the sample's two faces for boundary conditions).

    Returns
    -------
    FluidMesh

    Notes
    -----
    Cost: one periodic Delaunay tessellation (Qhull on the centres and an image
    shell) plus the face matching of :mod:`poregas.network.topology`: about
    2 N domains and 3 N throats in 2D, 6.3 N and 12.6 N in 3D; for 1,000
    spheres about 0.1 s.
    """
    if not isinstance(box, Box):
        raise TypeError(f"build_fluid_mesh: box must be a Box, got {type(box).__name__}")
    if not box.periodic.all():
        walls = np.flatnonzero(~box.periodic)
        if len(walls) != 1:
            raise ValueError("build_fluid_mesh: a walled fluid sample takes walls on one axis (the loaded axis), the "
                             f"others periodic; this box has walls on {len(walls)} axes")
        if sealed_axis is not None and sealed_axis != walls[0]:
            raise ValueError(f"build_fluid_mesh: sealed_axis {sealed_axis} is not the wall axis {int(walls[0])}")
        return _walled_mesh(x, r, box, int(walls[0]))
    x = np.asarray(x, dtype=float)
    r = np.asarray(r, dtype=float)
    d = box.dim
    if x.ndim != 2 or x.shape[1] != d or r.shape != (len(x),):
        raise ValueError(f"build_fluid_mesh: x must be (N, {d}) and r (N,), got {x.shape} and {r.shape}")
    if sealed_axis is not None and not (isinstance(sealed_axis, (int, np.integer)) and 0 <= sealed_axis < d):
        raise ValueError(f"build_fluid_mesh: sealed_axis must be an axis in [0, {d}), got {sealed_axis!r}")
    L = box.lengths
    xw = box.origin + np.mod(x - box.origin, L)
    cells = periodic_cells(xw - box.origin, r, L)
    faces = periodic_faces(cells)
    shifts = cells.shifts.astype(np.int64)
    # shifts relative to the (possibly unwrapped) input x, not the wrapped centres
    wrap = np.rint((xw - x) / L).astype(np.int64)
    shifts = shifts + wrap[cells.grains]
    conns = faces.conns.astype(np.int64)
    tshift = faces.shift.astype(np.int64)
    local = _throat_local(faces.pore_throats, conns)
    face_domains: dict[str, np.ndarray] = {}
    ax = -1
    if sealed_axis is not None:
        ax = int(sealed_axis)
        s = tshift[:, ax]
        up = s > 0  # second domain lies across the top face: the first touches it from below
        down = s < 0
        top = np.unique(np.concatenate([conns[up, 0], conns[down, 1]]))
        bottom = np.unique(np.concatenate([conns[up, 1], conns[down, 0]]))
        face_domains = {f"{AXES[ax]}-": bottom, f"{AXES[ax]}+": top}
        keep = s == 0
        conns, tshift, local = conns[keep], tshift[keep], local[keep]
    pos = x[cells.grains] + shifts * L
    orient = np.sign(signed_volumes(pos))
    return FluidMesh(cell_grains=cells.grains.astype(np.int64), cell_shifts=shifts, throat_conns=conns,
                     throat_shift=tshift, throat_local=local, x_build=x.copy(), orientation=orient,
                     face_domains=face_domains, sealed_axis=ax)


def wall_ghosts(box: Box, axis: int, spacing: float) -> np.ndarray:
    """Ghost positions as fractions (G, d) of the lateral lengths on a wall of axis ``axis``, spacing <= ``spacing``.

    2D: an even row; 3D: a triangular lattice (rows offset by half a spacing, an even number of rows).
    """
    lat = [k for k in range(box.dim) if k != axis]
    n = [max(3, int(math.ceil(box.lengths[k] / spacing))) for k in lat]
    frac = np.zeros((0, box.dim))
    if box.dim == 2:
        frac = np.zeros((n[0], 2))
        frac[:, lat[0]] = (np.arange(n[0]) + 0.5) / n[0]
        return frac
    rows = max(4, 2 * int(math.ceil(box.lengths[lat[1]] / (spacing * math.sqrt(3.0)))))
    i, j = np.meshgrid(np.arange(n[0]), np.arange(rows), indexing="ij")
    frac = np.zeros((i.size, 3))
    frac[:, lat[0]] = ((i + 0.5 + 0.5 * (j % 2)) / n[0]).ravel()
    frac[:, lat[1]] = ((j + 0.5) / rows).ravel()
    return frac


def _walled_mesh(x: np.ndarray, r: np.ndarray, box: Box, axis: int) -> FluidMesh:
    """The mesh of a sample with walls on ``axis`` at ``box.origin``/``box.upper`` (module docstring)."""
    x = np.asarray(x, dtype=float)
    r = np.asarray(r, dtype=float)
    d, n = box.dim, len(x)
    if x.ndim != 2 or x.shape[1] != d or r.shape != (n,):
        raise ValueError(f"build_fluid_mesh: x must be (N, {d}) and r (N,), got {x.shape} and {r.shape}")
    L, o = box.lengths, box.origin
    if np.any(x[:, axis] <= o[axis]) or np.any(x[:, axis] >= o[axis] + L[axis]):
        raise ValueError(f"build_fluid_mesh: a grain centre is outside the walls on axis {AXES[axis]}")
    frac = wall_ghosts(box, axis, float(r.min()))
    g = o + frac * L
    g[:, axis] = o[axis]
    xa = np.concatenate([x, g])
    ra = np.concatenate([r, np.zeros(len(g))])
    xw = o + np.mod(xa - o, L)
    cells = periodic_cells(xw - o, ra, L)
    faces = periodic_faces(cells)
    shifts = cells.shifts.astype(np.int64) + np.rint((xw - xa) / L).astype(np.int64)[cells.grains]
    conns = faces.conns.astype(np.int64)
    tshift = faces.shift.astype(np.int64)
    local = _throat_local(faces.pore_throats, conns)
    pos = xa[cells.grains] + shifts * L
    if np.any((cells.grains >= n).all(axis=1)):
        raise ValueError("build_fluid_mesh: a domain has only wall ghosts as vertices (degenerate wall mesh)")
    wall = (faces.grains >= n).all(axis=1)
    expected = len(g) if d == 2 else 2 * len(g)
    if int(wall.sum()) != expected:
        raise ValueError(f"build_fluid_mesh: the wall ghosts are not joined into a closed wall ({int(wall.sum())} "
                         f"of {expected} wall faces; a grain centre is too close to a wall)")
    fv = face_vertices(d)
    rows = []
    for t in np.flatnonzero(wall):
        for dom in conns[t]:
            j = int(np.argmax(faces.pore_throats[dom] == t))
            ghost_y = pos[dom, fv[j], axis].mean()
            side = 0 if pos[dom, j, axis] > ghost_y else 1
            rows.append((int(dom), j, side))
    wall_faces = np.array(rows, dtype=np.int64).reshape(-1, 3)
    keep = ~wall
    face_domains = {f"{AXES[axis]}-": np.unique(wall_faces[wall_faces[:, 2] == 0, 0]),
                    f"{AXES[axis]}+": np.unique(wall_faces[wall_faces[:, 2] == 1, 0])}
    return FluidMesh(cell_grains=cells.grains.astype(np.int64), cell_shifts=shifts, throat_conns=conns[keep],
                     throat_shift=tshift[keep], throat_local=local[keep], x_build=xa.copy(),
                     orientation=np.sign(signed_volumes(pos)), face_domains=face_domains, sealed_axis=axis,
                     n_grains=n, wall_axis=axis, ghost_frac=frac, wall_faces=wall_faces)


def pore_volumes(pos: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Pore volume (area in 2D) of each domain: simplex minus the grain sectors (network geometry), (T,)."""
    if pos.shape[2] == 2:
        return geometry.pore_area(pos, radii)
    return geometry.pore_volume(pos, radii)


def throat_gaps(face_pos: np.ndarray, face_r: np.ndarray) -> np.ndarray:
    """The gap ``d`` of Eq. 9 for each throat (M,).

    2D: the surface gap of the edge's two disks (``|X1 - X0| - r0 - r1``).
    3D: the diameter of the face's inscribed circle (the largest circle in the
    face plane clearing its three spheres, :func:`poregas.network.geometry.throat_inscribed_circle`),
    which is the 2D gap when the face degenerates to a pair: the width of the
    narrowest passage the fluid crosses. A wall ghost (radius 0) counts as a point of the wall.
    The faces whose circle is the one tangent to their three grains (nearly all of a pack) take the
    closed form of :func:`poregas.dem._kernels_fluid.face_tangent_gaps` (about 50 ns a face), the
    others the general routine (about 0.35 microsecond a face).
    """
    if face_pos.shape[2] == 2:
        return geometry.disk_gaps(face_pos, face_r)
    # a wall ghost (radius 0) is a point: a radius of 1e-9 of the largest keeps the circle routine's check
    face_pos = np.ascontiguousarray(face_pos, dtype=np.float64)
    face_r = np.ascontiguousarray(np.maximum(face_r, 1e-9 * float(np.max(face_r))), dtype=np.float64)
    gap, ok = _kernels_fluid.face_tangent_gaps(face_pos, face_r)
    rest = np.flatnonzero(~ok)
    if len(rest):
        rins, _, _ = geometry.throat_inscribed_circle(face_pos[rest], face_r[rest])
        gap[rest] = 2.0 * rins
    return gap
