"""The Love–Weber stress of a granular assembly: ``sigma = (1/V) sum_c f_c (x) l_c``.

Sign convention (geomechanics): compression positive. ``f_c`` is the force
grain ``i`` exerts on grain ``j`` (repulsive: along ``l_c``) and ``l_c`` the
branch vector ``x_j - x_i`` (minimum image), so a compressed assembly has a
positive stress. A wall contact enters with the force the grain exerts on the
wall and the branch from the grain centre to the contact point (the wall is not
part of the volume). The dynamic (velocity) term is left out: quasi-static.
"""

from __future__ import annotations

import numpy as np

__all__ = ["love_weber_stress"]


def love_weber_stress(forces: np.ndarray, branches: np.ndarray, volume: float) -> np.ndarray:
    """``(1/V) sum_c f_c (x) l_c`` (compression positive), a (d, d) tensor; O(c d^2).

    Parameters
    ----------
    forces : ndarray, shape (c, d)
        Force of grain ``i`` on grain ``j`` (or of a grain on a wall) per contact.
    branches : ndarray, shape (c, d)
        ``x_j - x_i`` (minimum image), or grain centre -> contact point for a wall.
    volume : float
        Volume (2D: area times the unit thickness) of the assembly, > 0.

    Returns
    -------
    ndarray, shape (d, d)
        ``sigma[a, b] = (1/V) sum_c f_c[a] l_c[b]``; symmetric at equilibrium.

    Examples
    --------
    Two grains of radius 1 pressed together by 2 N along x in a 4 x 4 area:

    >>> love_weber_stress(np.array([[2.0, 0.0]]), np.array([[2.0, 0.0]]), 16.0)
    array([[0.25, 0.  ],
           [0.  , 0.  ]])
    """
    f = np.asarray(forces, dtype=np.float64)
    lb = np.asarray(branches, dtype=np.float64)
    if f.ndim != 2 or f.shape != lb.shape or f.shape[1] not in (2, 3):
        raise ValueError(f"love_weber_stress: forces and branches must both have shape (c, 2 or 3), "
                         f"got {f.shape} and {lb.shape}")
    if not np.isfinite(volume) or volume <= 0:
        raise ValueError(f"love_weber_stress: volume must be finite and > 0, got {volume!r}")
    return np.einsum("ca,cb->ab", f, lb) / float(volume)
