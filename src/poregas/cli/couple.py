"""``poregas couple``: PQS drainage coupled with grain displacement (the paper's Fig. 22-25)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..io.files import write_csv, write_json
from . import _common

#: the columns of pqs.csv, then the grain columns of each step
PQS_COLUMNS = ("step", "curvature", "sw", "area_fluid_fluid", "area_fluid_solid", "components_w", "components_nw",
               "event")


def register(sub) -> None:
    """Add the ``couple`` sub-command."""
    from ..coupled.job import COUPLE_GEOMETRIES

    p = sub.add_parser(
        "couple", help="PQS drainage with grains pushed by the gas (kinematic steps 1-4 of the paper)",
        description="Level-set PQS drainage; after each converged curvature step the grains touching the gas move "
        "by s = 4 r (1 - r) C f (r: gas-wetted fraction of the grain surface, f: direction of the gas normal "
        "integral) unless a centre distance would fall below 0.8 of the radii sum. Writes couple.csv, grains.csv, "
        "summary.json, plots, an animation and snapshots.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--geometry", choices=COUPLE_GEOMETRIES, help="the paper's packs (Fig. 22, Fig. 24)")
    src.add_argument("--packing", metavar="FILE", help="any 2D/3D packing file (with --sub-box for a window)")
    p.add_argument("--sub-box", type=float, nargs="+", metavar="V", help="XMIN XMAX YMIN YMAX [ZMIN ZMAX] of --packing")
    p.add_argument("--c-move", type=_common.nonneg_float, default=0.02, metavar="C",
                   help="C of s = 4 r (1 - r) C f, in units of R (the mean grain radius; 1 for the paper packs) (default 0.02)")
    p.add_argument("--stationary", action="store_true", help="grains do not move (C = 0; the plain PQS run)")
    p.add_argument("--dx", type=_common.positive_float, help="grid spacing (default 0.04 R triangular, 0.08 R otherwise)")
    p.add_argument("--nx", type=_common.positive_int, default=8, help="triangular-offset: disks per row (default 8)")
    p.add_argument("--ny", type=_common.positive_int, default=7, help="triangular-offset: rows (default 7)")
    p.add_argument("--gap", type=_common.positive_float, default=0.18, help="triangular-offset: surface gap / R (default 0.18)")
    p.add_argument("--dkappa", type=_common.positive_float, help="curvature step (default 0.1 / R)")
    p.add_argument("--curvature-start", type=_common.positive_float, help="first curvature (default: Eq. 3 from a plane)")
    p.add_argument("--kappa-max", type=_common.positive_float, help="last curvature (default 14 / R triangular, 10 / R otherwise)")
    p.add_argument("--max-steps", type=_common.positive_int, default=400, help="cap on the curvature steps (default 400)")
    p.add_argument("--snapshot-every", type=_common.positive_int, help="keep phi every this many steps (default 1)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures and the animation")
    p.add_argument("--no-vtk", action="store_true", help="skip the VTK snapshots")
    _common.add_common(p, "poregas-couple")
    p.set_defaults(func=run, resumable=True)


def config_from_args(args: argparse.Namespace):
    """The :class:`~poregas.coupled.CoupleConfig` of the parsed options (refusals as UserError)."""
    from ..coupled.job import CoupleConfig

    opts = {k: getattr(args, k) for k in ("geometry", "packing", "sub_box", "c_move", "stationary", "dx", "nx", "ny",
                                          "gap", "dkappa", "curvature_start", "kappa_max", "max_steps",
                                          "snapshot_every")}
    opts["progress"] = not args.quiet
    try:
        return CoupleConfig.from_options(opts)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


#: Files a ``couple`` run writes in ``--out`` (besides ``snapshots/phi_NNNN.vti`` and ``checkpoint/``);
#: a fresh run removes them first, so its outputs never mix with an earlier run's.
OUTPUT_FILES = ("couple.csv", "grains.csv", "summary.json", "psi.vti", "couple_curve.png", "snapshots.png",
                "couple.gif")


def grains_table(result) -> dict[str, np.ndarray]:
    """``grains.csv``: per step and grain, the centre while the step relaxed and whether it moved after it."""
    n_steps, n = result.moved.shape
    d = result.positions.shape[2]
    step = np.repeat(np.arange(n_steps), n)
    cols = {"step": step, "grain": np.tile(np.arange(n), n_steps)}
    for k in range(d):
        cols["xyz"[k]] = result.positions[:n_steps, :, k].ravel()
    cols["moved"] = result.moved.ravel().astype(np.int64)
    return cols


def write(job, out: str | Path, *, plots: bool = True, write_vtk: bool = True) -> dict:
    """Write the files of ``poregas couple`` for a :class:`~poregas.coupled.CoupleJobResult` into ``out``.

    ``couple.csv`` (pqs.csv's columns plus ``grains_moved``, ``max_displacement``),
    ``grains.csv``, ``summary.json``; with ``plots`` ``couple_curve.png``, ``snapshots.png``
    (2-D) and ``couple.gif``; with ``write_vtk`` ``snapshots/phi_NNNN.vti`` and ``psi.vti``. Returns the summary.
    """
    out = Path(out)
    res, geo = job.result, job.geometry
    cv = res.curve
    write_csv(out / "couple.csv", {k: cv[k] for k in (*PQS_COLUMNS, "grains_moved", "max_displacement")})
    write_csv(out / "grains.csv", grains_table(res))
    summary = job.summary()
    write_json(out / "summary.json", summary)
    if write_vtk:
        from ..io.vtk import write_vti
        from ..levelset.solid import grain_levelset
        from ..packing.packing import Packing

        origin = [o + 0.5 * geo.grid.dx for o in geo.grid.origin]
        write_vti(out / "psi.vti", {"psi": geo.psi.astype(np.float32)}, spacing=geo.grid.dx, origin=origin)
        for s in sorted(res.pqs.snapshots):
            phi = np.asarray(res.pqs.snapshots[s], np.float32).reshape(geo.grid.shape)
            psi = grain_levelset(Packing(res.positions[s], res.radii, res.box), geo.grid).astype(np.float32)
            write_vti(out / "snapshots" / f"phi_{s:04d}.vti",
                      {"phi": phi, "psi": psi, "nonwetting": ((phi < 0) & (psi < 0)).astype(np.uint8)},
                      spacing=geo.grid.dx, origin=origin)
    if plots:
        from ..plots import save_figure
        from ..plots.coupled import couple_curves_figure, grains_snapshot_figure, write_animation

        label = "stationary" if res.c_move == 0 else f"coupled, C = {res.c_move:g}"
        save_figure(couple_curves_figure({label: res}, length_scale=res.length_scale), out / "couple_curve.png")
        if geo.grid.dim == 2 and res.pqs.snapshots:
            steps = sorted(res.pqs.snapshots)
            pick = sorted({steps[0], steps[len(steps) // 2], steps[-1]})
            save_figure(grains_snapshot_figure(res, geo.grid, pick), out / "snapshots.png")
            write_animation(res, geo.grid, out / "couple.gif")
    return summary


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.coupled.couple_job` -> :func:`write` -> print the summary."""
    import dataclasses

    from ..coupled.job import couple_job
    from ..io.checkpoint import CheckpointMismatch

    config = config_from_args(args)
    out = _common.out_dir(args)
    config = dataclasses.replace(config, checkpoint_dir=str(out / "checkpoint"))
    try:
        job = couple_job(config, on_fresh_run=lambda: _common.say_cleared(
            args, "couple", out, _common.clear_outputs(out, OUTPUT_FILES)))
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    s = write(job, out, plots=not args.no_plots, write_vtk=not args.no_vtk)
    _common.say(args, f"{'stationary' if config.stationary else 'coupled'} PQS: entry C = {s['entry_c']:.3g}, "
                f"Sw_irr = {s['sw_irreducible']:.3f}, {s['grains_moved']} grains moved (mean displacement "
                f"{s['mean_displacement']:.3g}), {s['n_steps']} steps in {job.seconds:.1f} s -> {out}")
    return 0
