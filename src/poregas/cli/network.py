"""``poregas network PACKING``: the pore network of a packing (3D spheres or 2D disks), written as JSON/CSV and plots.

Column names of the CSV files follow the packing's dimension: ``x, y[, z]``,
``shift_x, shift_y[, shift_z]`` (no ``shift_z`` or ``z`` in 2D), ``grain_0 ..
grain_d`` per pore and ``grain_0 .. grain_{d-1}`` per throat, ``open_xmin ..
open_ymax[, open_zmin, open_zmax]``. In 2D ``volume``/``cell_volume`` are
areas and a throat's ``area`` is its open gap length.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..io.files import write_csv, write_json
from . import _common

if TYPE_CHECKING:
    from ..network.job import NetworkConfig, NetworkJobResult
    from ..packing import Packing


def register(sub) -> None:
    """Add the ``network`` sub-command."""
    from ..network import DEFAULT_CONTACT_GAP

    p = sub.add_parser(
        "network",
        help="extract the (periodic or finite) Delaunay pore network of a packing",
        description="Extract the pore network of PACKING: Delaunay (or regular) cells are pores, faces are "
        "throats (inscribed radius, Eq. 1 critical curvature, open area), edges with a small grain gap are "
        "contacts. A 2D (disk) packing gives triangles as pores and gaps between disks as throats, entered "
        "exactly at C = 2 R_avg / gap. A periodic packing gives an infinite-acting network unless --sub-box is "
        "given. Writes network.json, pores.csv, throats.csv, contacts.csv (2D: x, y and shift_x, shift_y "
        "columns only) and throat-size plots.",
    )
    p.add_argument("packing", help="packing file (.xyzr text or .npz), read with poregas.packing.read_packing")
    p.add_argument("--sub-box", type=float, nargs="+", metavar="V",
                   help="XMIN XMAX YMIN YMAX [ZMIN ZMAX] (4 numbers for a 2D packing, 6 for 3D): finite network of the "
                   "cells whose centroids lie in this box (pores open to each face are marked)")
    p.add_argument("--tessellation", choices=("delaunay", "regular"), default="delaunay",
                   help="plain Delaunay of the centres (the paper) or the regular (power) tessellation (default delaunay)")
    p.add_argument("--contact-gap", type=_common.nonneg_float, default=DEFAULT_CONTACT_GAP,
                   help=f"grain pairs closer than this gap (fraction of R_avg) are contacts (default {DEFAULT_CONTACT_GAP})")
    p.add_argument("--npz", action="store_true", help="also save the whole network as network.npz (PoreNetwork.load)")
    p.add_argument("--vtk", action="store_true",
                   help="also write network.vtu for ParaView: pores as points (volume, r_inscribed), throats as lines "
                   "(r_inscribed, c_crit); a throat across the periodic cell is drawn to the image of its far pore")
    p.add_argument("--openpnm", action="store_true",
                   help="also write openpnm.npz, the network as OpenPNM 3 arrays: d = numpy.load('openpnm.npz'); "
                   "pn = openpnm.network.Network(conns=d['throat.conns'], coords=d['pore.coords']); pn.update(d)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    _common.add_common(p, "poregas-network")
    p.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> NetworkConfig:
    """The :class:`~poregas.network.job.NetworkConfig` of the parsed options (its refusals as UserError)."""
    from ..network.job import NetworkConfig

    try:
        return NetworkConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def load_packing(config) -> Packing:
    """The pack of a network or drain configuration, its sub-box checked, before any work (refusals as UserError)."""
    try:
        return config.load_packing()
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None


def write(result: NetworkJobResult, out: str | Path, *, npz: bool = False, plots: bool = True, vtk: bool = False,
          openpnm: bool = False) -> dict:
    """Write the files of ``poregas network`` for a :class:`~poregas.network.job.NetworkJobResult` into ``out``.

    ``network.json`` (:meth:`NetworkJobResult.summary`), ``pores.csv``,
    ``throats.csv``, ``contacts.csv``; ``network.npz`` if ``npz``; the throat-
    and pore-size figures if ``plots``; ``network.vtu`` if ``vtk``
    (:func:`poregas.io.write_network_vtk`); ``openpnm.npz`` if ``openpnm``
    (:func:`poregas.io.write_openpnm`). The folder must exist. Returns the
    summary. Cost: O(pores) for the files, about a second for the figures.
    """
    from ..network import face_names
    from ..network.network import FACE_WORDS

    out = Path(out)
    net = result.network
    summary = result.summary()
    write_json(out / "network.json", summary)
    axes = "xyz"[: net.dim]
    pores = {
        **{a: net.pore_coords[:, k] for k, a in enumerate(axes)},
        "volume": net.pore_volume, "r_inscribed": net.pore_r_inscribed, "cell_volume": net.pore_cell_volume,
        **{f"grain_{k}": net.pore_grains[:, k] for k in range(net.dim + 1)},
    }
    if not net.periodic:
        for face in face_names(net.dim):
            pores[f"open_{FACE_WORDS[face]}"] = net.pore_faces[face].astype(np.int64)
    write_csv(out / "pores.csv", pores)
    write_csv(out / "throats.csv", {
        "pore_a": net.throat_conns[:, 0], "pore_b": net.throat_conns[:, 1],
        **{f"shift_{a}": net.throat_shift[:, k] for k, a in enumerate(axes)},
        "r_inscribed": net.throat_r_inscribed, "c_crit": net.throat_c_crit, "area": net.throat_area,
        "centered": net.throat_centered.astype(np.int64),
        **{f"grain_{k}": net.throat_grains[:, k] for k in range(net.dim)},
    })
    sizes = np.diff(net.contact_pore_ptr)
    write_csv(out / "contacts.csv", {
        "grain_a": net.contact_grains[:, 0], "grain_b": net.contact_grains[:, 1],
        **{f"shift_{a}": net.contact_shift[:, k] for k, a in enumerate(axes)},
        "gap": net.contact_gap, "n_pores": sizes,
    })
    if npz:
        net.save(out / "network.npz")
    if vtk:
        from ..io.paraview import write_network_vtk

        write_network_vtk(out / "network.vtu", net)
    if openpnm:
        from ..io.openpnm import write_openpnm

        write_openpnm(out / "openpnm.npz", net)
    if plots:
        from ..plots import save_figure
        from ..plots.network import pore_size_figure, throat_size_figure

        save_figure(throat_size_figure(net), out / "throat_sizes.png")
        save_figure(pore_size_figure(net), out / "pore_sizes.png")
    return summary


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.network.job.network_job` -> :func:`write` -> print the summary."""
    from ..network.job import network_job

    config = config_from_args(args)
    pack = load_packing(config)
    out = _common.out_dir(args)
    try:
        result = network_job(config, packing=pack, progress=not args.quiet)
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    summary = write(result, out, npz=args.npz, plots=not args.no_plots, vtk=args.vtk, openpnm=args.openpnm)
    net = result.network
    kind = "periodic" if net.periodic else "finite"
    _common.say(
        args,
        f"{kind} {net.tessellation} network of {pack.n} grains in {result.seconds:.2f} s: {net.n_pores} pores, "
        f"{net.n_throats} throats, {net.n_contacts} contacts; neighbours {summary['neighbours_min']}-"
        f"{summary['neighbours_max']}; porosity {summary['porosity_from_pores']:.4f} (pores) / "
        f"{summary['porosity_from_grains']:.4f} (grains); {net.n_negative_pores} negative pores; "
        f"median throat r/R_avg {summary['throat_r_median']:.3f} -> {out}/",
    )
    return 0
