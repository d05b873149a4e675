"""``poregas drain PACKING``: quasi-static drainage with trapping of a packing's pore network."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.files import write_csv, write_json
from ..packing.box import FACES
from . import _common

if TYPE_CHECKING:
    from ..drainage.job import DrainConfig, DrainJobResult

_FACES = tuple(FACES)


def register(sub) -> None:
    """Add the ``drain`` sub-command."""
    p = sub.add_parser(
        "drain",
        help="drain the pore network of a packing (trapping, wrapping escape, pendular rings)",
        description="Extract the pore network of PACKING (periodic = infinite-acting unless --sub-box) and "
        "drain it quasi-statically: gas enters from source pores as the curvature rises; water is trapped "
        "unless its cluster wraps the periodic cell (or reaches the outlet face). Writes drainage.csv, "
        "summary.json and plots.",
    )
    p.add_argument("packing", help="packing file (.xyzr text or .npz)")
    p.add_argument("--sources", type=_common.positive_int, default=5, help="number of random gas source pores (default 5)")
    p.add_argument("--seed", type=_common.seed, default=0, help="seed of the source choice (default 0)")
    p.add_argument("--dc", type=_common.nonneg_float, default=0.05,
                   help="curvature step (default 0.05); 0 = infinitesimal steps (one row per drainage curvature)")
    p.add_argument("--no-rings", action="store_true", help="connect water through throats only (no pendular rings)")
    p.add_argument("--c-irreducible", type=_common.positive_float, default=None, metavar="C",
                   help="curvature (1/R_avg) at which the irreducible Sw with rings takes the ring water "
                   "(default 15, past the end of drainage of any pack measured)")
    p.add_argument("--sub-box", type=float, nargs="+", metavar="V",
                   help="XMIN XMAX YMIN YMAX [ZMIN ZMAX] (4 numbers for a 2D packing, 6 for 3D): finite network of "
                   "this sub-box (inlet/outlet faces apply)")
    p.add_argument("--inlet", choices=_FACES, help="finite networks: gas enters through this face (default x-; "
                   "z-/z+ in 3D only)")
    p.add_argument("--outlet", choices=_FACES, help="finite networks: water leaves through this face (default x+)")
    p.add_argument("--tessellation", choices=("delaunay", "regular"), default="delaunay",
                   help="plain Delaunay (the paper) or regular (weighted) tessellation (default delaunay)")
    p.add_argument("--contact-gap", type=_common.nonneg_float, default=None,
                   help="grain gap (fraction of R_avg) up to which a pair holds a ring/bridge (network default)")
    p.add_argument("--vtk", action="store_true",
                   help="also write vtk/drainage.pvd for ParaView: the network at each curvature step (time = C) "
                   "with pore and throat 'state' 0 gas, 1 connected water, 2 trapped water (a frame at each step where "
                   "a state changes, about 80 bytes a pore: 1 MB for a 2000-grain pack)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    _common.add_common(p, "poregas-drain")
    p.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> DrainConfig:
    """The :class:`~poregas.drainage.job.DrainConfig` of the parsed options (its refusals as UserError)."""
    from ..drainage.job import DrainConfig

    try:
        return DrainConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def write(result: DrainJobResult, out: str | Path, *, plots: bool = True, vtk: bool = False) -> dict:
    """Write the files of ``poregas drain`` for a :class:`~poregas.drainage.job.DrainJobResult` into ``out``.

    ``drainage.csv`` (the curve), ``summary.json`` (:meth:`DrainJobResult.summary`)
    and, if ``plots``, ``drainage_curve.png``, ``throat_cdf.png``,
    ``interfaces.png``; if ``vtk``, ``vtk/drainage.pvd`` and its frames
    ``vtk/drainage_NNNNN.vtu`` (:func:`poregas.io.write_drainage_vtk`). The
    folder must exist. Returns the summary. Cost: the curve's rows, about a
    second for the figures, O(frames x network) for the VTK frames.
    """
    out = Path(out)
    write_csv(out / "drainage.csv", result.drainage.curve)
    summary = result.summary()
    write_json(out / "summary.json", summary)
    if plots:
        from ..plots.drainage import plot_all

        plot_all(result.drainage, result.network, out)
    if vtk:
        from ..io.paraview import write_drainage_vtk

        write_drainage_vtk(out / "vtk", result.network, result.drainage)
    return summary


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.drainage.job.drain_job` -> :func:`write` -> print the summary."""
    from ..drainage.job import drain_job
    from .network import load_packing

    config = config_from_args(args)
    pack = load_packing(config)
    out = _common.out_dir(args)
    try:
        result = drain_job(config, packing=pack, progress=not args.quiet)
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    for text in result.warnings:
        print(f"warning: {text}", file=sys.stderr)
    write(result, out, plots=not args.no_plots, vtk=args.vtk)
    res, net = result.drainage, result.network
    _common.say(args, (
        f"drained {'finite' if result.finite else 'periodic'} network: {net.n_pores} pores, {net.n_throats} throats; "
        f"threshold C = {res.threshold_curvature:.3g}, gas wraps/breaks through at C = {res.wrap_curvature:.3g}, "
        f"Sw_irr = {res.sw_irreducible_pores:.3f} in pores, {res.sw_irreducible_with_rings:.3f} with ring water at "
        f"C = {res.c_irreducible:g} ({'ring' if res.rings else 'throat'} connectivity); "
        f"throats open / invaded at threshold {res.throats_open_at_threshold:.2f} / "
        f"{res.throats_invaded_at_threshold:.2f}  -> {out}"
    ))
    return 0
