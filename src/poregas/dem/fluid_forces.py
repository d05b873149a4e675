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

from . import _kernels_fluid

__all__ = ["fluid_forces", "fluid_stiffness", "sector_face_weights"]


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
        Summed serially over domains in index order (the same bytes for any thread count). O(T d^3).
    """
    pos = np.asarray(pos, dtype=float)
    t, k, d = pos.shape
    if radii.shape != (t, k) or grains.shape != (t, k) or np.shape(pressure) != (t,):
        raise ValueError(f"fluid_forces: radii and grains must be ({t}, {k}) and pressure ({t},)")
    w = sector_face_weights(pos, radii)
    return _kernels_fluid.accumulate_forces(w, np.ascontiguousarray(grains, dtype=np.int64),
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
