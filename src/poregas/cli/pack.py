"""``poregas pack``: generate a dense random periodic packing and report its statistics."""

from __future__ import annotations

import argparse

import numpy as np

from ..io.files import write_json
from . import _common


def register(sub) -> None:
    """Add the ``pack`` sub-command."""
    p = sub.add_parser(
        "pack",
        help="generate a dense random packing in a periodic box",
        description="Generate a dense random packing of spheres (3D) or disks (2D) in a periodic box "
        "with a prescribed grain-size distribution; write packing.xyzr, stats.json and plots.",
    )
    p.add_argument("--dim", type=int, choices=(2, 3), default=3, help="3 = spheres, 2 = disks (default 3)")
    p.add_argument("--n", type=_common.positive_int, default=2000, help="number of grains (default 2000)")
    p.add_argument(
        "--distribution",
        choices=("mono", "normal", "lognormal", "mixture", "table"),
        default=None,
        help="grain-size distribution (default: mono in 3D; in 2D a 50:50 bidisperse mix, radius ratio 1.4, "
        "since equal disks crystallise)",
    )
    p.add_argument("--mean-radius", type=_common.positive_float, default=1.0, help="mean grain radius (default 1)")
    spread = p.add_mutually_exclusive_group()
    spread.add_argument("--std", type=float, help="standard deviation of the radius (normal, lognormal)")
    spread.add_argument("--sorting", type=float, help="target Trask coefficient S0 = sqrt(d75/d25) instead of --std")
    p.add_argument("--radii", type=_common.positive_float, nargs="+", help="mixture: component radii")
    p.add_argument("--fractions", type=float, nargs="+", help="mixture: number fractions of the components")
    p.add_argument("--table", metavar="CSV", help="table: file of 'radius,cumulative_fraction' rows (sieve curve)")
    p.add_argument("--basis", choices=("number", "mass"), default="number", help="table: basis of the fractions")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    _common.add_common(p, "poregas-pack")
    p.set_defaults(func=run)


def _read_table(path: str) -> tuple[np.ndarray, np.ndarray]:
    rows = []
    try:
        with open(path) as fh:
            for lineno, line in enumerate(fh, 1):
                line = line.split("#")[0].strip()
                if not line:
                    continue
                parts = line.replace(",", " ").split()
                try:
                    rows.append([float(parts[0]), float(parts[1])])
                except (ValueError, IndexError):
                    if rows:  # a header line is allowed only first
                        raise _common.UserError(f"--table {path}:{lineno}: expected 'radius,cumulative_fraction'") from None
    except FileNotFoundError:
        raise _common.UserError(f"--table: file not found: {path}") from None
    if len(rows) < 2:
        raise _common.UserError(f"--table {path}: need at least two rows")
    a = np.asarray(rows)
    return a[:, 0], a[:, 1]


def make_distribution_from_args(args: argparse.Namespace):
    """The distribution the options ask for, or None for the generator's default (raises UserError)."""
    from ..packing.distributions import make_distribution

    if args.distribution is None:
        if args.std is not None or args.sorting is not None or args.radii or args.table:
            raise _common.UserError("--std/--sorting/--radii/--table need --distribution")
        return None

    kw: dict = {"mean_radius": args.mean_radius, "std": args.std, "sorting": args.sorting}
    if args.distribution == "mixture":
        kw = {"mean_radius": args.mean_radius, "radii": args.radii, "fractions": args.fractions}
    elif args.distribution == "table":
        if not args.table:
            raise _common.UserError("--distribution table needs --table CSV")
        r, c = _read_table(args.table)
        kw = {"mean_radius": args.mean_radius, "radii": r, "cdf": c, "basis": args.basis}
    try:
        return make_distribution(args.distribution, **kw)
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    """Generate the pack and write ``packing.xyzr``, ``stats.json``, ``grain_sizes.png``, ``packing.png``."""
    from ..packing import write_packing
    from ..packing.generate import generate_packing
    from ..plots import save_figure
    from ..plots.packing import grain_size_figure, packing_view_figure

    out = _common.out_dir(args)
    dist = make_distribution_from_args(args)
    try:
        pack = generate_packing(
            args.n, distribution=dist, mean_radius=args.mean_radius, dim=args.dim, seed=args.seed,
            progress=not args.quiet,
        )
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    name = args.distribution or ("mono" if args.dim == 3 else "bidisperse 1:1.4")
    stats = pack.stats() | {"distribution": name, "seed": args.seed, "box": pack.box.lengths}
    write_packing(out / "packing.xyzr", pack, comment=f"poregas pack: {name}, seed {args.seed}")
    write_json(out / "stats.json", stats)
    save_figure(grain_size_figure(pack), out / "grain_sizes.png")
    save_figure(packing_view_figure(pack), out / "packing.png")
    _common.say(
        args,
        f"{pack.n} grains, R_avg = {stats['mean_radius']:.4g}, std = {stats['std_radius']:.4g}, "
        f"porosity = {stats['porosity']:.4f}, S0 = {stats['trask_sorting']:.3f}, "
        f"max overlap = {stats['max_overlap']:.2e} R -> {out}/packing.xyzr",
    )
    return 0
