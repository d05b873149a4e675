"""``poregas dem inflow-outflow``: the multistep inflow/outflow test (Fig. 17), registered by :mod:`.dem_fluid`.

Writes ``inflow_outflow.csv`` (``time, boundary_pressure, pore_pressure,
net_inflow, pore_volume`` at the interior pore, plus ``pore_mass``,
``deep_pore_pressure``, ``deep_net_inflow``, ``layer_pore_volume``, ``volume_inflow``,
``deep_volume_inflow``: the part of each inflow that fills its pore's volume change), ``summary.json`` (the keys every
fluid test writes and the pores' depths, the predicted diffusivity, the stage
time) and ``inflow_outflow.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import _common

#: Files the test writes in ``--out`` (besides ``checkpoint/``).
OUTPUT_FILES = ("inflow_outflow.csv", "summary.json", "inflow_outflow.png")


def add_options(g) -> None:
    """The inflow-outflow options not shared with the other fluid tests (``g`` an argument group)."""
    num = _common._number
    g.add_argument("--stage-pressure", type=num, default=None,
                   help="inflow-outflow: boundary-pressure increment of a stage, Pa (1e6)")
    g.add_argument("--stage-duration", type=num, default=None,
                   help="inflow-outflow: length of a stage in units of H^2 / D (3)")
    g.add_argument("--fixed-grains", action="store_true", default=None,
                   help="inflow-outflow: hold the grains (rigid skeleton; pore volumes change by Eq. 7 alone)")
    g.add_argument("--sample", choices=("periodic", "walled"), default=None,
                   help="inflow-outflow: a fixed periodic cell sealed on its last axis (default), or walls on it, "
                        "the lower fixed and impermeable, the upper drained and held at the total stress "
                        "--confining (the paper's set-up: the sample swells stage by stage)")


def write(result, out: str | Path) -> dict:
    """Write ``inflow_outflow.csv``, ``summary.json`` and ``inflow_outflow.png`` into ``out``; returns the summary."""
    from ..plots.inflow_outflow import inflow_outflow_figure
    from .dem_fluid import write_lab

    def figure(s: dict):
        return inflow_outflow_figure(result.table, title=f"multistep inflow/outflow, {s['dim']}D, "
                                                         f"{s['n_grains']} grains")

    return write_lab(out, "inflow_outflow", result.table, result.summary(), figure)


def run(args: argparse.Namespace, config, out: Path) -> int:
    """Run :func:`~poregas.dem.inflow_outflow.inflow_outflow_job` on ``config``, write, print the summary."""
    from ..dem.inflow_outflow import inflow_outflow_job
    from .dem_fluid import run_job

    s = write(run_job(inflow_outflow_job, config), out)
    _common.say(args, f"{s['n_grains']} grains, {s['n_domains']} domains, {s['stages']} stages of "
                      f"{s['stage_time']:.3g} s: mass balance {s['mass_balance_error']:.2g}; wrote {out}")
    return 0
