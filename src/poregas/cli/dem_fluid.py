"""``poregas dem uniaxial``: the coupled DEM-fluid lab tests (registered under ``poregas dem``).

``poregas dem uniaxial --dim {2,3} --n N --seed K --out DIR`` applies a sudden
pressure at the top face of a periodic sample sealed along its last axis (the
far face impermeable, the grains fixed) and writes ``uniaxial.csv`` (``time,
position, pressure``: width-averaged, position from the pressurised face),
``summary.json`` (``mass_balance_error, n_grains, n_domains, steps, seconds,
pressure_update, diffusivity_predicted, diffusivity_fitted, boundary_pressure,
length, rms_error``, ...) and ``uniaxial.png``. The run checkpoints in
``OUT/checkpoint``: rerunning the same command resumes it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..io.files import write_csv, write_json
from . import _common

#: The coupled lab tests this module runs.
TESTS = ("uniaxial",)
#: Files a uniaxial run writes in ``--out`` (besides ``checkpoint/``).
OUTPUT_FILES = ("uniaxial.csv", "summary.json", "uniaxial.png")


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the fluid options of the coupled tests to the ``dem`` parser (the grain options are shared)."""
    num = _common._number
    g = p.add_argument_group("pore fluid (uniaxial)")
    g.add_argument("--bulk-modulus", type=num, default=2.2e9, help="fluid bulk modulus K_f, Pa (default 2.2e9, water)")
    g.add_argument("--viscosity", type=num, default=1e-3, help="fluid viscosity, Pa s (default 1e-3)")
    g.add_argument("--a0", type=num, default=0.02, help="Eq. 9 aperture at zero gap, in mean radii (default 0.02)")
    g.add_argument("--aperture-multiplier", type=num, default=1.0, help="Eq. 9 multiplier f (default 1)")
    g.add_argument("--conductance", choices=("lubrication", "paper"), default="lubrication",
                   help="throat law: slot/tube Poiseuille of the aperture (default) or Eq. 6 with a constant --kappa")
    g.add_argument("--kappa", type=num, default=1.0, help="Eq. 6 conductance constant (with --conductance paper)")
    g.add_argument("--boundary-pressure", type=num, default=1e5, help="pressure applied at the top face, Pa")
    g.add_argument("--duration", type=num, default=0.5, help="run length in units of H^2 / D (default 0.5)")
    g.add_argument("--steps", type=lambda s: _common._number(s, int), default=400, help="fluid time steps (400)")
    g.add_argument("--records", type=lambda s: _common._number(s, int), default=20, help="profiles recorded (20)")
    g.add_argument("--bins", type=lambda s: _common._number(s, int), default=20, help="slabs of a profile (20)")
    g.add_argument("--pressure-update", choices=("implicit", "explicit"), default="implicit",
                   help="backward Euler, one sparse solve a step (default), or explicit sub-steps")


def config_from_args(args: argparse.Namespace, out: Path | None = None):
    """The :class:`~poregas.dem.uniaxial.UniaxialConfig` of the parsed options (refusals as UserError)."""
    from ..dem.uniaxial import UniaxialConfig

    if getattr(args, "vtk", False):
        raise _common.UserError("--vtk: VTK frames of the uniaxial test are not written yet")
    try:
        config = UniaxialConfig.from_options(args)
        if out is not None:
            config = UniaxialConfig.from_options({**config.__dict__, "checkpoint_dir": str(out / "checkpoint"),
                                                  "progress": not args.quiet})
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    return config


def write(result, out: str | Path) -> dict:
    """Write ``uniaxial.csv``, ``summary.json`` and ``uniaxial.png`` into ``out``; returns the summary."""
    from ..dem.uniaxial import diffusion_profile
    from ..plots import save_figure
    from ..plots.dem_fluid import uniaxial_figure

    out = Path(out)
    write_csv(out / "uniaxial.csv", result.profiles)
    summary = result.summary()
    write_json(out / "summary.json", summary)
    fig = uniaxial_figure(result.profiles, length=summary["length"], boundary_pressure=summary["boundary_pressure"],
                          diffusivity=summary["diffusivity_predicted"], solution=diffusion_profile,
                          title=f"uniaxial pressurization, {summary['dim']}D, {summary['n_grains']} grains: "
                                f"D fitted / predicted = "
                                f"{summary['diffusivity_fitted'] / summary['diffusivity_predicted']:.3f}")
    save_figure(fig, out / "uniaxial.png")
    return summary


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.dem.uniaxial.uniaxial_job` -> :func:`write` -> print the summary."""
    from ..dem.uniaxial import uniaxial_job
    from ..io.checkpoint import CheckpointMismatch

    config_from_args(args)
    out = _common.out_dir(args)
    config = config_from_args(args, out)
    try:
        result = uniaxial_job(config)
    except CheckpointMismatch as exc:
        raise _common.UserError(exc.message("--out")) from None
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    s = write(result, out)
    _common.say(args, f"{s['n_grains']} grains, {s['n_domains']} domains: D predicted {s['diffusivity_predicted']:.4g}"
                      f" m^2/s, fitted {s['diffusivity_fitted']:.4g}; rms error {s['rms_error']:.3g} of p_b; "
                      f"mass balance {s['mass_balance_error']:.2g}; wrote {out}")
    return 0
