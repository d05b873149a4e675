"""Small hand-made networks with known topology, for tests, examples and benchmarks.

A simple-cubic lattice of pores on a torus has known wrapping (every row of
``n`` throats along an axis is a loop of net shift one cell) and a known
bond-percolation threshold (``p_c = 0.2488``); its elementary squares stand in
for the rings of pores around grain contacts.

In 2D, the Delaunay network of a triangular lattice of disks is the
honeycomb lattice (pores = triangles, throats = their edges), whose exact
bond-percolation threshold is ``1 - 2 sin(pi / 18) = 0.65270...`` (Sykes and
Essam 1964); :func:`honeycomb_network` gives it i.i.d. random throat sizes.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..network.extract import extract_network
from ..network.geometry import eq1_throat_radius
from ..network.network import PoreNetwork, compact_index
from ..packing.box import Box
from ..packing.packing import Packing

#: Exact bond-percolation threshold of the honeycomb lattice, ``1 - 2 sin(pi/18)``.
HONEYCOMB_BOND_THRESHOLD = 1.0 - 2.0 * float(np.sin(np.pi / 18.0))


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
    r = eq1_throat_radius(c_crit)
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
    ci = compact_index  # the int32 indices of extracted networks
    return PoreNetwork(
        box=Box([length] * 3, periodic=periodic),
        periodic=periodic,
        r_avg=1.0,
        grain_radii=np.ones(2 * max(nc, 1)),
        pore_coords=np.zeros((n_pores, 3)),
        pore_grains=np.zeros((n_pores, 4), np.int32),
        pore_volume=np.ones(n_pores) if pore_volume is None else np.asarray(pore_volume, float),
        pore_r_inscribed=np.full(n_pores, 0.5),
        throat_conns=ci(conns),
        throat_shift=ci(shift),
        throat_grains=np.zeros((conns.shape[0], 3), np.int32),
        throat_r_inscribed=r,
        throat_c_crit=c_crit,
        throat_area=np.pi * r**2,
        contact_grains=np.arange(2 * nc, dtype=np.int32).reshape(-1, 2),
        contact_gap=np.zeros(nc),
        contact_pore_ptr=ci(ptr),
        contact_pores=ci(cp),
        contact_pore_shift=ci(cs),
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


def periodic_triangular_disks(nx: int, ny: int, *, gap: float = 0.1, radius: float = 1.0) -> Packing:
    """A periodic triangular lattice of ``nx x ny`` equal disks with surface gap ``gap * radius``.

    Rows are ``a sqrt(3) / 2`` apart (``a = (2 + gap) radius``), odd rows offset
    by ``a / 2``; ``ny`` must be even for the lattice to tile the periodic
    cell ``nx a x ny a sqrt(3) / 2``. No four centres are co-circular, so the
    Delaunay triangulation is unique: ``2 nx ny`` equilateral pores and
    ``3 nx ny`` throats, each a gap of width ``gap * radius``.
    """
    if nx < 2 or ny < 2 or ny % 2:
        raise ValueError(f"periodic_triangular_disks: need nx >= 2 and an even ny >= 2, got nx={nx}, ny={ny}")
    a = (2.0 + gap) * radius
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    centers = np.column_stack([((i + 0.5 * (j % 2)) * a).ravel(), (j * a * np.sqrt(3) / 2).ravel()])
    lengths = np.array([nx * a, ny * a * np.sqrt(3) / 2])
    return Packing(centers + 0.25 * a, np.full(nx * ny, float(radius)), Box(lengths, periodic=True))


def honeycomb_network(n: int, *, seed: int = 0, finite: bool = True, gap: float = 0.1,
                      c_range: tuple[float, float] = (1.0, 2.0)) -> PoreNetwork:
    """The honeycomb network of a near-square triangular disk lattice with i.i.d. random throat sizes.

    The lattice has ``n`` disks per row and the even number of rows closest
    to ``n / sin(60 deg)`` (:func:`periodic_triangular_disks`); ``finite``
    takes the network of the whole periodic cell as a finite sub-box (faces
    ``x-`` ... ``y+``; images fill it), otherwise the periodic network. Each
    throat gets an independent uniform critical curvature in ``c_range`` and
    the matching exact 2D radius ``r = R_avg / C`` (gap ``2 r``); so the
    fraction of throats with ``C_crit <= C`` is a uniform bond occupation.
    """
    pack = periodic_triangular_disks(n, max(2, 2 * round(n / np.sqrt(3))), gap=gap)
    sub = tuple(np.ravel(np.column_stack([pack.box.origin, pack.box.upper]))) if finite else None
    net = extract_network(pack, sub_box=sub)
    c = np.random.default_rng(seed).uniform(*c_range, size=net.n_throats)
    r = net.r_avg / c
    return dataclasses.replace(net, throat_c_crit=c, throat_r_inscribed=r, throat_area=2.0 * r)
