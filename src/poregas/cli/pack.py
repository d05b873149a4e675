"""``poregas pack``: generate a random periodic packing (jammed, or at a given porosity) and report its statistics."""

from __future__ import annotations

import argparse

import numpy as np

from ..io.files import write_json
from . import _common

_FRACTION_SUM_TOL = 1e-6  # --fractions must sum to 1 within this

_POROSITY_HELP = (
    "make a looser pack of exactly this porosity (0-1) instead of a jammed one. Such a pack is NOT jammed: "
    "grains need not touch and it is not mechanically stable (FIRE only removes the overlaps of grains placed "
    "at random at that porosity, leaving grains touching or nearly touching, fewer the looser the target). "
    "Contacts and pendular rings are then those of 'poregas network' and 'drain': grain pairs joined by a "
    "Delaunay edge whose surface gap is at most --contact-gap x R_avg (default 0.01) are contacts or "
    "near-contacts. A porosity below the jammed one of these grains is refused with the jammed value. "
    "Default: jam"
)


def _porosity(text: str) -> float:
    """argparse type: a porosity strictly between 0 and 1."""
    v = _common.positive_float(text)
    if v >= 1:
        raise argparse.ArgumentTypeError(f"must be between 0 and 1, got {text}")
    return v


def register(sub) -> None:
    """Add the ``pack`` sub-command."""
    p = sub.add_parser(
        "pack",
        help="generate a random packing in a periodic box (jammed, or at a given porosity)",
        description="Generate a random packing of spheres (3D) or disks (2D) in a periodic box with a prescribed "
        "grain-size distribution, jammed (the default) or at a prescribed --porosity; write packing.xyzr, "
        "stats.json and plots.",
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
    p.add_argument("--mean-radius", type=_common.positive_float, default=None,
                   help="mean grain radius (default 1; mono, normal, lognormal)")
    spread = p.add_mutually_exclusive_group()
    spread.add_argument("--std", type=_common.nonneg_float, help="standard deviation of the radius (normal, lognormal)")
    spread.add_argument("--sorting", type=float, help="target Trask coefficient S0 = sqrt(d75/d25) instead of --std")
    p.add_argument("--radii", type=_common.positive_float, nargs="+", help="mixture: component radii")
    p.add_argument("--fractions", type=_common.nonneg_float, nargs="+",
                   help="mixture: number fractions of the components (one per radius, summing to 1)")
    p.add_argument("--table", metavar="CSV", help="table: file of 'radius,cumulative_fraction' rows (sieve curve)")
    p.add_argument("--basis", choices=("number", "mass"), default=None,
                   help="table: basis of the fractions (default number)")
    p.add_argument("--porosity", type=_porosity, default=None, help=_POROSITY_HELP)
    p.add_argument("--seed", type=_common.seed, default=0, help="random seed, >= 0 (default 0)")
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


#: Options that apply only to some distributions: option -> (attribute, distributions it applies to).
_APPLIES_TO = {
    "--mean-radius": ("mean_radius", ("mono", "normal", "lognormal")),
    "--std": ("std", ("normal", "lognormal")),
    "--sorting": ("sorting", ("normal", "lognormal")),
    "--radii": ("radii", ("mixture",)),
    "--fractions": ("fractions", ("mixture",)),
    "--table": ("table", ("table",)),
    "--basis": ("basis", ("table",)),
}


def check_options(args: argparse.Namespace) -> None:
    """Refuse options that the chosen distribution would ignore, or that contradict each other (UserError)."""
    kind = args.distribution
    for option, (attr, kinds) in _APPLIES_TO.items():
        if getattr(args, attr) is None:
            continue
        if kind is None and option != "--mean-radius":
            raise _common.UserError(f"{option} given without --distribution: need --distribution {' or '.join(kinds)}")
        if kind is not None and kind not in kinds:
            raise _common.UserError(
                f"{option} does not apply to --distribution {kind} (only to {', '.join(kinds)}); remove it"
            )
    if kind == "mixture":
        if not args.radii or not args.fractions:
            raise _common.UserError("--distribution mixture needs --radii and --fractions")
        if len(args.radii) != len(args.fractions):
            raise _common.UserError(
                f"--radii has {len(args.radii)} values but --fractions has {len(args.fractions)}; give one fraction per radius"
            )
        total = float(np.sum(args.fractions))
        if abs(total - 1.0) > _FRACTION_SUM_TOL:
            raise _common.UserError(f"--fractions must sum to 1 (number fractions of --radii), they sum to {total:g}")
    if kind == "table" and not args.table:
        raise _common.UserError("--distribution table needs --table CSV")


def make_distribution_from_args(args: argparse.Namespace):
    """The distribution the options ask for, or None for the generator's default (raises UserError)."""
    from ..packing.distributions import make_distribution

    check_options(args)
    if args.distribution is None:
        return None
    mean_radius = 1.0 if args.mean_radius is None else args.mean_radius
    kw: dict = {"mean_radius": mean_radius}
    if args.distribution in ("normal", "lognormal"):
        kw |= {"std": args.std, "sorting": args.sorting}
    elif args.distribution == "mixture":
        kw |= {"radii": args.radii, "fractions": args.fractions}
    elif args.distribution == "table":
        r, c = _read_table(args.table)
        kw |= {"radii": r, "cdf": c, "basis": args.basis or "number"}
    try:
        return make_distribution(args.distribution, **kw)
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None


def _generate(args: argparse.Namespace, dist):
    """Run the generator, turning its refusals into one-line UserErrors naming the options."""
    from ..packing.generate import JammingLimitError, generate_packing

    mean_radius = 1.0 if args.mean_radius is None else args.mean_radius
    try:
        return generate_packing(
            args.n, distribution=dist, mean_radius=mean_radius, dim=args.dim, seed=args.seed,
            porosity=args.porosity, progress=not args.quiet,
        )
    except JammingLimitError as exc:
        raise _common.UserError(f"--{exc}") from None
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    """Generate the pack and write ``packing.xyzr``, ``stats.json``, ``grain_sizes.png``, ``packing.png``."""
    from ..packing import write_packing
    from ..plots import save_figure
    from ..plots.packing import grain_size_figure, packing_view_figure

    from ..packing.generate import check_memory

    try:
        check_memory(args.n, name="--n")
    except ValueError as exc:
        raise _common.UserError(str(exc)) from None
    dist = make_distribution_from_args(args)
    out = _common.out_dir(args)
    pack = _generate(args, dist)
    name = args.distribution or ("mono" if args.dim == 3 else "bidisperse 1:1.4")
    jammed = args.porosity is None
    stats = pack.stats() | {
        "distribution": name, "seed": args.seed, "box": pack.box.lengths,
        "jammed": jammed, "porosity_target": args.porosity,
    }
    state = "jammed" if jammed else f"NOT jammed, porosity target {args.porosity:g}"
    write_packing(out / "packing.xyzr", pack, comment=f"poregas pack: {name}, seed {args.seed}, {state}")
    write_json(out / "stats.json", stats)
    save_figure(grain_size_figure(pack), out / "grain_sizes.png")
    save_figure(packing_view_figure(pack), out / "packing.png")
    _common.say(
        args,
        f"{pack.n} grains ({state}), R_avg = {stats['mean_radius']:.4g}, std = {stats['std_radius']:.4g}, "
        f"porosity = {stats['porosity']:.4f}, S0 = {stats['trask_sorting']:.3f}, "
        f"max overlap = {stats['max_overlap']:.2e} R -> {out}/packing.xyzr",
    )
    return 0
