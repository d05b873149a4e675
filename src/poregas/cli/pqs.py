"""``poregas pqs``: level-set PQS drainage / imbibition in a geometry, a pack sub-box or an image.

Writes ``pqs.csv`` (one row per curvature step), ``summary.json``
(``entry_curvature``, ``dx``, ...), ``result.npz``, plots (C–Sw curve, interface
snapshots) and snapshots of phi (``snapshots/phi_NNNN.npz`` and ``.vti``, listed
by ``snapshots/phi.pvd`` as a ParaView time series over the step number, with
``psi.vti`` once). With ``--throats PACKING`` it computes the PQS entry
curvature of sampled network throats instead and writes ``throats.csv``.

``--method morphological`` runs the inscribed-sphere drainage instead of PQS
(same options, same files; drainage only, a whole curve in seconds, not
checkpointed); ``--warm-start`` runs it first and starts PQS below its entry
from its invaded region.

The run checkpoints after every curvature step in ``<out>/checkpoint``; rerunning
the same command with the same ``--out`` resumes from the last finished step
(after Ctrl-C too). A checkpoint of another run (other input, options or poregas
version) is refused; a run that starts afresh first removes the files an earlier
pqs run left in ``--out`` and says so.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..io.files import write_csv, write_json
from ..levelset.job import GEOMETRIES, OPTION_USERS, check_option_users
from . import _common

if TYPE_CHECKING:
    from ..levelset.job import PQSConfig, PQSJobResult
    from ..levelset.throats_job import ThroatsConfig, ThroatsJobResult

__all__ = ["GEOMETRIES", "OPTION_USERS", "OUTPUT_FILES", "config_from_args", "register", "run", "throats_config_from_args",
           "write", "write_throats"]

#: Files a ``pqs`` run writes in ``--out`` (besides ``snapshots/phi_NNNN.{npz,vti}`` and ``checkpoint/``).
OUTPUT_FILES = ("pqs.csv", "summary.json", "result.npz", "psi.vti", "snapshots/phi.pvd", "pqs_curve.png",
                "interfaces_drainage.png",
                "interfaces_imbibition.png", "slice_final.png", "nw_surface_breakthrough.png", "w_surface_final.png",
                "throats.csv", "throats.png", "checkpoint/pqs_checkpoint.npz")


def _finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return v


def register(sub) -> None:
    """Add the ``pqs`` sub-command."""
    p = sub.add_parser(
        "pqs",
        help="level-set PQS drainage/imbibition (exact test geometries, pack sub-boxes, images, throats)",
        description="Progressive quasi-static drainage and imbibition by the level-set method (paper Eq. 2-4) "
        "in a built-in geometry, a sub-box of a packing or a segmented image; or the PQS entry curvature of "
        "sampled network throats (--throats). Writes pqs.csv, summary.json, result.npz, plots and phi snapshots "
        "(.npz, .vti). Curvatures are kappa = 1/r1 + 1/r2 in 1/length; C = kappa R is reported beside them.",
    )
    src = p.add_mutually_exclusive_group()  # one is required; checked in run() so --config can supply it
    src.add_argument("--geometry", choices=GEOMETRIES, help="a built-in geometry")
    src.add_argument("--packing", metavar="FILE", help="a packing file (use with --sub-box)")
    src.add_argument("--image", metavar="FILE",
                     help="a segmented two-valued image: .npy, .tif/.tiff stack, or raw (--shape, --dtype); the LARGER "
                          "value is grain unless --grain-value says otherwise (PoreSpy's True = pore is the opposite: "
                          "use --grain-value 0)")
    src.add_argument("--throats", metavar="PACKING", help="PQS entry curvature of --sample throats of this pack's network")
    g = p.add_argument_group("geometry options")
    g.add_argument("--gap", type=_common.nonneg_float, help="gap2d: disk gap (default 0.5); throat3: sphere gap G (default 0)")
    g.add_argument("--radius", type=_common.positive_float,
                   help="gap2d, slit2d, tube3d, throat3, fracture2d: grain / tube radius R (default 1)")
    g.add_argument("--width", type=_common.positive_float, help="slit2d: slit width W (default 0.5)")
    g.add_argument("--gaps", type=_common.positive_float, nargs="+", help="fracture2d: throat apertures in flow order (default 0.6 0.45 0.3)")
    g.add_argument("--sub-box", type=float, nargs="+", metavar="V",
                   help="--packing: XMIN XMAX YMIN YMAX [ZMIN ZMAX]; --throats: the network's sub-box (needed for a finite pack)")
    g.add_argument("--shape", type=_common.positive_int, nargs="+", help="--image raw files: size per axis, x fastest")
    g.add_argument("--dtype", help="--image raw files: voxel type, native byte order: uint8 (default), int8, uint16, "
                                   "int16, uint32, int32, float32 or float64")
    g.add_argument("--grain-value", type=_finite_float, metavar="V",
                   help="--image: the voxel value that is grain (default: the larger of the two values)")
    g.add_argument("--length-scale", type=_common.positive_float, help="R of C = kappa R for --image (default: dx)")
    g.add_argument("--sample", type=_common.positive_int, help="--throats: number of throats (default 10)")
    g.add_argument("--seed", type=_common.seed, help="--throats: seed of the throat sample (default 0)")
    n = p.add_argument_group("PQS options")
    n.add_argument("--dx", type=_common.positive_float, help="grid spacing (default: per geometry; voxel size for --image)")
    n.add_argument("--cycle", choices=("drainage", "imbibition", "both"), default="drainage")
    n.add_argument("--dkappa", type=_common.positive_float, help="curvature step (default: per geometry)")
    n.add_argument("--curvature-start", type=_common.positive_float, help="first curvature (default: per geometry; Eq. 3 for packs)")
    n.add_argument("--kappa-max", type=_common.positive_float, help="drainage ends past this curvature (default: at breakthrough)")
    n.add_argument("--kappa-min", type=_common.nonneg_float, help="imbibition ends below this curvature")
    n.add_argument("--max-steps", type=_common.positive_int, default=400, help="cap on curvature steps (default 400)")
    n.add_argument("--inlet", default=None, help="non-wetting inlet face (default x-)")
    n.add_argument("--outlet", default=None, help="wetting outlet face (default x+)")
    n.add_argument("--open-faces", action="store_true", help="all faces open to flow (Fig. 14); finney75 default")
    n.add_argument("--sw-tol", type=_common.positive_float, default=1e-4,
                   help="steady state: Sw changes by less than this, net since the start of one of the last three "
                        "--windows (default 1e-4)")
    n.add_argument("--window", type=_common.positive_int, default=60, help="iterations between steady-state checks (default 60)")
    n.add_argument("--creep-tol", type=_common.positive_float,
                   help="steady state: the interface moves by less than this many cells net over that lag, no cell "
                        "changes sign, for two windows in a row (default 0.01)")
    n.add_argument("--max-stride", type=_common.positive_int,
                   help="adaptive curvature steps: up to this many --dkappa rungs a step where Sw barely changes; a "
                        "step with an event, a trapping or an Sw change over 0.02 is redone as one rung (default 1)")
    n.add_argument("--stages", type=_common.positive_int,
                   help="Eq. 2 by RKL2 super steps of up to N stages over the same pseudo-time (default 1: Euler "
                        "steps); each reaches at most the pressure term's CFL step, about 2/(C dx) Euler steps")
    n.add_argument("--snapshot-every", type=_common.positive_int, help="keep phi every N steps (default 1 in 2D, 5 in 3D)")
    n.add_argument("--no-vtk", action="store_true", help="do not write .vti snapshots (nor their phi.pvd series)")
    n.add_argument("--method", choices=("pqs", "morphological"), default="pqs",
                   help="pqs: the level-set PQS (default); morphological: inscribed-sphere drainage (balls of radius "
                        "(d-1)/kappa that fit and reach the inlet, with trapping), drainage only, seconds a curve")
    n.add_argument("--warm-start", action="store_true",
                   help="PQS: run the morphological drainage first and start the ladder below its entry, from its "
                        "invaded region (a first step that already breaks through is repeated cold)")
    n.add_argument("--warm-fraction", type=_common.positive_float, metavar="F",
                   help="--warm-start: start below F times the morphological entry (default 1 in 2D, 0.5 in 3D: "
                        "bounds of the PQS entry; larger F starts nearer it), in (0, 1]")
    _common.add_common(p, "poregas-pqs")
    p.set_defaults(func=run, resumable=True)


# ---------------------------------------------------------------------------
def _check_options(args: argparse.Namespace) -> None:
    """Refuse input options the chosen input ignores (:func:`~poregas.levelset.job.check_option_users`)."""
    try:
        check_option_users(vars(args))
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None


def _write_snapshots(out: Path, geo, res, write_vtk: bool) -> list[str]:
    from ..io.vtk import write_vti
    from ..io.vtk_series import VTKSeries

    snap_dir = out / "snapshots"
    series = VTKSeries(snap_dir, "phi", kind="vti")  # the .vti snapshots as a time series (time: the step)
    written = []
    origin = [o + 0.5 * geo.grid.dx for o in geo.grid.origin]
    if write_vtk:
        write_vti(out / "psi.vti", {"psi": geo.psi.astype(np.float32)}, spacing=geo.grid.dx, origin=origin)
    import io

    from ..io.files import atomic_write

    for step in sorted(res.snapshots):
        phi = np.asarray(res.snapshots[step], dtype=np.float32).reshape(geo.psi.shape)
        buf = io.BytesIO()
        np.savez_compressed(buf, phi=phi, step=step, dx=geo.grid.dx, origin=np.asarray(geo.grid.origin))
        atomic_write(snap_dir / f"phi_{step:04d}.npz", buf.getvalue())
        if write_vtk:
            nw = ((phi < 0) & (geo.psi < 0)).astype(np.uint8)
            write_vti(snap_dir / f"phi_{step:04d}.vti", {"phi": phi, "nonwetting": nw}, spacing=geo.grid.dx, origin=origin)
            series.add(step, f"phi_{step:04d}.vti")
        written.append(f"phi_{step:04d}")
    return written


def _plots(out: Path, geo, res) -> list[str]:
    from ..levelset.policy import breakthrough_snapshot_step, interface_snapshot_steps
    from ..plots import save_figure
    from ..plots.levelset import interface_render_figure, interfaces_2d_figure, pqs_curve_figure, slice_figure

    R = geo.length_scale
    made = []
    fig = pqs_curve_figure(res.curve, length_scale=R, entry_curvature=res.entry_curvature,
                           title=f"{geo.name}: C = κR, R = {R:g}, dx = {geo.grid.dx:.3g}")
    save_figure(fig, out / "pqs_curve.png")
    made.append("pqs_curve.png")
    steps = list(np.asarray(res.curve["step"]).astype(int))
    if geo.dim == 2:
        # Fig. 11: the start and the states either side of each event, per cycle
        for kind in ("drainage", "imbibition"):
            pick = interface_snapshot_steps(res.curve, res.snapshots, kind)
            if not pick:
                continue
            phis = [np.asarray(res.snapshots[s]).reshape(geo.psi.shape) for s in pick]
            k = np.asarray(res.curve["curvature"], float)
            labels = [f"C = {k[steps.index(s)] * R:.2f}" for s in pick]
            fig = interfaces_2d_figure(geo.psi, geo.grid, phis, labels=labels,
                                       title=f"{kind}: interfaces before/after events (green, red alternating)")
            save_figure(fig, out / f"interfaces_{kind}.png")
            made.append(f"interfaces_{kind}.png")
    else:
        phi = np.asarray(res.phi).reshape(geo.psi.shape)
        save_figure(slice_figure(geo.psi, phi, geo.grid, axis=2), out / "slice_final.png")
        made.append("slice_final.png")
        bt = breakthrough_snapshot_step(res.curve, res.snapshots)
        if bt is not None:
            phib = np.asarray(res.snapshots[bt]).reshape(geo.psi.shape)
            save_figure(interface_render_figure(geo.psi, phib, geo.grid, phase="nw",
                                                title="non-wetting surface at breakthrough (red: fluid-fluid, grey: fluid-solid)"),
                        out / "nw_surface_breakthrough.png")
            made.append("nw_surface_breakthrough.png")
        save_figure(interface_render_figure(geo.psi, phi, geo.grid, phase="w"), out / "w_surface_final.png")
        made.append("w_surface_final.png")
    return made


def config_from_args(args: argparse.Namespace) -> PQSConfig:
    """The :class:`~poregas.levelset.job.PQSConfig` of the parsed options (its refusals as UserError)."""
    from ..levelset.job import PQSConfig

    try:
        return PQSConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def throats_config_from_args(args: argparse.Namespace) -> ThroatsConfig:
    """The :class:`~poregas.levelset.throats_job.ThroatsConfig` of the parsed options (refusals as UserError)."""
    from ..levelset.throats_job import ThroatsConfig

    try:
        return ThroatsConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def write_throats(result: ThroatsJobResult, out: str | Path) -> dict:
    """Write the files of ``pqs --throats`` into ``out``: ``throats.csv``, ``throats.png``, ``summary.json``.

    Returns the summary (:meth:`ThroatsJobResult.summary`). The folder must
    exist. Cost: one small figure.
    """
    from ..plots import save_figure
    from ..plots.levelset import throat_scatter_figure

    out = Path(out)
    table = result.table
    table.save(out / "throats.csv")
    c = table.columns
    save_figure(throat_scatter_figure(c["c_eq1"], c["c_pqs"], c_inscribed=c["c_inscribed"],
                                      fitted_constant=table.fitted_constant,
                                      title=f"{c['throat'].size} throats of {Path(result.config.throats).name}"),
                out / "throats.png")
    summary = result.summary()
    write_json(out / "summary.json", summary)
    return summary


def _run_throats(args: argparse.Namespace, config: ThroatsConfig, out: Path) -> int:
    """:func:`~poregas.levelset.throats_job.throats_job` -> :func:`write_throats` -> print the summary."""
    from ..levelset.throats_job import throats_job

    try:
        result = throats_job(config, progress=not args.quiet)
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    summary = write_throats(result, out)
    _common.say(args, f"{summary['n_entered']}/{summary['n_throats']} throats entered; fitted constant "
                      f"{result.table.fitted_constant:.3f} (Eq. 1: 1.6), rms {result.table.fit_rms:.3f} "
                      f"-> {out}/throats.csv")
    return 0


def write(job: PQSJobResult, out: Path, *, write_vtk: bool = True) -> dict:
    """Write a finished PQS job into ``out``: pqs.csv, result.npz, snapshots, plots, summary.json; returns the summary."""
    res, geo = job.result, job.geometry
    curve = {k: (np.asarray(v).astype(int) if np.asarray(v).dtype == bool else np.asarray(v))
             for k, v in res.curve.items()}
    write_csv(out / "pqs.csv", curve)
    res.save(out / "result.npz")
    snaps = _write_snapshots(out, geo, res, write_vtk)
    plots = _plots(out, geo, res)
    summary = job.summary()
    summary |= {"snapshots": snaps, "plots": plots, "seconds_this_run": job.seconds}
    write_json(out / "summary.json", summary)
    return summary


def _report(args: argparse.Namespace, job, summary: dict, out: Path) -> None:
    res, geo = job.result, job.geometry
    R = geo.length_scale
    exact = geo.exact_entry_curvature
    msg = f"{geo.name}: {res.n_steps} {'levels' if job.plan.config.method == 'morphological' else 'steps'}, "
    if np.isfinite(res.entry_curvature):
        msg += f"entry kappa = {res.entry_curvature:.4g} (C = {res.entry_curvature * R:.4g})"
        if exact:
            msg += f", exact {exact:.4g} ({100 * summary['entry_relative_error']:+.2f} %)"
    else:
        drained = res.curve["curvature"][res.curve["cycle"] == "drainage"] if res.n_steps else []
        msg += f"no breakthrough up to kappa = {max(drained, default=float('nan')):.4g}"
        if exact:
            msg += f" (the narrowest throat opens at {exact:.4g})"
    warm = job.plan.warm
    if warm is not None and warm.start is not None:
        msg += (f"; warm start at kappa = {warm.start:.4g} below the morphological entry {warm.morph_entry:.4g}"
                + (" (its first step broke through: run cold)" if warm.fallback else ""))
    elif warm is not None:
        msg += "; no warm start (the morphological pass did not break through)"
    _common.say(args, msg + f" -> {out}/pqs.csv")


def run(args: argparse.Namespace) -> int:
    """Parse -> :func:`~poregas.levelset.job.plan_pqs` / :func:`~poregas.levelset.job.run_plan` -> :func:`write`.

    The run resumes a checkpoint in ``--out/checkpoint``. A run that does not
    resume first removes the files an earlier pqs run left in ``--out``
    (:data:`OUTPUT_FILES` and ``snapshots/phi_NNNN.*``), and says so. A
    KeyboardInterrupt propagates with the last finished step checkpointed.
    """
    from ..io.checkpoint import CheckpointMismatch
    from ..levelset.job import plan_pqs, run_plan
    from ..levelset.memory import GridTooLarge

    if not (args.geometry or args.packing or args.image or args.throats):
        raise _common.UserError("give one of --geometry, --packing, --image or --throats")
    _check_options(args)
    if args.throats:
        args.resumable = False  # no checkpoint: Ctrl-C must not promise a resume
        config = throats_config_from_args(args)
        return _run_throats(args, config, _common.out_dir(args))
    config = config_from_args(args)
    out = _common.out_dir(args)
    config = dataclasses.replace(config, checkpoint_dir=str(out / "checkpoint"), progress=not args.quiet)
    try:
        plan = plan_pqs(config, on_warning=lambda text: print(f"poregas pqs: warning: {text}", file=sys.stderr))
        sim = plan.simulation()
        if sim.resumes():
            _common.say(args, f"resuming the run checkpointed in {out / 'checkpoint'}")
        else:
            _common.say_cleared(args, "pqs", out, _common.clear_outputs(out, OUTPUT_FILES))
        job = run_plan(plan, sim)
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except GridTooLarge as exc:
        raise _common.UserError(exc.message("--dx")) from None
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    summary = write(job, out, write_vtk=not args.no_vtk)
    _report(args, job, summary, out)
    return 0
