"""``poregas dem TEST``: DEM lab tests on a grain sample; TEST is ``triaxial`` (3D; biaxial in 2D) or
``uniaxial`` (pressure diffusion through the sample's fluid network, :mod:`poregas.cli.dem_fluid`).

``poregas dem triaxial --dim {2,3} --n N --confining S --friction MU --seed K --out DIR``
consolidates the sample isotropically to S by servo walls (or a stress-controlled
periodic cell, ``--cell periodic``), then loads it axially at a constant strain
rate with the lateral stress held at S, and writes ``triaxial.csv``,
``summary.json``, ``deviator.png``, ``volumetric.png`` and with ``--vtk`` a
``vtk/grains.pvd`` series. The run checkpoints in
``OUT/checkpoint`` every 50 records: rerunning the same command resumes it
(after Ctrl-C too); a checkpoint of other options is refused, naming ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.files import write_csv, write_json
from . import _common, dem_fluid

if TYPE_CHECKING:
    from ..dem.triaxial import TriaxialResult

TESTS = ("triaxial",)
#: Files a triaxial run writes in ``--out`` (besides ``checkpoint/``).
OUTPUT_FILES = ("triaxial.csv", "consolidation.csv", "summary.json", "deviator.png", "volumetric.png")


def _number(text: str) -> float:
    """argparse type: a finite number (ranges are the config's, refused in one line)."""
    return _common._number(text)


def _integer(text: str) -> int:
    """argparse type: an integer (ranges are the config's, refused in one line)."""
    return _common._number(text, int)


def register(sub) -> None:
    """Add the ``dem`` sub-command."""
    p = sub.add_parser(
        "dem",
        help="DEM lab tests of a grain sample (triaxial / biaxial compression; with pore fluid: uniaxial, "
        "isochoric, consolidation, inflow-outflow)",
        description="DEM lab tests. triaxial (dry): isotropic consolidation to --confining by servo walls (or a "
        "stress-controlled periodic cell), then axial compression at a constant strain rate with the lateral "
        "stress held at --confining (3D: triaxial; 2D: biaxial). Writes triaxial.csv (axial_strain, "
        "deviator_stress, volumetric_strain, confining_stress, coordination, ...), summary.json "
        "(peak_friction_angle_deg, residual_friction_angle_deg, peak_deviator_stress, axial_strain_at_peak and "
        "volumetric_strain_at_peak at the vertex of a parabola fitted to the records within 5 % of the largest "
        "deviator, n_grains, steps, seconds, dt, ...) and plots. With a pore-fluid network (the options below): uniaxial pressurization (Fig. 18), isochoric "
        "pressurization (Fig. 15-16), drained consolidation (Fig. 19), multistep inflow-outflow (Fig. 17). SI units; "
        "stresses and strains compression positive.",
    )
    p.add_argument("test", choices=TESTS + dem_fluid.TESTS, nargs="?", help="the lab test (" + ", ".join(TESTS + dem_fluid.TESTS) + ")")
    p.add_argument("--dim", type=_integer, default=3, help="3 = spheres (triaxial), 2 = disks (biaxial); default 3")
    p.add_argument("--n", type=_integer, default=500,
                   help="grains of the generated sample (a jammed pack, poregas pack's; default 500; at least 64 "
                        "in 3D, 16 in 2D)")
    p.add_argument("--packing", metavar="FILE", help="start from this packing file instead (radii in metres)")
    p.add_argument("--mean-radius", type=_number, default=5e-4, help="mean radius of the generated grains, m "
                                                                     "(default 5e-4)")
    p.add_argument("--confining", type=_number, default=1e5, help="confining stress s3, Pa, > 0 (default 1e5)")
    p.add_argument("--friction", type=_number, default=0.5, help="friction coefficient mu >= 0 (default 0.5)")
    p.add_argument("--wall-friction", type=_number, default=None,
                   help="grain-wall (platen) friction coefficient >= 0; 0 = frictionless platens (default: "
                        "--friction)")
    p.add_argument("--consolidation-friction", type=_number, default=None,
                   help="grain friction >= 0 during the isotropic consolidation (default: 0 between walls, the "
                        "way to a dense sample; --friction in a periodic cell)")
    p.add_argument("--seed", type=_integer, default=0, help="seed of the generated sample, >= 0 (default 0)")
    p.add_argument("--axial-strain", type=_number, default=0.1, help="axial strain at which loading ends, in "
                                                                    "(0, 0.5] (default 0.1)")
    p.add_argument("--strain-rate", type=_number, default=None,
                   help="axial strain rate, 1/s (default: the rate at --inertial-number)")
    p.add_argument("--inertial-number", type=_number, default=1e-3,
                   help="I = rate d_mean sqrt(density / confining) of the default rate (default 1e-3, quasi-static)")
    p.add_argument("--young", type=_number, default=1e8, help="contact modulus E, Pa (3D kn = 2 E r1 r2 / (r1 + r2); 2D "
                                                              "disks 1 m thick: kn = 2 E min(r1, r2) / (r1 + r2); "
                                                              "default 1e8)")
    p.add_argument("--density", type=_number, default=2650.0, help="grain density, kg/m^3 (default 2650)")
    p.add_argument("--stiffness-ratio", type=_number, default=0.25, help="ks / kn (default 0.25)")
    p.add_argument("--damping", type=_number, default=0.2, help="local (Cundall) damping in [0, 1) (default 0.2)")
    p.add_argument("--cell", choices=("walls", "periodic"), default="walls",
                   help="servo-controlled rigid walls on every axis (default) or a stress-controlled periodic cell")
    p.add_argument("--vtk", action="store_true",
                   help="write VTK frames (vtk/grains.pvd + grains_NNNNN.vtp: grains with radius, velocity, force; "
                        "contacts as lines with normal force) every 20 records and at the end, for ParaView; a "
                        "resumed run's series starts where it resumed")
    dem_fluid.add_options(p)
    _common.add_common(p, "poregas-dem")
    p.set_defaults(func=run, resumable=True)


def config_from_args(args: argparse.Namespace, out: Path | None = None):
    """The :class:`~poregas.dem.job.TriaxialConfig` of the parsed options (its refusals as UserError)."""
    from ..dem.job import TriaxialConfig

    try:
        config = TriaxialConfig.from_options(args)
        if out is not None:
            config = TriaxialConfig.from_options({**config.__dict__, "checkpoint_dir": str(out / "checkpoint"),
                                                  "progress": not args.quiet})
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    return config


def write(result: TriaxialResult, out: str | Path) -> dict:
    """Write ``triaxial.csv``, ``consolidation.csv``, ``summary.json``, the two plots and the VTK frames (if
    any) into ``out``; returns the summary.

    Cost: the two figures (about a second) and O(records) for the files.
    """
    from ..plots import save_figure
    from ..plots.dem import deviator_figure, volumetric_figure

    out = Path(out)
    write_csv(out / "triaxial.csv", result.curve)
    write_csv(out / "consolidation.csv", result.consolidation)
    summary = result.summary()
    write_json(out / "summary.json", summary)
    title = (f"{'triaxial' if summary['dim'] == 3 else 'biaxial'}: {summary['n_grains']} grains, "
             f"mu = {summary['friction']:g}, s3 = {summary['confining']:g} Pa")
    save_figure(deviator_figure(result.curve, peak_friction_angle_deg=summary["peak_friction_angle_deg"],
                                residual_friction_angle_deg=summary["residual_friction_angle_deg"],
                                title=title + f", peak phi = {summary['peak_friction_angle_deg']:.1f} deg",
                                peak=summary),
                out / "deviator.png")
    save_figure(volumetric_figure(result.curve, title=title, peak=summary), out / "volumetric.png")
    if result.frames:
        from ..io.vtk_series import VTKSeries

        series = VTKSeries(out / "vtk", "grains")
        for fr in result.frames:
            series.write(fr.time, fr.x, radius=fr.r, point_data={"velocity": fr.v, "force": fr.f},
                         lines=fr.lines, cell_data={"normal_force": fr.normal_force})
    return summary


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.dem.job.triaxial_job` -> :func:`write` -> print the summary."""
    from ..dem.job import triaxial_job
    from ..io.checkpoint import CheckpointMismatch

    if args.test is None:
        raise _common.UserError(f"name the test: poregas dem {{{', '.join(TESTS + dem_fluid.TESTS)}}} ...")
    if args.test in dem_fluid.TESTS:
        return dem_fluid.run(args)
    config_from_args(args)  # refuse bad options before anything is created
    out = _common.out_dir(args)
    config = config_from_args(args, out)
    if (out / "checkpoint" / "checkpoint.npz").is_file():
        _common.say(args, f"resuming the run checkpointed in {out / 'checkpoint'} (if it is this run)")
    try:
        result = triaxial_job(config)
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    s = write(result, out)
    _common.say(
        args,
        f"{s['n_grains']} grains, s3 = {s['confining']:g} Pa, mu = {s['friction']:g}: peak q = "
        f"{s['peak_deviator_stress']:.4g} Pa at axial strain {s['axial_strain_at_peak']:.4f}, peak phi = "
        f"{s['peak_friction_angle_deg']:.2f} deg, residual phi = {s['residual_friction_angle_deg']:.2f} deg; "
        f"{s['steps']} steps of dt = {s['dt']:.3g} s in {s['seconds']:.1f} s -> {out}/triaxial.csv",
    )
    return 0
