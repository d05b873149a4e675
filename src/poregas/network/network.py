"""The ``PoreNetwork``: pores (Delaunay cells), throats (faces) and grain contacts (edges).

This dataclass is the contract between network extraction and every consumer
(drainage, analysis, OpenPNM export). Array names follow DESIGN.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from ..packing.box import Box


@dataclass
class PoreNetwork:
    """A pore network of a packing, periodic (infinite-acting) or finite.

    Attributes
    ----------
    box : Box
        Cell of the packing the network was extracted from.
    periodic : bool
        True for an infinite-acting network on the torus.
    r_avg : float
        Mean grain radius; dimensionless curvature is ``C = kappa * r_avg``.
    grain_radii : ndarray (Ng,)
        Radii of the packing's grains (indices used by ``*_grains``).
    pore_coords : ndarray (Np, 3)
        A point inside each pore (tetrahedron centroid), wrapped into the box.
    pore_grains : ndarray of int (Np, 4)
        The four grains at the vertices of each Delaunay cell.
    pore_volume : ndarray (Np,)
        Pore volume: tetrahedron minus grain sectors (may be negative in plain
        Delaunay of polydisperse packs; the total is exact).
    pore_r_inscribed : ndarray (Np,)
        Radius of the largest sphere in the pore clearing its four grains.
    throat_conns : ndarray of int (Nt, 2)
        Pores on either side of each throat (face).
    throat_shift : ndarray of int (Nt, 3)
        Periodic image of ``throat_conns[:, 1]`` as seen from ``throat_conns[:, 0]``.
    throat_grains : ndarray of int (Nt, 3)
        The three grains of each face.
    throat_r_inscribed : ndarray (Nt,)
        Throat radius (largest circle in the face plane clearing its grains).
    throat_c_crit : ndarray (Nt,)
        Dimensionless critical curvature, Eq. 1: ``2 r_avg / r - 1.6``.
    throat_area : ndarray (Nt,)
        Open (pore-space) area of the face.
    contact_grains : ndarray of int (Nc, 2)
        Grain pairs (Delaunay edges) that touch or lie within the gap tolerance.
    contact_gap : ndarray (Nc,)
        Surface separation of each pair (<= 0 touching or overlapping).
    contact_pore_ptr : ndarray of int (Nc + 1,)
        CSR pointer: the pores around contact k are
        ``contact_pores[contact_pore_ptr[k]:contact_pore_ptr[k + 1]]``.
    contact_pores : ndarray of int (M,)
        Pores around each contact edge (the ring of cells sharing that edge).
    contact_pore_shift : ndarray of int (M, 3)
        Periodic image of each listed pore relative to the first pore of its contact.
    pore_faces : dict of str -> ndarray of bool (Np,)
        Finite networks: pores open to each box face (``"x-"``, ``"x+"``, ...).
        Empty for periodic networks.
    """

    box: Box
    periodic: bool
    r_avg: float
    grain_radii: np.ndarray
    pore_coords: np.ndarray
    pore_grains: np.ndarray
    pore_volume: np.ndarray
    pore_r_inscribed: np.ndarray
    throat_conns: np.ndarray
    throat_shift: np.ndarray
    throat_grains: np.ndarray
    throat_r_inscribed: np.ndarray
    throat_c_crit: np.ndarray
    throat_area: np.ndarray
    contact_grains: np.ndarray
    contact_gap: np.ndarray
    contact_pore_ptr: np.ndarray
    contact_pores: np.ndarray
    contact_pore_shift: np.ndarray
    pore_faces: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n_pores(self) -> int:
        """Number of pores."""
        return int(self.pore_volume.size)

    @property
    def n_throats(self) -> int:
        """Number of throats."""
        return int(self.throat_conns.shape[0])

    @property
    def n_contacts(self) -> int:
        """Number of grain contacts and near-contacts."""
        return int(self.contact_grains.shape[0])

    def array_fields(self) -> dict[str, np.ndarray]:
        """All array attributes by name (for saving)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)}
