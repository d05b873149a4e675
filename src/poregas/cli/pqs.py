"""``poregas pqs``: level-set PQS drainage / imbibition in a geometry, a pack sub-box or an image.

Writes ``pqs.csv`` (one row per curvature step), ``summary.json``
(``entry_curvature``, ``dx``, ...), ``result.npz``, plots (C–Sw curve, interface
snapshots) and snapshots of phi (``snapshots/phi_NNNN.npz`` and ``.vti``, with
``psi.vti`` once). With ``--throats PACKING`` it computes the PQS entry
curvature of sampled network throats instead and writes ``throats.csv``.

The run checkpoints after every curvature step in ``<out>/checkpoint``; rerunning
the same command with the same ``--out`` resumes from the last finished step
(after Ctrl-C too). A checkpoint of another run (other input, options or poregas
version) is refused; a run that starts afresh first removes the files an earlier
pqs run left in ``--out`` and says so.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np

from ..io.files import write_csv, write_json
from . import _common

GEOMETRIES = ("gap2d", "slit2d", "tube3d", "throat3", "fracture2d", "finney75")
#: Mayer-Stowe-Princen critical curvature of three touching equal spheres (C = kappa R).
MSP_TOUCHING = 11.32


#: Geometry options and the inputs that use them (any other input ignores them: refused).
OPTION_USERS = {
    "gap": ("gap2d", "throat3"), "radius": ("gap2d", "slit2d", "tube3d", "throat3", "fracture2d"),
    "width": ("slit2d",), "gaps": ("fracture2d",), "sub_box": ("--packing",), "shape": ("--image",),
    "dtype": ("--image",), "grain_value": ("--image",), "length_scale": ("--image",), "sample": ("--throats",),
    "seed": ("--throats",),
}
#: Files a ``pqs`` run writes in ``--out`` (besides ``snapshots/phi_NNNN.{npz,vti}`` and ``checkpoint/``).
OUTPUT_FILES = ("pqs.csv", "summary.json", "result.npz", "psi.vti", "pqs_curve.png", "interfaces_drainage.png",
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
    g.add_argument("--sub-box", type=float, nargs="+", metavar="V", help="--packing: XMIN XMAX YMIN YMAX [ZMIN ZMAX]")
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
                   help="steady state: Sw changes by less than this over a --window, counting what is still to come "
                        "(default 1e-4)")
    n.add_argument("--window", type=_common.positive_int, default=60, help="iterations between steady-state checks (default 60)")
    n.add_argument("--snapshot-every", type=_common.positive_int, help="keep phi every N steps (default 1 in 2D, 5 in 3D)")
    n.add_argument("--no-vtk", action="store_true", help="do not write .vti snapshots")
    _common.add_common(p, "poregas-pqs")
    p.set_defaults(func=run, resumable=True)


# ---------------------------------------------------------------------------
def _build_geometry(args: argparse.Namespace):
    """The Geometry and the default curvature ladder (kappa_start, dkappa, kappa_max, kappa_min)."""
    from ..levelset import geometries as G

    kw = {} if args.dx is None else {"dx": args.dx}
    name = args.geometry
    radius = 1.0 if args.radius is None else args.radius
    if name == "gap2d":
        geo = G.gap2d(0.5 if args.gap is None else args.gap, radius, **kw)
        k = geo.exact_entry_curvature
        ladder = (0.9 * k, 0.005 * k, None, 0.4 * k)
    elif name == "slit2d":
        geo = G.slit2d(0.5 if args.width is None else args.width, radius, **kw)
        k = geo.exact_entry_curvature
        ladder = (0.9 * k, 0.005 * k, None, 0.3 * k)
    elif name == "tube3d":
        geo = G.tube3d(radius, **kw)
        k = geo.exact_entry_curvature
        ladder = (0.9 * k, 0.01 * k, None, 0.5 * k)
    elif name == "throat3":
        geo = G.throat3(0.0 if args.gap is None else args.gap, radius, **kw)
        k = geo.params["c_inscribed"] / radius
        ladder = (0.6 * k, 0.01 * k, None, 0.3 * k)
    elif name == "fracture2d":
        gaps = tuple(args.gaps) if args.gaps else (0.6, 0.45, 0.3)
        geo = G.fracture2d(gaps, radius, **kw)
        ks = [2.0 / g for g in gaps]
        ladder = (0.8 * min(ks), 0.04 * max(ks), 1.3 * max(ks), 0.3 / radius)
    else:  # finney75
        geo = G.finney75(**kw) if kw else G.finney75()
        R = geo.length_scale
        ladder = (1.5 / R, 0.1 / R, None, 1.0 / R)
    return geo, ladder


def _geometry_from_packing(args):
    from ..levelset.geometries import packing_geometry, packing_subbox
    from ..levelset.grid import Grid
    from ..packing.io import read_packing

    try:
        pack = read_packing(args.packing)
    except (OSError, ValueError) as exc:
        raise _common.UserError(f"--packing: {exc}") from None
    if args.sub_box:
        geo = packing_subbox(pack, args.sub_box, dx=args.dx)
    else:
        dx = args.dx or pack.mean_radius / 12.5
        geo = packing_geometry(pack, Grid.covering(pack.box, dx), name="packing", params={"dx": dx})
    R = pack.mean_radius
    return geo, (None, 0.1 / R, None, 1.0 / R)


def _geometry_from_image(args):
    from ..levelset.geometries import image_geometry
    from ..levelset.images import RAW_DTYPES, pore_face_warning, read_binary_image
    from ..levelset.pqs import min_cells_along_flow

    if args.dtype is not None and args.dtype not in RAW_DTYPES:
        raise _common.UserError(f"--dtype {args.dtype}: not a raw image type; use one of {', '.join(RAW_DTYPES)}")

    try:
        mask = read_binary_image(args.image, shape=args.shape, dtype=args.dtype, grain_value=args.grain_value)
    except ValueError as exc:
        raise _common.UserError(f"--image: {exc}") from None
    need = min_cells_along_flow()
    inlet = args.inlet or "x-"
    ax = "xyz".index(inlet[0]) if inlet[0] in "xyz" else 0
    if ax < mask.ndim and mask.shape[ax] < need:
        raise _common.UserError(f"--image {args.image}: {mask.shape[ax]} voxels along {inlet[0]} (shape "
                                f"{list(mask.shape)}); PQS needs at least {need} from inlet to outlet (reservoir "
                                "layers, the interface 3 voxels in, the breakthrough layer 3 voxels before the outlet)")
    geo = image_geometry(mask, dx=args.dx or 1.0, length_scale=args.length_scale)
    outlet = None if args.open_faces else (args.outlet or geo.outlet)
    warning = pore_face_warning(mask, inlet, outlet)
    if warning:
        print(f"poregas pqs: warning: --image {args.image}: {warning}", file=sys.stderr)
    h = geo.grid.dx
    return geo, (None, 0.02 / h, None, 0.0)


def _source_name(args: argparse.Namespace) -> str:
    if args.geometry:
        return args.geometry
    return next(f"--{k}" for k in ("packing", "image", "throats") if getattr(args, k))


def _check_options(args: argparse.Namespace) -> None:
    """Refuse geometry options the chosen input ignores, and a curvature ladder that ends before it starts."""
    src = _source_name(args)
    for name, users in OPTION_USERS.items():
        if getattr(args, name, None) is not None and src not in users:
            flag = "--" + name.replace("_", "-")
            raise _common.UserError(f"{flag} is not used by {'--geometry ' * bool(args.geometry)}{src} "
                                    f"(only by {', '.join(users)}); drop {flag}")
    if args.image and args.dtype is not None and not args.shape:
        raise _common.UserError("--dtype is used only with --shape (raw --image files); drop --dtype")


def _check_ladder(args: argparse.Namespace, k_start, k_max, k_min) -> None:
    """Refuse --kappa-max below the first curvature and --kappa-min above it (one line naming both options)."""
    def named(opt, value):
        given = getattr(args, opt.lstrip("-").replace("-", "_")) is not None
        return f"{opt} {value:g}" + ("" if given else " (the default here)")

    if args.cycle != "imbibition" and k_start is not None and k_max is not None and k_max < k_start:
        raise _common.UserError(f"{named('--kappa-max', k_max)} is below {named('--curvature-start', k_start)}: "
                                "drainage would stop after its first step; raise --kappa-max or lower --curvature-start")
    top = k_max if args.cycle != "imbibition" or k_start is None else k_start
    if args.cycle != "drainage" and top is not None and k_min is not None and k_min >= top:
        opt = "--kappa-max" if top is k_max else "--curvature-start"
        raise _common.UserError(f"{named('--kappa-min', k_min)} is not below {named(opt, top)}: imbibition "
                                f"would have no step; lower --kappa-min")


def _clear_outputs(out: Path) -> list[str]:
    """Remove what an earlier ``pqs`` run wrote in ``out`` (only poregas pqs's own file names); returns them."""
    gone = [name for name in OUTPUT_FILES if (out / name).is_file()]
    snaps = out / "snapshots"
    if snaps.is_dir():
        gone += [f"snapshots/{f.name}" for f in sorted(snaps.iterdir())
                 if f.is_file() and re.fullmatch(r"phi_\d{4,}\.(npz|vti)", f.name)]
    for name in gone:
        (out / name).unlink()
    return gone


def _write_snapshots(out: Path, geo, res, write_vtk: bool) -> list[str]:
    from ..io.vtk import write_vti

    snap_dir = out / "snapshots"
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
        written.append(f"phi_{step:04d}")
    return written


def _event_steps(curve) -> list[int]:
    ev = [str(e) for e in curve["event"]]
    return [i for i, e in enumerate(ev) if any(k in e for k in ("haines", "melrose", "snap-off", "breakthrough"))]


def _plots(out: Path, geo, res) -> list[str]:
    from ..plots import save_figure
    from ..plots.levelset import interface_render_figure, interfaces_2d_figure, pqs_curve_figure, slice_figure

    R = geo.length_scale
    made = []
    fig = pqs_curve_figure(res.curve, length_scale=R, entry_curvature=res.entry_curvature,
                           title=f"{geo.name}: C = κR, R = {R:g}, dx = {geo.grid.dx:.3g}")
    save_figure(fig, out / "pqs_curve.png")
    made.append("pqs_curve.png")
    steps = list(np.asarray(res.curve["step"]).astype(int))
    cyc = [str(c) for c in res.curve.get("cycle", ["drainage"] * len(steps))]
    if geo.dim == 2:
        # Fig. 11: the start and the states either side of each event, per cycle
        for kind in ("drainage", "imbibition"):
            rows = [i for i in range(len(steps)) if cyc[i] == kind]
            if not rows:
                continue
            ev = [i for i in _event_steps(res.curve) if i in rows]
            pick = [rows[0]]
            for i in ev:
                pick += [j for j in (i - 1, i) if j in rows]
            pick = [steps[i] for i in sorted(set(pick)) if steps[i] in res.snapshots]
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
        bt = [i for i, e in enumerate(res.curve["event"]) if "breakthrough" in str(e)]
        if bt and steps[bt[0]] in res.snapshots:
            phib = np.asarray(res.snapshots[steps[bt[0]]]).reshape(geo.psi.shape)
            save_figure(interface_render_figure(geo.psi, phib, geo.grid, phase="nw",
                                                title="non-wetting surface at breakthrough (red: fluid-fluid, grey: fluid-solid)"),
                        out / "nw_surface_breakthrough.png")
            made.append("nw_surface_breakthrough.png")
        save_figure(interface_render_figure(geo.psi, phi, geo.grid, phase="w"), out / "w_surface_final.png")
        made.append("w_surface_final.png")
    return made


def _run_throats(args, out: Path) -> int:
    from ..levelset.throats import throat_entry_curvatures
    from ..network import extract_network
    from ..packing.io import read_packing
    from ..plots import save_figure
    from ..plots.levelset import throat_scatter_figure

    try:
        pack = read_packing(args.throats)
    except (OSError, ValueError) as exc:
        raise _common.UserError(f"--throats: {exc}") from None
    if pack.dim != 3:
        raise _common.UserError("--throats: needs a 3D sphere pack")
    t0 = time.perf_counter()
    net = extract_network(pack, progress=not args.quiet)
    table = throat_entry_curvatures(net, pack, sample=args.sample, seed=args.seed, dx=args.dx,
                                    progress=not args.quiet, sw_tol=args.sw_tol, window=args.window)
    table.save(out / "throats.csv")
    c = table.columns
    save_figure(throat_scatter_figure(c["c_eq1"], c["c_pqs"], c_inscribed=c["c_inscribed"],
                                      fitted_constant=table.fitted_constant,
                                      title=f"{c['throat'].size} throats of {Path(args.throats).name}"),
                out / "throats.png")
    ok = np.isfinite(c["c_pqs"])
    summary = {
        "n_throats": int(c["throat"].size), "n_entered": int(ok.sum()),
        "fitted_constant": table.fitted_constant, "fit_rms": table.fit_rms, "eq1_constant": 1.6,
        "mean_c_pqs": float(np.mean(c["c_pqs"][ok])) if ok.any() else None,
        "mean_c_eq1": float(np.mean(c["c_eq1"])), "dx": table.dx, "seed": args.seed, "sample": args.sample,
        "r_avg": float(net.r_avg), "seconds": time.perf_counter() - t0,
    }
    write_json(out / "summary.json", summary)
    _common.say(args, f"{summary['n_entered']}/{summary['n_throats']} throats entered; fitted constant "
                      f"{table.fitted_constant:.3f} (Eq. 1: 1.6), rms {table.fit_rms:.3f} -> {out}/throats.csv")
    return 0


def run(args: argparse.Namespace) -> int:
    """Build the geometry, run PQS (resuming a checkpoint in ``--out``), write tables, plots, snapshots.

    A run that does not resume first removes the files an earlier pqs run left in
    ``--out`` (:data:`OUTPUT_FILES` and ``snapshots/phi_NNNN.*``), and says so. A
    KeyboardInterrupt propagates with the last finished step checkpointed.
    """
    from ..io.checkpoint import CheckpointMismatch
    from ..levelset.memory import GridTooLarge
    from ..levelset.pqs import PQSSimulation

    if not (args.geometry or args.packing or args.image or args.throats):
        raise _common.UserError("give one of --geometry, --packing, --image or --throats")
    _check_options(args)
    out = _common.out_dir(args)
    if args.throats:
        args.resumable = False  # no checkpoint: Ctrl-C must not promise a resume
        args.sample = 10 if args.sample is None else args.sample
        args.seed = 0 if args.seed is None else args.seed
        return _run_throats(args, out)
    try:
        if args.geometry:
            geo, ladder = _build_geometry(args)
        elif args.packing:
            geo, ladder = _geometry_from_packing(args)
        else:
            geo, ladder = _geometry_from_image(args)
    except GridTooLarge as exc:
        raise _common.UserError(exc.message("--dx")) from None
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    k_start, dk, k_max, k_min = ladder
    k_start = args.curvature_start if args.curvature_start is not None else k_start
    dk = args.dkappa or dk
    k_max = args.kappa_max if args.kappa_max is not None else k_max
    k_min = args.kappa_min if args.kappa_min is not None else k_min
    bounds = geo.pqs_kwargs()
    if args.inlet:
        bounds["inlet"] = args.inlet
    if args.outlet:
        bounds["outlet"] = args.outlet
    if args.open_faces:
        bounds.update(outlet=None, open_faces=True)
    if args.cycle == "imbibition" and k_start is None and k_max is None:
        raise _common.UserError("--cycle imbibition needs --curvature-start or --kappa-max")
    _check_ladder(args, k_start, k_max, k_min)
    snap = args.snapshot_every or (1 if geo.dim == 2 else 5)
    t0 = time.perf_counter()
    try:
        sim = PQSSimulation(geo.psi, geo.grid, cycle=args.cycle, curvature_start=k_start, dkappa=dk,
                            kappa_max=k_max, kappa_min=k_min, max_steps=args.max_steps,
                            checkpoint_dir=out / "checkpoint", progress=not args.quiet, snapshot_every=snap,
                            sw_tol=args.sw_tol, window=args.window, **bounds)
        if sim.resumes():
            _common.say(args, f"resuming the run checkpointed in {out / 'checkpoint'}")
        else:
            gone = _clear_outputs(out)
            if gone:
                _common.say(args, f"a fresh run: removed {len(gone)} files of an earlier pqs run in {out} "
                                  f"({', '.join(gone[:3])}{', ...' if len(gone) > 3 else ''})")
        res = sim.run().result
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except GridTooLarge as exc:
        raise _common.UserError(exc.message("--dx")) from None
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    seconds = time.perf_counter() - t0
    curve = {k: (np.asarray(v).astype(int) if np.asarray(v).dtype == bool else np.asarray(v))
             for k, v in res.curve.items()}
    write_csv(out / "pqs.csv", curve)
    res.save(out / "result.npz")
    snaps = _write_snapshots(out, geo, res, not args.no_vtk)
    plots = _plots(out, geo, res)
    R = geo.length_scale
    exact = geo.exact_entry_curvature
    ev = [str(e) for e in res.curve["event"]]
    entered = bool(np.isfinite(res.entry_curvature))
    summary = {
        "entry_curvature": res.entry_curvature,
        "entry_c": res.entry_curvature * R,
        "dx": geo.grid.dx,
        "length_scale": R,
        "geometry": geo.name,
        "params": geo.params,
        "grid_shape": list(geo.grid.shape),
        "porosity_grid": geo.porosity,
        "cycle": args.cycle,
        "inlet": bounds.get("inlet"), "outlet": bounds.get("outlet"), "open_faces": bool(bounds.get("open_faces", False)),
        "dkappa": sim.dkappa, "curvature_start": k_start, "kappa_max": k_max, "kappa_min": k_min,
        "n_steps": res.n_steps,
        "sw_final": float(res.curve["sw"][-1]) if res.n_steps else None,
        "sw_min": float(np.min(res.curve["sw"])) if res.n_steps else None,
        "haines_jumps": sum("haines" in e for e in ev),
        "melrose_events": sum("melrose" in e for e in ev),
        "snap_off_events": sum("snap-off" in e for e in ev),
        "unconverged_steps": sum("unconverged" in e for e in ev),
        "exact_entry_curvature": exact,
        "entry_relative_error": (res.entry_curvature / exact - 1.0) if exact and entered else None,
        "snapshots": snaps, "plots": plots,
        "seconds_this_run": seconds,
    }
    if geo.name == "throat3":
        summary |= {"c_eq1": geo.params["c_eq1"], "c_inscribed": geo.params["c_inscribed"],
                    "c_msp": MSP_TOUCHING if geo.params["gap"] == 0 else None}
    write_json(out / "summary.json", summary)
    msg = f"{geo.name}: {res.n_steps} steps, "
    if entered:
        msg += f"entry kappa = {res.entry_curvature:.4g} (C = {res.entry_curvature * R:.4g})"
        if exact:
            msg += f", exact {exact:.4g} ({100 * summary['entry_relative_error']:+.2f} %)"
    else:
        drained = res.curve["curvature"][res.curve["cycle"] == "drainage"] if res.n_steps else []
        msg += f"no breakthrough up to kappa = {max(drained, default=float('nan')):.4g}"
        if exact:
            msg += f" (the narrowest throat opens at {exact:.4g})"
    _common.say(args, msg + f" -> {out}/pqs.csv")
    return 0
