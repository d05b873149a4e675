"""Packings, pore networks and drainages as ParaView files: VTK UnstructuredGrid (``.vtu``) and a ``.pvd`` series.

The files are :func:`poregas.io.vtk.write_vtu` files, so meshio reads them as
well as ParaView. What they hold and how ParaView shows it:

packing (:func:`write_packing_vtk`)
    One point and one vertex cell per grain at its centre (2D: z = 0); point
    arrays ``radius`` (the active scalar) and ``grain`` (its index in the
    packing file). *Glyph* (Sphere, Scale Array ``radius``, Scale Factor 2)
    draws the grains to size; the *Point Gaussian* representation with
    Scale Array ``radius`` does it in one click.
network (:func:`write_network_vtk`)
    Pores as points at their centroids with ``r_inscribed`` (the active
    scalar), ``volume``, ``pore`` (its row in ``pores.csv``) and ``image``;
    a finite network adds ``open_xmin`` ... (1 for a pore open to that face).
    Throats as line cells with ``r_inscribed``, ``c_crit`` (closed throats,
    ``r <= 0``, have an infinite C_crit, written as NaN so that ParaView's
    colour range stays finite), ``area`` and ``periodic``; cell k is row k of
    ``throats.csv``. Glyphs scaled by ``r_inscribed`` show the pores;
    *Extract Surface* then *Tube* (Vary Radius by ``r_inscribed``, absolute)
    the throats.
periodic throats
    A throat that crosses the periodic cell (non-zero shift) is drawn from its
    first pore to the *image* of its second pore across the cell
    (``coords[b] + shift * L``), so it keeps its length and direction and no
    line spans the box. Each such image is one extra point after the pores,
    ``image = 1``, carrying the data of the pore it copies (``pore`` names it);
    a *Threshold* on ``image`` (0 to 0) hides them.
drainage (:func:`write_drainage_vtk`)
    The network above at each curvature step, as ``name_NNNNN.vtu`` frames of a
    ``name.pvd`` collection whose time is the dimensionless curvature
    ``C = kappa R_avg`` (ParaView's time slider plays the drainage). Point array
    ``state``: 0 gas, 1 connected water (on a cluster that wraps the cell or
    reaches the outlet), 2 trapped water (:meth:`DrainageResult.pore_states`);
    cell array ``state`` of the throats: 0 gas (invaded: both pores gas and
    ``C >= C_crit``), otherwise the water of its wet pores, 1 if one of them is
    connected, else 2 (a throat between two gas pores that the gas has not
    entered, ``C < C_crit``, counts as 2). A step at which no state changes
    writes no frame: ParaView holds a frame until the next one's time, so the
    series shows every step's state.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .vtk import write_vtu
from .vtk_series import VTKSeries

if TYPE_CHECKING:
    from ..drainage.result import DrainageResult
    from ..network import PoreNetwork
    from ..packing import Packing

__all__ = ["NetworkDrawing", "network_drawing", "throat_states", "write_drainage_vtk", "write_network_vtk",
           "write_packing_vtk"]


def write_packing_vtk(path: str | os.PathLike, packing: Packing, *, encoding: str = "raw") -> Path:
    """Write the grains of ``packing`` as points with a ``radius`` array (and vertex cells) to a ``.vtu`` file.

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``packing.vtu``; written atomically.
    packing : Packing
        2D or 3D, periodic or finite; centres as stored (wrapped into a periodic cell).
    encoding : {"raw", "base64"}

    Returns
    -------
    Path

    Notes
    -----
    O(n) time and memory, about 50 bytes a grain on disk.
    """
    n = packing.n
    return write_vtu(path, packing.centers,
                     point_data={"radius": packing.radii, "grain": np.arange(n, dtype=np.int64)},
                     cells={"vertex": np.arange(n, dtype=np.int64)[:, None]}, encoding=encoding)


@dataclass
class NetworkDrawing:
    """The points and lines that draw a pore network (module docstring: periodic throats go to images).

    Attributes
    ----------
    points : ndarray (P, d)
        The pore centroids (rows ``0 .. Np-1``), then the far-pore images of the
        throats that cross the cell, each ``(pore, shift)`` once, sorted by pore
        then shift.
    pore : ndarray of int64 (P,)
        The pore each point shows.
    image : ndarray of bool (P,)
        True for the images (points ``Np ..``).
    lines : ndarray of int64 (Nt, 2)
        The two points of each throat, in throat order.
    """

    points: np.ndarray
    pore: np.ndarray
    image: np.ndarray
    lines: np.ndarray


def network_drawing(net: PoreNetwork) -> NetworkDrawing:
    """The points and lines of :class:`NetworkDrawing` for ``net``: every throat a line of its true length.

    A throat ``(a, b)`` with shift ``s`` goes from pore ``a`` to ``coords[b] + s * L``
    (``L`` the cell lengths); without a shift (all throats of a finite network)
    to pore ``b`` itself. O(Nt log Nt) for the unique images.
    """
    coords = np.asarray(net.pore_coords, dtype=float)
    conns = np.asarray(net.throat_conns, dtype=np.int64)
    shift = np.asarray(net.throat_shift, dtype=np.int64).reshape(conns.shape[0], -1)
    n = coords.shape[0]
    lines = conns.copy()
    crossing = np.flatnonzero(np.any(shift != 0, axis=1))
    keys = np.column_stack([conns[crossing, 1], shift[crossing]])
    images, inverse = np.unique(keys, axis=0, return_inverse=True)
    lines[crossing, 1] = n + inverse.reshape(-1)
    lengths = np.asarray(net.box.lengths, dtype=float)
    image_points = coords[images[:, 0]] + images[:, 1:] * lengths if images.size else np.zeros((0, coords.shape[1]))
    pore = np.concatenate([np.arange(n, dtype=np.int64), images[:, 0].astype(np.int64)])
    image = np.concatenate([np.zeros(n, bool), np.ones(images.shape[0], bool)])
    return NetworkDrawing(np.vstack([coords, image_points]), pore, image, lines)


def write_network_vtk(path: str | os.PathLike, net: PoreNetwork, *, encoding: str = "raw") -> Path:
    """Write ``net`` as pores (points) and throats (lines) with their geometry to a ``.vtu`` file.

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``network.vtu``; written atomically.
    net : PoreNetwork
        Periodic or finite, 2D or 3D.
    encoding : {"raw", "base64"}

    Returns
    -------
    Path

    Notes
    -----
    Arrays and drawing in the module docstring. O(Np + Nt log Nt) time, about
    60 bytes a pore and 50 a throat on disk.
    """
    from ..network.network import FACE_WORDS

    d = network_drawing(net)
    p = d.pore
    point_data = {"r_inscribed": net.pore_r_inscribed[p], "volume": net.pore_volume[p], "pore": p, "image": d.image}
    if not net.periodic:
        point_data.update({f"open_{FACE_WORDS[face]}": mask[p] for face, mask in net.pore_faces.items()})
    c_crit = np.asarray(net.throat_c_crit, dtype=float)
    cell_data = {"r_inscribed": net.throat_r_inscribed, "c_crit": np.where(np.isfinite(c_crit), c_crit, np.nan),
                 "area": net.throat_area, "periodic": d.lines[:, 1] >= net.n_pores}
    return write_vtu(path, d.points, point_data=point_data, cells={"line": d.lines}, cell_data=cell_data,
                     encoding=encoding)


def throat_states(pore_state: np.ndarray, invaded: np.ndarray, conns: np.ndarray) -> np.ndarray:
    """The throats' ``state`` of a drainage frame from its pores' states (module docstring), uint8 (Nt,).

    Parameters
    ----------
    pore_state : ndarray of uint8 (Np,)
        :meth:`DrainageResult.pore_states` of the step.
    invaded : ndarray of bool (Nt,)
        Throats holding gas at the step.
    conns : ndarray of int (Nt, 2)
    """
    from ..drainage.result import CONNECTED_WATER, GAS, TRAPPED_WATER

    ends = pore_state[conns]
    out = np.where(np.any(ends == CONNECTED_WATER, axis=1), CONNECTED_WATER, TRAPPED_WATER).astype(np.uint8)
    out[invaded] = GAS
    return out


def write_drainage_vtk(folder: str | os.PathLike, net: PoreNetwork, drainage: DrainageResult, *,
                       name: str = "drainage", encoding: str = "raw") -> VTKSeries:
    """Write the drainage of ``net`` as a ParaView time series: the network coloured by state at each step.

    Parameters
    ----------
    folder : path-like
        Where ``name.pvd`` and its frames ``name_NNNNN.vtu`` go (created if missing).
    net : PoreNetwork
        The network that was drained.
    drainage : DrainageResult
        Its drainage (:func:`poregas.drainage.drain`).
    name : str
        Base name of the files.
    encoding : {"raw", "base64"}

    Returns
    -------
    VTKSeries
        The series written; ``frames`` lists ``(curvature, file)``.

    Raises
    ------
    ValueError
        If ``drainage`` is not of a network with ``net``'s pore count.

    Notes
    -----
    One frame at the first step and at each later step where a pore or throat
    changes state (a drained pore, water cut off from escape, an invaded
    throat); at most one per step. Each frame is the whole network (about what
    :func:`write_network_vtk` writes): a 2,000-grain pack's periodic network
    takes about 1 MB a frame. O(frames x (Np + Nt)) time.
    """
    from ..analysis.observables import throat_invasion_step

    if drainage.drain_step.shape != (net.n_pores,):
        raise ValueError(f"write_drainage_vtk: the drainage has {drainage.drain_step.size} pores, "
                         f"the network {net.n_pores}")
    curvature = drainage.curve["curvature"]
    n_steps = curvature.size
    invaded_at = throat_invasion_step(net, curvature, drainage.drain_step)
    wet_until = np.where(drainage.connected_until < drainage.drain_step, drainage.connected_until, -1)
    events = np.concatenate([drainage.drain_step, wet_until, invaded_at])
    steps = np.union1d([0], events[(events > 0) & (events < n_steps)])
    d = network_drawing(net)
    series = VTKSeries(folder, name, encoding=encoding, kind="vtu")
    for s in steps:
        state = drainage.pore_states(int(s))
        throats = throat_states(state, invaded_at <= s, net.throat_conns)
        series.write(float(curvature[s]), d.points, point_data={"state": state[d.pore], "image": d.image},
                     cells={"line": d.lines}, cell_data={"state": throats})
    return series
