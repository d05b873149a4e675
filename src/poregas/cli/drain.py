"""``poregas drain PACKING``: quasi-static drainage with trapping of a packing's pore network."""

from __future__ import annotations

import argparse
import sys
import warnings

from ..io.files import write_csv, write_json
from ..packing.box import FACES
from . import _common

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
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    _common.add_common(p, "poregas-drain")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``poregas drain``."""
    from ..drainage import drain
    from ..network import extract_network

    pack = _common.load_packing(args.packing)
    from .network import check_sub_box

    check_sub_box(args.packing, pack, args.sub_box)
    finite = args.sub_box is not None or not pack.periodic
    if not finite and (args.inlet or args.outlet):
        raise _common.UserError("--inlet/--outlet need a finite network: give --sub-box (or a finite packing)")
    for option, face in (("--inlet", args.inlet), ("--outlet", args.outlet)):
        if face is not None and face[0] == "z" and pack.dim == 2:
            raise _common.UserError(f"{args.packing}: {option} {face}: a 2D packing has faces x-, x+, y-, y+ only")
    kw = {} if args.contact_gap is None else {"contact_gap": args.contact_gap}
    dkw = {} if args.c_irreducible is None else {"c_irreducible": args.c_irreducible}
    progress = not args.quiet
    try:
        net = extract_network(pack, sub_box=args.sub_box, tessellation=args.tessellation, progress=progress, **kw)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if finite:
                res = drain(net, inlet=args.inlet or "x-", outlet=args.outlet or "x+", dc=args.dc,
                            rings=not args.no_rings, progress=progress, **dkw)
            else:
                res = drain(net, sources=args.sources, seed=args.seed, dc=args.dc, rings=not args.no_rings,
                            progress=progress, **dkw)
        for w in caught:
            print(f"warning: {str(w.message).replace('c_irreducible = ', '--c-irreducible ')}", file=sys.stderr)
    except ValueError as exc:
        # name the command-line option where drain names its parameter
        msg = str(exc).replace("drain: dc = ", "drain: --dc ", 1).replace("use dc <=", "use --dc <=")
        raise _common.UserError(msg.replace("c_irreducible = ", "--c-irreducible ")) from None
    out = _common.out_dir(args)
    write_csv(out / "drainage.csv", res.curve)
    summary = res.summary()
    summary.update(trask_sorting=pack.trask_sorting, mean_radius=pack.mean_radius, porosity=pack.porosity,
                   tessellation=args.tessellation, sources=args.sources if not finite else int(res.sources.size),
                   seed=args.seed, dc=args.dc)
    write_json(out / "summary.json", summary)
    if not args.no_plots:
        from ..plots.drainage import plot_all

        plot_all(res, net, out)
    _common.say(args, (
        f"drained {'finite' if finite else 'periodic'} network: {net.n_pores} pores, {net.n_throats} throats; "
        f"threshold C = {res.threshold_curvature:.3g}, gas wraps/breaks through at C = {res.wrap_curvature:.3g}, "
        f"Sw_irr = {res.sw_irreducible_pores:.3f} in pores, {res.sw_irreducible_with_rings:.3f} with ring water at "
        f"C = {res.c_irreducible:g} ({'ring' if res.rings else 'throat'} connectivity); "
        f"throats open / invaded at threshold {res.throats_open_at_threshold:.2f} / "
        f"{res.throats_invaded_at_threshold:.2f}  -> {out}"
    ))
    return 0
