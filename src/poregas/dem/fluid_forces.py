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
from . import _kernels_fluid

__all__ = ["drag_forces", "fluid_forces", "fluid_stiffness", "sector_face_weights", "throat_drag_weights"]


def sector_face_weights(pos: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """``W[t, i] = sum_{f through i} A_{i,f} m_f``: the force (T, d + 1, d) of a unit pressure in domain t on grain i.

    ``pos`` (T, d + 1, d) vertex positions, ``radii`` (T, d + 1) the grain radii at them. A numba
    kernel (:mod:`poregas.dem._kernels_fluid`), O(T d^3): about 1 microsecond a tetrahedron.
    """
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[2] not in (2, 3) or pos.shape[1] != pos.shape[2] + 1:
        raise ValueError(f"sector_face_weights: pos must be (T, d + 1, d) with d = 2 or 3, got {pos.shape}")
    if radii.shape != pos.shape[:2]:
        raise ValueError(f"sector_face_weights: radii must be {pos.shape[:2]}, got {radii.shape}")
    return _kernels_fluid.sector_weights(pos, radii)


def throat_drag_weights(pos: np.ndarray, radii: np.ndarray, throat_conns: np.ndarray,
                        throat_local: np.ndarray) -> np.ndarray:
    """``A_open,f m_f`` (M, d): the drag on a throat's face grains per unit pressure drop ``p_a - p_b``.

    ``pos`` (T, d + 1, d) and ``radii`` (T, d + 1) of the domains, ``throat_conns`` (M, 2) and
    ``throat_local`` (M,) as in :class:`~poregas.dem.fluid_mesh.FluidMesh` (the face opposite vertex
    ``throat_local`` of domain ``throat_conns[:, 0]``, whose outward normal is ``m_f``). The open area is
    the face's length (2D) or area (3D) minus the grain sectors on it, ``r`` in 2D and ``theta r^2 / 2``
    in 3D as in :func:`sector_face_weights`, not clipped. Vectorised, O(M d^2).
    """
    d = pos.shape[2]
    a = np.asarray(throat_conns)[:, 0]
    local = np.asarray(throat_local, dtype=np.int64)
    fv = face_vertices(d)[local]  # (M, d) local vertex indices of each face
    face = pos[a[:, None], fv]  # (M, d, d)
    rad = radii[a[:, None], fv]  # (M, d)
    opposite = pos[a, local]  # (M, d)
    if d == 2:
        e = face[:, 1] - face[:, 0]
        length = np.linalg.norm(e, axis=1)
        normal = np.column_stack([-e[:, 1], e[:, 0]]) / length[:, None]
        open_area = length - rad.sum(axis=1)
    else:
        u = face[:, 1] - face[:, 0]
        v = face[:, 2] - face[:, 0]
        cr = np.cross(u, v)
        twice = np.linalg.norm(cr, axis=1)
        normal = cr / twice[:, None]
        sectors = np.zeros(len(face))
        for k in range(3):
            p = face[:, (k + 1) % 3] - face[:, k]
            q = face[:, (k + 2) % 3] - face[:, k]
            cosang = np.einsum("ij,ij->i", p, q) / (np.linalg.norm(p, axis=1) * np.linalg.norm(q, axis=1))
            sectors += 0.5 * np.arccos(np.clip(cosang, -1.0, 1.0)) * rad[:, k] ** 2
        open_area = 0.5 * twice - sectors
    outward = np.einsum("ij,ij->i", normal, face[:, 0] - opposite)
    normal *= np.where(outward < 0, -1.0, 1.0)[:, None]
    return open_area[:, None] * normal


def drag_forces(weights: np.ndarray, face_grains: np.ndarray, throat_conns: np.ndarray, pressure: np.ndarray,
                n_grains: int, n_real: int | None = None) -> np.ndarray:
    """Drag (n_grains, d) of the throats: ``(p_a - p_b) weights`` shared equally by each face's grains.

    ``weights`` from :func:`throat_drag_weights`, ``face_grains`` (M, d) the grains of each face. With
    ``n_real`` (a walled mesh), vertices ``n_real`` and up are wall ghosts: the drag is shared by a face's
    real grains only (every throat has one), so the skeleton takes it all. Summed with ``numpy.bincount``
    in throat order (the same bytes for any thread count). O(M d).
    """
    m, d = weights.shape
    conns = np.asarray(throat_conns)
    fg = np.asarray(face_grains)
    dp = pressure[conns[:, 0]] - pressure[conns[:, 1]]
    real = np.ones(fg.shape, bool) if n_real is None else fg < n_real
    count = real.sum(axis=1)
    if np.any(count == 0):
        raise ValueError("drag_forces: a throat's face has no real grain (a wall face left as a throat)")
    share = (dp / count)[:, None] * weights  # (M, d): on each real grain of the face
    g = fg.ravel()
    on = real.ravel()
    out = np.empty((n_grains, d))
    for c in range(d):
        out[:, c] = np.bincount(g, weights=np.where(on, np.repeat(share[:, c], d), 0.0), minlength=n_grains)
    return out


def fluid_forces(pos: np.ndarray, radii: np.ndarray, grains: np.ndarray, pressure: np.ndarray,
                 n_grains: int, *, throat_conns: np.ndarray | None = None,
                 throat_local: np.ndarray | None = None, n_real: int | None = None) -> np.ndarray:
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

    Returns
    -------
    ndarray (n_grains, d)
        Summed serially over domains in index order (the same bytes for any thread count). O(T d^3 + M d^2).
    """
    pos = np.asarray(pos, dtype=float)
    t, k, d = pos.shape
    if radii.shape != (t, k) or grains.shape != (t, k) or np.shape(pressure) != (t,):
        raise ValueError(f"fluid_forces: radii and grains must be ({t}, {k}) and pressure ({t},)")
    if (throat_conns is None) != (throat_local is None):
        raise ValueError("fluid_forces: give throat_conns and throat_local together (or neither)")
    w = sector_face_weights(pos, radii)
    pressure = np.ascontiguousarray(pressure, dtype=np.float64)
    out = _kernels_fluid.accumulate_forces(w, np.ascontiguousarray(grains, dtype=np.int64), pressure,
                                           int(n_grains))
    if throat_conns is not None:
        conns = np.asarray(throat_conns, dtype=np.int64)
        local = np.asarray(throat_local, dtype=np.int64)
        if conns.ndim != 2 or conns.shape[1] != 2 or local.shape != (len(conns),):
            raise ValueError(f"fluid_forces: throat_conns must be (M, 2) and throat_local (M,), got {conns.shape} "
                             f"and {local.shape}")
        fg = np.asarray(grains)[conns[:, 0][:, None], face_vertices(d)[local]]
        out += drag_forces(throat_drag_weights(pos, radii, conns, local), fg, conns, pressure, int(n_grains), n_real)
    return out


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
