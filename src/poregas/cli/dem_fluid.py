"""``poregas dem uniaxial|isochoric|consolidation``: the coupled DEM-fluid lab tests (registered under ``poregas dem``).

* ``uniaxial`` applies a sudden pressure at the top face of a periodic sample
  sealed along its last axis (the far face impermeable, the grains fixed) and
  writes ``uniaxial.csv`` (``time, position, pressure``: width-averaged,
  position from the pressurised face), ``summary.json``
  (``diffusivity_predicted, diffusivity_fitted, boundary_pressure, length,
  rms_error``, ...) and ``uniaxial.png``.
* ``isochoric`` ramps the pore pressure in stages in a fixed periodic cell,
  compressible grains, for the bonded ("tension") and unbonded ("no-tension")
  material: ``isochoric.csv`` (``fluid_pressure, wall_stress, broken_bonds,
  material``, ...), ``summary.json`` (``slope_tension, slope_no_tension,
  slope_predicted``, ...), ``isochoric.png``.
* ``consolidation`` steps the total stress on the drained top wall of a
  walled saturated sample: ``consolidation.csv`` (``time,
  degree_of_consolidation, settlement, total_stress, effective_stress,
  mean_excess_pressure``, ...), ``summary.json`` (``cv_predicted,
  drainage_length, max_u_error``, ...), ``consolidation.png``.

Every summary has ``mass_balance_error, n_grains, n_domains, steps, seconds,
pressure_update``; ``--vtk`` writes the domains (cells coloured by pressure)
and grains as ``.pvd`` series in ``OUT/vtk`` (one frame a record; isochoric: a stage). A
run checkpoints in ``OUT/checkpoint``: rerunning the same command resumes it.
Options a test does not take keep their value unused; the fluid options
default to each test's own defaults (its config class).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..io.files import write_csv, write_json
from . import _common

#: The coupled lab tests this module runs.
TESTS = ("uniaxial", "isochoric", "consolidation", "inflow-outflow")
#: Files a uniaxial run writes in ``--out`` (besides ``checkpoint/``).
OUTPUT_FILES = ("uniaxial.csv", "summary.json", "uniaxial.png")
#: Files each test writes in ``--out`` (besides ``checkpoint/`` and ``vtk/``).
TEST_FILES = {"uniaxial": OUTPUT_FILES, "isochoric": ("isochoric.csv", "summary.json", "isochoric.png"),
              "consolidation": ("consolidation.csv", "summary.json", "consolidation.png"),
              "inflow-outflow": ("inflow_outflow.csv", "summary.json", "inflow_outflow.png")}


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the fluid options of the coupled tests to the ``dem`` parser (the grain options are shared).

    Options left at None take the test's own default (:class:`~poregas.dem.uniaxial.UniaxialConfig`,
    :class:`~poregas.dem.isochoric.IsochoricConfig`, :class:`~poregas.dem.consolidation.ConsolidationConfig`).
    """
    num = _common._number
    integer = lambda s: _common._number(s, int)
    g = p.add_argument_group("pore fluid (uniaxial, isochoric, consolidation)")
    g.add_argument("--bulk-modulus", type=num, default=None,
                   help="fluid bulk modulus K_f, Pa (uniaxial, isochoric 2.2e9 water; consolidation 2e7)")
    g.add_argument("--viscosity", type=num, default=None,
                   help="fluid viscosity, Pa s (uniaxial 1e-3; consolidation: the one reaching --duration in "
                        "--steps)")
    g.add_argument("--a0", type=num, default=None, help="Eq. 9 aperture at zero gap, in mean radii (default 0.02)")
    g.add_argument("--aperture-multiplier", type=num, default=None, help="Eq. 9 multiplier f (default 1)")
    g.add_argument("--conductance", choices=("lubrication", "paper"), default=None,
                   help="throat law: slot/tube Poiseuille of the aperture (default) or Eq. 6 with a constant --kappa")
    g.add_argument("--kappa", type=num, default=None, help="Eq. 6 conductance constant (with --conductance paper)")
    g.add_argument("--boundary-pressure", type=num, default=None,
                   help="uniaxial: pressure applied at the top face, Pa (1e5)")
    g.add_argument("--duration", type=num, default=None,
                   help="run length: uniaxial in units of H^2 / D (0.5), consolidation as T_v (1.5)")
    g.add_argument("--steps", type=integer, default=None,
                   help="uniaxial: fluid time steps (400); consolidation: DEM steps to --duration (40000)")
    g.add_argument("--records", type=integer, default=None, help="records (uniaxial 20, consolidation 40)")
    g.add_argument("--bins", type=integer, default=None, help="uniaxial: slabs of a profile (20)")
    g.add_argument("--pressure-update", choices=("implicit", "explicit"), default=None,
                   help="backward Euler, one sparse solve a step (default), or explicit sub-steps")
    g.add_argument("--max-pressure", type=num, default=None, help="isochoric: pore pressure of the last stage, Pa "
                                                                  "(1e6)")
    g.add_argument("--stages", type=integer, default=None, help="isochoric: pressure stages after 0 (10)")
    g.add_argument("--records-per-stage", type=integer, default=None, help="isochoric: records a stage (4)")
    g.add_argument("--grain-bulk-modulus", type=num, default=None, help="isochoric: grain K_s of Eq. 7, Pa (2e8)")
    g.add_argument("--bond-strength", type=num, default=None,
                   help="isochoric: tensile bond force of the tension material / r_mean^(d-1), Pa (1.2e5)")
    g.add_argument("--load", type=num, default=None, help="consolidation: total-stress step, Pa (2e4)")
    g.add_argument("--preload", type=num, default=None,
                   help="consolidation: the dry oedometric load-unload cycle before the step, to confining + "
                        "PRELOAD x load (2; 0: none)")
    g.add_argument("--grain-steps", type=integer, default=None,
                   help="consolidation: DEM steps a fluid step at most (4; fewer when the fluid's time-step limit asks)")
    g.add_argument("--throat-update-every", type=integer, default=None,
                   help="consolidation: coupled steps between updates of the conductances, force weights and "
                        "implicit factor (1: every step, the default; 0: at a remesh only, as YADE's FlowEngine)")
    g.add_argument("--aspect", type=num, default=None,
                   help="consolidation: height (loaded axis) over width of the generated pack (1: a cube; e.g. 4: "
                        "many grain layers for few grains)")
    g.add_argument("--gauge", type=num, default=None,
                   help="consolidation: interior strain gauge between the grain layers at GAUGE and 1 - GAUGE of "
                        "the height, with its own M, k and Terzaghi's sub-layer series (0: none, the default; "
                        "< 0.5); --duration and --steps then count its T_v")
    from . import dem_inflow

    dem_inflow.add_options(g)


def _config_class(test: str):
    from ..dem.consolidation import ConsolidationConfig
    from ..dem.inflow_outflow import InflowOutflowConfig
    from ..dem.isochoric import IsochoricConfig
    from ..dem.uniaxial import UniaxialConfig

    return {"uniaxial": UniaxialConfig, "isochoric": IsochoricConfig, "consolidation": ConsolidationConfig,
            "inflow-outflow": InflowOutflowConfig}[test]


def config_from_args(args: argparse.Namespace, out: Path | None = None):
    """The config of ``args.test`` from the parsed options (None: the test's default; refusals as UserError)."""
    import dataclasses

    test = getattr(args, "test", None) or "uniaxial"
    cls = _config_class(test)
    names = {f.name for f in dataclasses.fields(cls)}
    opts = {k: getattr(args, k) for k in names if getattr(args, k, None) is not None}
    if out is not None:
        opts.update(checkpoint_dir=str(out / "checkpoint"), progress=not args.quiet)
        if getattr(args, "vtk", False) and "vtk_dir" in names:
            opts["vtk_dir"] = str(out / "vtk")
    try:
        return cls.from_options(opts)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def write_lab(out: str | Path, name: str, table, summary: dict, figure) -> dict:
    """Write a lab test's ``<name>.csv`` (``table``), ``summary.json`` and ``<name>.png`` (``figure(summary)``, a
    Matplotlib figure) into ``out``, atomically; returns the summary."""
    from ..plots import save_figure

    out = Path(out)
    write_csv(out / f"{name}.csv", table)
    write_json(out / "summary.json", summary)
    save_figure(figure(summary), out / f"{name}.png")
    return summary


def run_job(job, config):
    """``job(config)``, its refusals (and a checkpoint of another run in ``--out``) as one-line UserErrors."""
    from ..io.checkpoint import CheckpointMismatch

    try:
        return job(config)
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def write(result, out: str | Path) -> dict:
    """Write ``uniaxial.csv``, ``summary.json`` and ``uniaxial.png`` into ``out``; returns the summary."""
    from ..dem.uniaxial import diffusion_profile
    from ..plots.dem_fluid import uniaxial_figure

    def figure(s: dict):
        return uniaxial_figure(result.profiles, length=s["length"], boundary_pressure=s["boundary_pressure"],
                               diffusivity=s["diffusivity_predicted"], solution=diffusion_profile,
                               title=f"uniaxial pressurization, {s['dim']}D, {s['n_grains']} grains: "
                                     f"D fitted / predicted = "
                                     f"{s['diffusivity_fitted'] / s['diffusivity_predicted']:.3f}")

    return write_lab(out, "uniaxial", result.profiles, result.summary(), figure)


def write_isochoric(result, out: str | Path) -> dict:
    """Write ``isochoric.csv``, ``summary.json`` and ``isochoric.png`` into ``out``; returns the summary."""
    from ..plots.dem_fluid import isochoric_figure

    table = dict(result.table)
    table["material"] = [str(m) for m in table["material"]]

    def figure(s: dict):
        return isochoric_figure(result.table, slope_predicted=s["slope_predicted"],
                                title=f"isochoric pressurization, {s['dim']}D, {s['n_grains']} grains: "
                                      f"slopes {s['slope_tension']:.3f} (tension), "
                                      f"{s['slope_no_tension']:.3f} (no tension), predicted "
                                      f"{s['slope_predicted']:.3f}")

    return write_lab(out, "isochoric", table, result.summary(), figure)


def write_consolidation(result, out: str | Path) -> dict:
    """Write ``consolidation.csv``, ``summary.json`` and ``consolidation.png`` into ``out``; returns the summary."""
    from ..plots.dem_fluid import consolidation_figure

    def figure(s: dict):
        err = s["max_u_error"]
        return consolidation_figure(result.table, title=f"drained consolidation, {s['dim']}D, {s['n_grains']} "
                                                        f"grains: max |U - U_T| = "
                                                        f"{err if err is None else round(err, 3)}")

    return write_lab(out, "consolidation", result.table, result.summary(), figure)


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> the test's job -> its writer -> print the summary."""
    test = args.test
    config_from_args(args)
    out = _common.out_dir(args)
    config = config_from_args(args, out)
    if test == "inflow-outflow":
        from . import dem_inflow

        return dem_inflow.run(args, config, out)
    if test == "uniaxial":
        from ..dem.uniaxial import uniaxial_job as job
    elif test == "isochoric":
        from ..dem.isochoric import isochoric_job as job
    else:
        from ..dem.consolidation import consolidation_job as job
    result = run_job(job, config)
    if test == "uniaxial":
        s = write(result, out)
        _common.say(args, f"{s['n_grains']} grains, {s['n_domains']} domains: D predicted "
                          f"{s['diffusivity_predicted']:.4g} m^2/s, fitted {s['diffusivity_fitted']:.4g}; rms error "
                          f"{s['rms_error']:.3g} of p_b; mass balance {s['mass_balance_error']:.2g}; wrote {out}")
    elif test == "isochoric":
        s = write_isochoric(result, out)
        _common.say(args, f"{s['n_grains']} grains: wall-stress slope {s['slope_tension']:.3f} (tension), "
                          f"{s['slope_no_tension']:.3f} (no tension), predicted {s['slope_predicted']:.3f}; "
                          f"{s['total_broken_bonds']} bonds broken; wrote {out}")
    else:
        s = write_consolidation(result, out)
        _common.say(args, f"{s['n_grains']} grains, {s['n_domains']} domains: c_v predicted {s['cv_predicted']:.4g}"
                          f" m^2/s, max |U - U_T| {s['max_u_error']:.3g}; mass balance "
                          f"{s['mass_balance_error']:.2g}; wrote {out}")
    return 0
