"""``poregas pack``: generate a random periodic packing (jammed, or at a given porosity) and report its statistics."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.files import write_json
from . import _common

if TYPE_CHECKING:
    from ..packing.job import PackConfig, PackJobResult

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
    p.add_argument(
        "--mean-radius",
        type=_common.positive_float,
        default=None,
        help="mean grain radius (default 1; mono, normal, lognormal)",
    )
    spread = p.add_mutually_exclusive_group()
    spread.add_argument("--std", type=_common.nonneg_float, help="standard deviation of the radius (normal, lognormal)")
    spread.add_argument("--sorting", type=float, help="target Trask coefficient S0 = sqrt(d75/d25) instead of --std")
    p.add_argument("--radii", type=_common.positive_float, nargs="+", help="mixture: component radii")
    p.add_argument(
        "--fractions",
        type=_common.nonneg_float,
        nargs="+",
        help="mixture: number fractions of the components (one per radius, summing to 1)",
    )
    p.add_argument("--table", metavar="CSV", help="table: file of 'radius,cumulative_fraction' rows (sieve curve)")
    p.add_argument(
        "--basis", choices=("number", "mass"), default=None, help="table: basis of the fractions (default number)"
    )
    p.add_argument("--porosity", type=_porosity, default=None, help=_POROSITY_HELP)
    p.add_argument(
        "--aspect",
        type=_common.positive_float,
        nargs="+",
        metavar="L",
        help="relative lengths of the periodic box, one per axis (e.g. --aspect 1 1 4: a tall box, "
        "four times as long along z, at the same packing fraction; default: a cube)",
    )
    p.add_argument("--seed", type=_common.seed, default=0, help="random seed, >= 0 (default 0)")
    p.add_argument(
        "--method",
        choices=("jam", "dem"),
        default="jam",
        help="jam: frictionless jamming by FIRE (default); dem: a mechanically stable frictional pack, "
        "compacted by DEM from a dilute random set under a small isotropic stress and relaxed to "
        "rest (looser the larger --friction); stats.json then gives its coordination",
    )
    p.add_argument(
        "--friction",
        type=_common.nonneg_float,
        default=None,
        help="--method dem: grain friction coefficient mu >= 0 (e.g. 0.5)",
    )
    p.add_argument(
        "--vtk",
        action="store_true",
        help="also write packing.vtu for ParaView: grains as points with a radius array (Glyph: Sphere, "
        "scale array radius, factor 2; or the Point Gaussian representation)",
    )
    _common.add_common(p, "poregas-pack")
    p.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> PackConfig:
    """The :class:`~poregas.packing.job.PackConfig` of the parsed options (its refusals as UserError)."""
    from ..packing.job import PackConfig

    try:
        return PackConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def _state(result: PackJobResult) -> str:
    """The pack's state in words: jammed, or not jammed at its porosity target."""
    if result.config.method == "dem":
        return f"DEM-compacted at rest, friction {result.config.friction:g}"
    return "jammed" if result.jammed else f"NOT jammed, porosity target {result.config.porosity:g}"


def write(result: PackJobResult, out: str | Path, *, vtk: bool = False) -> None:
    """Write the files of ``poregas pack`` for a :class:`~poregas.packing.job.PackJobResult` into ``out``.

    ``packing.xyzr`` (with a header line naming the distribution, seed and
    state), ``stats.json`` (:meth:`PackJobResult.summary`), ``grain_sizes.png``
    and ``packing.png``; with ``vtk`` also ``packing.vtu``
    (:func:`poregas.io.write_packing_vtk`). The folder must exist. Cost: the
    two figures (about a second), the files O(n).
    """
    from ..packing import write_packing
    from ..plots import save_figure
    from ..plots.packing import grain_size_figure, packing_view_figure

    out = Path(out)
    pack, config = result.packing, result.config
    comment = f"poregas pack: {config.distribution_name}, seed {config.seed}, {_state(result)}"
    write_packing(out / "packing.xyzr", pack, comment=comment)
    write_json(out / "stats.json", result.summary())
    save_figure(grain_size_figure(pack), out / "grain_sizes.png")
    save_figure(packing_view_figure(pack), out / "packing.png")
    if vtk:
        from ..io.paraview import write_packing_vtk

        write_packing_vtk(out / "packing.vtu", pack)


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.packing.job.pack_job` -> :func:`write` -> print the summary."""
    from ..packing.job import pack_job

    config = config_from_args(args)
    out = _common.out_dir(args)
    clock = _Clock()
    try:
        result = pack_job(config, progress=not args.quiet)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    walk = clock.lap()
    stats = result.summary()  # the overlap check, cached on the pack for write's stats.json
    check = clock.lap()
    write(result, out, vtk=args.vtk)
    files = clock.lap()
    _common.say(
        args,
        f"{result.packing.n} grains ({_state(result)}), R_avg = {stats['mean_radius']:.4g}, "
        f"std = {stats['std_radius']:.4g}, porosity = {stats['porosity']:.4f}, S0 = {stats['trask_sorting']:.3f}, "
        f"max overlap = {stats['max_overlap']:.2e} R -> {out}/packing.xyzr",
    )
    import numba

    from .. import threads

    layer = f"{numba.get_num_threads()} numba threads, {threads.threading_layer() or 'no'} threading layer"
    _common.say(args, f"time: pack {walk}, statistics {check}, files {files} (wall, CPU of all threads; {layer})")
    return 0


class _Clock:
    """Wall and process CPU seconds between laps, as ``"12.3 s (20.1 s CPU)"``."""

    def __init__(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def lap(self) -> str:
        wall, cpu = time.perf_counter(), time.process_time()
        text = f"{wall - self.wall:.1f} s ({cpu - self.cpu:.1f} s CPU)"
        self.wall, self.cpu = wall, cpu
        return text
