"""Small hand-made networks with known topology, for tests, examples and benchmarks.

A simple-cubic lattice of pores on a torus has known wrapping (every row of
``n`` throats along an axis is a loop of net shift one cell) and a known
bond-percolation threshold (``p_c = 0.2488``); its elementary squares stand in
for the rings of pores around grain contacts.
"""

from __future__ import annotations

import numpy as np

from ..network.network import PoreNetwork
from ..packing.box import Box


def lattice_network(conns: np.ndarray, shift: np.ndarray, c_crit: np.ndarray, *, n_pores: int,
                    periodic: bool = True, contact_pores: list[list[int]] | None = None,
                    contact_shifts: list[list[tuple[int, int, int]]] | None = None,
                    pore_volume: np.ndarray | None = None, pore_faces: dict[str, np.ndarray] | None = None,
                    length: float = 1.0) -> PoreNetwork:
    """A :class:`PoreNetwork` from a hand-drawn graph.

    Parameters
    ----------
    conns : (Nt, 2) int
    shift : (Nt, 3) int
        Image shift of ``conns[:, 1]`` seen from ``conns[:, 0]``.
    c_crit : (Nt,) float
        Critical curvatures; the throat radius follows from Eq. 1 with ``r_avg = 1``.
    n_pores : int
    periodic : bool
    contact_pores, contact_shifts : lists or arrays (Nc, k) and (Nc, k, 3), optional
        Pores around each grain contact and their shifts relative to the first.
    pore_volume : (Np,) float, optional
        Default 1 each.
    pore_faces : dict, optional
        Face masks of a finite network.
    length : float
        Box edge (only for the box record).
    """
    conns = np.asarray(conns, np.int64).reshape(-1, 2)
    shift = np.asarray(shift, np.int64).reshape(-1, 3)
    c_crit = np.asarray(c_crit, float)
    r = 2.0 / (c_crit + 1.6)
    if contact_pores is None:
        contact_pores = []
    if contact_shifts is None:
        contact_shifts = [[(0, 0, 0)] * len(c) for c in contact_pores]
    nc = len(contact_pores)
    ptr = np.zeros(nc + 1, np.int64)
    ptr[1:] = np.cumsum([len(c) for c in contact_pores])
    if isinstance(contact_pores, np.ndarray):
        cp = contact_pores.reshape(-1).astype(np.int64)
        cs = np.asarray(contact_shifts, np.int64).reshape(-1, 3)
    else:
        cp = np.array([p for c in contact_pores for p in c], np.int64)
        cs = np.array([s for c in contact_shifts for s in c], np.int64).reshape(-1, 3)
    return PoreNetwork(
        box=Box([length] * 3, periodic=periodic),
        periodic=periodic,
        r_avg=1.0,
        grain_radii=np.ones(2 * max(nc, 1)),
        pore_coords=np.zeros((n_pores, 3)),
        pore_grains=np.zeros((n_pores, 4), np.int64),
        pore_volume=np.ones(n_pores) if pore_volume is None else np.asarray(pore_volume, float),
        pore_r_inscribed=np.full(n_pores, 0.5),
        throat_conns=conns,
        throat_shift=shift,
        throat_grains=np.zeros((conns.shape[0], 3), np.int64),
        throat_r_inscribed=r,
        throat_c_crit=c_crit,
        throat_area=np.pi * r**2,
        contact_grains=np.arange(2 * nc, dtype=np.int64).reshape(-1, 2),
        contact_gap=np.zeros(nc),
        contact_pore_ptr=ptr,
        contact_pores=cp,
        contact_pore_shift=cs,
        pore_faces=pore_faces or {},
    )


def cubic_lattice(n: int, *, seed: int = 0, periodic: bool = True, rings: bool = True,
                  c_range: tuple[float, float] = (1.0, 10.0)) -> PoreNetwork:
    """Simple-cubic lattice of ``n**3`` pores with uniform random throat curvatures.

    Parameters
    ----------
    n : int
        Pores per axis (>= 2; ``n = 2`` gives double throats between pairs on the torus).
    seed : int
        Seed of the critical curvatures.
    periodic : bool
        Torus (wrapping throats carry shift +-1) or a finite block with faces
        ``x-``, ``x+``, ... (the outer pore layers).
    rings : bool
        Add one "contact" per elementary square (its four pores), the analogue
        of the ring of Delaunay cells around a grain-contact edge.
    c_range : (float, float)
        Range of the uniform critical curvatures.
    """
    if n < 2:
        raise ValueError(f"cubic_lattice: n must be >= 2, got {n}")
    rng = np.random.default_rng(seed)
    idx = np.arange(n**3).reshape(n, n, n)
    conns, shifts = [], []
    unit = np.eye(3, dtype=np.int64)
    for ax in range(3):
        nb = np.roll(idx, -1, axis=ax)
        wraps = np.zeros((n, n, n), bool)
        sl = [slice(None)] * 3
        sl[ax] = n - 1
        wraps[tuple(sl)] = True
        keep = np.ones((n, n, n), bool) if periodic else ~wraps
        conns.append(np.stack([idx[keep], nb[keep]], axis=1))
        shifts.append(wraps[keep][:, None] * unit[ax])
    conns = np.concatenate(conns)
    shifts = np.concatenate(shifts).astype(np.int64)
    c = rng.uniform(*c_range, size=conns.shape[0])
    cps = np.zeros((0, 4), np.int64)
    css = np.zeros((0, 4, 3), np.int64)
    if rings:
        grid = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        plist, slist = [], []
        for a in range(3):
            b = (a + 1) % 3
            corners = np.stack([grid, grid + unit[a], grid + unit[a] + unit[b], grid + unit[b]], axis=1)
            if not periodic:
                corners = corners[np.all(corners < n, axis=(1, 2))]
            wrapped = corners % n
            plist.append(idx[wrapped[..., 0], wrapped[..., 1], wrapped[..., 2]])
            img = corners // n
            slist.append(img - img[:, :1])
        cps = np.concatenate(plist)
        css = np.concatenate(slist)
    faces = {}
    if not periodic:
        for ax, name in enumerate("xyz"):
            lo = np.zeros((n, n, n), bool)
            hi = np.zeros((n, n, n), bool)
            sl = [slice(None)] * 3
            sl[ax] = 0
            lo[tuple(sl)] = True
            sl[ax] = n - 1
            hi[tuple(sl)] = True
            faces[f"{name}-"] = lo.reshape(-1)
            faces[f"{name}+"] = hi.reshape(-1)
    return lattice_network(conns, shifts, c, n_pores=n**3, periodic=periodic, contact_pores=cps,
                           contact_shifts=css, pore_faces=faces, length=float(n))
