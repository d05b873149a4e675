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
grain sectors), which is how a pressure difference loads the skeleton.
"""

from __future__ import annotations

import numpy as np

from ..network.tessellation import face_vertices

__all__ = ["fluid_forces", "fluid_stiffness", "sector_face_weights"]


def _outward_normals(pos: np.ndarray) -> np.ndarray:
    """Outward unit normal (T, d + 1, d) of the face opposite each vertex of d-simplices ``pos`` (T, d + 1, d)."""
    t, k, d = pos.shape
    fv = face_vertices(d)
    out = np.empty((t, k, d))
    for j in range(k):
        f = pos[:, fv[j]]
        if d == 2:
            e = f[:, 1] - f[:, 0]
            n = np.column_stack([-e[:, 1], e[:, 0]])
        else:
            n = np.cross(f[:, 1] - f[:, 0], f[:, 2] - f[:, 0])
        away = f[:, 0] - pos[:, j]
        n *= np.sign(np.einsum("ij,ij->i", n, away))[:, None]
        out[:, j] = n / np.linalg.norm(n, axis=1)[:, None]
    return out


def sector_face_weights(pos: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """``W[t, i] = sum_{f through i} A_{i,f} m_f``: the force (T, d + 1, d) of a unit pressure in domain t on grain i.

    ``pos`` (T, d + 1, d) vertex positions, ``radii`` (T, d + 1) the grain radii at them. O(T d^3).
    """
    t, k, d = pos.shape
    m = _outward_normals(pos)
    w = np.zeros((t, k, d))
    for i in range(k):
        for j in range(k):
            if j == i:
                continue  # face opposite j contains i
            if d == 2:
                area = radii[:, i]
            else:
                others = [q for q in range(k) if q not in (i, j)]
                u = pos[:, others[0]] - pos[:, i]
                v = pos[:, others[1]] - pos[:, i]
                c = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
                area = 0.5 * np.arccos(np.clip(c, -1.0, 1.0)) * radii[:, i] ** 2
            w[:, i] += area[:, None] * m[:, j]
    return w


def fluid_forces(pos: np.ndarray, radii: np.ndarray, grains: np.ndarray, pressure: np.ndarray,
                 n_grains: int) -> np.ndarray:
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

    Returns
    -------
    ndarray (n_grains, d)
        Summed in a fixed order (``np.add.at`` over domains in index order). O(T d^3).
    """
    pos = np.asarray(pos, dtype=float)
    t, k, d = pos.shape
    if radii.shape != (t, k) or grains.shape != (t, k) or np.shape(pressure) != (t,):
        raise ValueError(f"fluid_forces: radii and grains must be ({t}, {k}) and pressure ({t},)")
    w = sector_face_weights(pos, radii) * np.asarray(pressure, dtype=float)[:, None, None]
    out = np.zeros((n_grains, d))
    np.add.at(out, grains.ravel(), w.reshape(-1, d))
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
