"""Forces of the pore fluid on the grains: each domain's pressure integrated over the grain surface it bounds.

A domain (d-simplex of grain centres) bounds, of each of its grains, the part
of the grain surface inside the simplex: an arc of the disk (2D) or a
spherical triangle (3D). A uniform pressure ``p`` on that part pushes the
grain with ``F = -p \\int n dA`` (n the grain's outward normal). The sector
of the grain inside the simplex is closed by the arc/cap and by its planar
pieces on the simplex faces through the grain's centre, and ``\\oint n dA = 0``
over a closed surface, so

    F_i = p * sum_{faces f through i} A_{i,f} m_f

with ``m_f`` the simplex's outward unit normal on face f and ``A_{i,f}`` the
area of the grain's planar sector in that face: ``r_i`` (a radius segment) in
2D, ``theta_{i,f} r_i^2 / 2`` in 3D (``theta_{i,f}`` the angle at i of the
triangle f). It is the pressure times the projected area of the sector's
boundary (the chord in 2D: ``|F| = 2 p r sin(theta/2)``).

Two domains sharing a face contribute equal and opposite terms for the grains
of that face, so a uniform pressure exerts no net force on a grain all of
whose domains are at that pressure (to round-off); summed over a domain's
grains, ``sum_i F_i = -p sum_f A_open,f m_f`` (the face areas not covered by
grain sectors).

That alone leaves the pressure drop across a throat's OPEN area off the
grains: in steady flow the fluid of a domain is in equilibrium between the
pressures on its open faces and the viscous drag of the grains around it, so
the drag is what carries that share to the skeleton. Each throat f between
domains a and b therefore adds the drag

    D_f = (p_a - p_b) A_open,f m_f        (m_f the outward normal of a)

shared equally by the d grains of its face (``A_open,f`` the face area minus
the grain sectors on it, not clipped, so sector and open parts add up to the
whole face). A throat's sector and drag terms together put
``(p_a - p_b) A_f m_f`` on the skeleton, the pressure drop times the WHOLE face;
summed over the throats of a sample in steady flow that is the drop between
its faces times the cross-section (Terzaghi's seepage force), and over a fully
periodic cell it is zero for any pressures (momentum is conserved). A uniform
pressure gives no drag, so the first property above is kept.
"""

from __future__ import annotations

import numpy as np

from ..network.tessellation import face_vertices
from . import _kernels_forces

__all__ = ["drag_forces", "fluid_forces", "fluid_stiffness", "force_weights", "forces_from_weights",
           "sector_face_weights", "throat_drag_weights"]


def _check_domains(name: str, pos: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[2] not in (2, 3) or pos.shape[1] != pos.shape[2] + 1:
        raise ValueError(f"{name}: pos must be (T, d + 1, d) with d = 2 or 3, got {pos.shape}")
    if radii.shape != pos.shape[:2]:
        raise ValueError(f"{name}: radii must be {pos.shape[:2]}, got {radii.shape}")
    return pos, radii


def _check_throats(name: str, throat_conns: np.ndarray, throat_local: np.ndarray, n_domains: int,
                   d: int) -> tuple[np.ndarray, np.ndarray]:
    conns = np.ascontiguousarray(throat_conns, dtype=np.int64)
    local = np.ascontiguousarray(throat_local, dtype=np.int64)
    if conns.ndim != 2 or conns.shape[1] != 2 or local.shape != (len(conns),):
        raise ValueError(f"{name}: throat_conns must be (M, 2) and throat_local (M,), got {conns.shape} "
                         f"and {local.shape}")
    if len(conns) and (conns.min() < 0 or conns.max() >= n_domains or local.min() < 0 or local.max() > d):
        raise ValueError(f"{name}: throat_conns must be domains in [0, {n_domains}) and throat_local in [0, {d}]")
    return conns, local


def sector_face_weights(pos: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """``W[t, i] = sum_{f through i} A_{i,f} m_f``: the force (T, d + 1, d) of a unit pressure in domain t on grain i.

    ``pos`` (T, d + 1, d) vertex positions, ``radii`` (T, d + 1) the grain radii at them. A serial numba
    kernel (:mod:`poregas.dem._kernels_forces`), O(T d^3): about 0.7 microsecond of CPU a tetrahedron.
    """
    pos, radii = _check_domains("sector_face_weights", pos, radii)
    return _kernels_forces.sector_weights(pos, radii)


def force_weights(pos: np.ndarray, radii: np.ndarray, throat_conns: np.ndarray, throat_local: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The two weights of the fluid forces: sector ``W`` (T, d + 1, d) and throat drag ``A_open,f m_f`` (M, d).

    ``W`` as :func:`sector_face_weights`, the drag weights as :func:`throat_drag_weights`, in one serial
    numba pass over the domains (each sector angle computed once for both) and one over the throats,
    O(T d^3 + M d): for 1,000 spheres (6,100 domains, 12,200 throats) about 4 ms of CPU, about as much as
    ``W`` alone.
    """
    pos, radii = _check_domains("force_weights", pos, radii)
    conns, local = _check_throats("force_weights", throat_conns, throat_local, len(pos), pos.shape[2])
    w, o = _kernels_forces.force_weights(pos, radii)
    return w, _kernels_forces.throat_weights(o, conns, local)


def throat_drag_weights(pos: np.ndarray, radii: np.ndarray, throat_conns: np.ndarray,
                        throat_local: np.ndarray) -> np.ndarray:
    """``A_open,f m_f`` (M, d): the drag on a throat's face grains per unit pressure drop ``p_a - p_b``.

    ``pos`` (T, d + 1, d) and ``radii`` (T, d + 1) of the domains, ``throat_conns`` (M, 2) and
    ``throat_local`` (M,) as in :class:`~poregas.dem.fluid_mesh.FluidMesh` (the face opposite vertex
    ``throat_local`` of domain ``throat_conns[:, 0]``, whose outward normal is ``m_f``). The open area is
    the face's length (2D) or area (3D) minus the grain sectors on it, ``r`` in 2D and ``theta r^2 / 2``
    in 3D as in :func:`sector_face_weights`, not clipped. From :func:`force_weights`, O(T d^3 + M d).
    """
    return force_weights(pos, radii, throat_conns, throat_local)[1]


def _face_topology(grains: np.ndarray, local: np.ndarray, conns: np.ndarray, n_real: int | None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Face grains (M, d), real mask (M, d) and real count (M,) of throats given as arrays (no mesh to cache on)."""
    d = grains.shape[1] - 1
    fg = np.ascontiguousarray(np.asarray(grains, dtype=np.int64)[conns[:, 0][:, None], face_vertices(d)[local]])
    return _real_counts("fluid_forces", fg, n_real)


def _real_counts(name: str, face_grains: np.ndarray, n_real: int | None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    real = np.ones(face_grains.shape, bool) if n_real is None else face_grains < n_real
    count = real.sum(axis=1).astype(np.float64)
    if np.any(count == 0):
        raise ValueError(f"{name}: a throat's face has no real grain (a wall face left as a throat)")
    return face_grains, real, count


def drag_forces(weights: np.ndarray, face_grains: np.ndarray, throat_conns: np.ndarray, pressure: np.ndarray,
                n_grains: int, n_real: int | None = None) -> np.ndarray:
    """Drag (n_grains, d) of the throats: ``(p_a - p_b) weights`` shared equally by each face's grains.

    ``weights`` from :func:`throat_drag_weights`, ``face_grains`` (M, d) the grains of each face. With
    ``n_real`` (a walled mesh), vertices ``n_real`` and up are wall ghosts: the drag is shared by a face's
    real grains only (every throat has one), so the skeleton takes it all. A serial numba kernel summing
    each grain's shares in throat order (the same bytes for any thread count). O(M d).
    """
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    fg = np.ascontiguousarray(face_grains, dtype=np.int64)
    conns = np.ascontiguousarray(throat_conns, dtype=np.int64)
    pressure = np.ascontiguousarray(pressure, dtype=np.float64)
    m = len(weights)
    if weights.ndim != 2 or fg.shape != (m, weights.shape[1]) or conns.shape != (m, 2):
        raise ValueError(f"drag_forces: weights must be (M, d), face_grains (M, d) and throat_conns (M, 2), got "
                         f"{weights.shape}, {fg.shape} and {conns.shape}")
    if m and (fg.min() < 0 or fg.max() >= n_grains or conns.min() < 0 or conns.max() >= len(pressure)):
        raise ValueError(f"drag_forces: face_grains must be in [0, {n_grains}) and throat_conns in "
                         f"[0, {len(pressure)})")
    fg, real, count = _real_counts("drag_forces", fg, n_real)
    return _kernels_forces.drag_sum(weights, fg, real, count, conns, pressure, int(n_grains))


def fluid_forces(pos: np.ndarray, radii: np.ndarray, grains: np.ndarray, pressure: np.ndarray,
                 n_grains: int, *, throat_conns: np.ndarray | None = None,
                 throat_local: np.ndarray | None = None, n_real: int | None = None,
                 throat_faces=None) -> np.ndarray:
    """Net fluid force (n_grains, d) on each grain from the domain pressures.

    Parameters
    ----------
    pos : ndarray (T, d + 1, d)
        Domain vertex positions.
    radii : ndarray (T, d + 1)
        Grain radii at the vertices.
    grains : ndarray of int (T, d + 1)
        Grain of each vertex.
    pressure : ndarray (T,)
        Domain pressures (Pa; 2D forces are per unit thickness).
    n_grains : int
    throat_conns, throat_local : ndarray, optional
        The mesh's throats (:class:`~poregas.dem.fluid_mesh.FluidMesh`): when given, their drag
        (:func:`drag_forces`) is added, so the skeleton carries each throat's pressure drop over its whole
        face (the coupled model always passes them; without them only the sector pressures).
    n_real : int, optional
        Walled mesh: vertices from ``n_real`` up are wall ghosts (radius 0: no sector), which take no drag.
    throat_faces : ThroatFaces, optional
        The mesh's :attr:`~poregas.dem.fluid_mesh.FluidMesh.throat_faces` (its cached face grains and
        real-grain masks, which then replace ``n_real``); else they are derived from ``grains``.

    Returns
    -------
    ndarray (n_grains, d)
        Summed serially over domains, then throats, in index order (the same bytes for any thread count).
        Serial numba kernels (:mod:`poregas.dem._kernels_forces`), O(T d^3 + M d): for 1,000 spheres
        (6,100 domains, 12,200 throats) about 5 ms of CPU.
    """
    pos, radii = _check_domains("fluid_forces", pos, radii)
    t, k, d = pos.shape
    grains = np.ascontiguousarray(grains, dtype=np.int64)
    if grains.shape != (t, k) or np.shape(pressure) != (t,):
        raise ValueError(f"fluid_forces: radii and grains must be ({t}, {k}) and pressure ({t},)")
    if (throat_conns is None) != (throat_local is None):
        raise ValueError("fluid_forces: give throat_conns and throat_local together (or neither)")
    pressure = np.ascontiguousarray(pressure, dtype=np.float64)
    if t and (grains.min() < 0 or grains.max() >= n_grains):
        raise ValueError(f"fluid_forces: grains must be in [0, {n_grains})")
    if throat_conns is None:
        return _kernels_forces.accumulate_forces(_kernels_forces.sector_weights(pos, radii), grains, pressure,
                                                 int(n_grains))
    conns, local = _check_throats("fluid_forces", throat_conns, throat_local, t, d)
    if throat_faces is None:
        fg, real, count = _face_topology(grains, local, conns, n_real)
    else:
        fg, real, count = throat_faces.grains, throat_faces.real, throat_faces.count
        if fg.shape != (len(conns), d):
            raise ValueError(f"fluid_forces: throat_faces are of {len(fg)} throats, throat_conns of {len(conns)}")
    w, o = _kernels_forces.force_weights(pos, radii)
    tw = _kernels_forces.throat_weights(o, conns, local)
    return _kernels_forces.pressure_forces(w, grains, tw, fg, real, count, conns, pressure, int(n_grains))


def forces_from_weights(sector: np.ndarray, drag: np.ndarray, grains: np.ndarray, throat_faces,
                        throat_conns: np.ndarray, pressure: np.ndarray, n_grains: int) -> np.ndarray:
    """:func:`fluid_forces` from weights already computed for this geometry (fixed grains reuse them).

    ``sector`` (T, d + 1, d) and ``drag`` (M, d) from :func:`force_weights`, ``throat_faces`` the
    mesh's :attr:`~poregas.dem.fluid_mesh.FluidMesh.throat_faces`. The same bytes as :func:`fluid_forces`.
    One serial numba pass over domains and throats, O(T d + M d): 0.3 ms of CPU for 1,000 spheres.
    """
    t, k, d = sector.shape
    m = len(throat_conns)
    if grains.shape != (t, k) or np.shape(pressure) != (t,) or drag.shape != (m, d) or \
            throat_faces.grains.shape != (m, d):
        raise ValueError(f"forces_from_weights: grains must be ({t}, {k}), pressure ({t},), drag and "
                         f"throat_faces ({m}, {d}); got {grains.shape}, {np.shape(pressure)}, {drag.shape} and "
                         f"{throat_faces.grains.shape}")
    return _kernels_forces.pressure_forces(sector, np.ascontiguousarray(grains, dtype=np.int64), drag,
                                           throat_faces.grains, throat_faces.real, throat_faces.count,
                                           np.ascontiguousarray(throat_conns, dtype=np.int64),
                                           np.ascontiguousarray(pressure, dtype=np.float64), int(n_grains))


def fluid_stiffness(pos: np.ndarray, radii: np.ndarray, grains: np.ndarray, volume: np.ndarray,
                    bulk_modulus: float, n_grains: int) -> np.ndarray:
    """Undrained fluid spring on each grain (n_grains,): ``K_f sum_t |W_ti|^2 / V_t`` (N/m; 2D per unit thickness).

    Moving grain i by dx changes domain t's pore volume by about ``W_ti . dx`` (the sector
    weights of :func:`sector_face_weights`; the change of the sector angles is left out,
    a few per cent of the finite-difference stiffness of a disk lattice), so at fixed mass its
    pressure by ``-K_f W_ti . dx / V_t`` and the force on i by that times ``W_ti``:
    the fluid stiffens the grains by about ``K_f A^2 / V``. It bounds the DEM time
    step of a coupled run. O(T d^3).
    """
    w = sector_face_weights(pos, radii)
    k = bulk_modulus * np.einsum("tij,tij->ti", w, w) / volume[:, None]
    return np.bincount(grains.ravel(), weights=k.ravel(), minlength=n_grains)
