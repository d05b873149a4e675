"""``poregas sweep CONFIG.toml``: the product of option lists of a command, run as Dask tasks, one folder a run.

The sweep file names the command and lists values under its own option names
(:mod:`poregas.sweep.config`). Every run goes to ``OUT/runs/<id>/`` with the
command's usual files; ``OUT/runs.csv`` (one row a finished run: ``run, id,
status, seconds, error, folder``, the grid values and ``<stage>/<key>`` of each
stage's summary) is rewritten as runs finish, and a rerun skips the runs
already done. At the end ``results.csv`` (the tidy table of every finished
run), ``spread.csv`` (mean and std over realisations: runs that differ only in
their seeds), for drain sweeps ``drainage_spread.png`` and
``threshold_vs_sorting.png``, and ``report.html``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..io.files import atomic_write
from . import _common


def register(sub) -> None:
    """Add the ``sweep`` sub-command."""
    p = sub.add_parser(
        "sweep",
        help="run a command over the product of option lists as Dask tasks (local cluster or a scheduler)",
        description="Run every combination of the option values listed in CONFIG.toml ([sweep] command = pack, "
        "network, drain, pqs, 'dem triaxial' or 'dem uniaxial'; [sweep.grid] option = [values]) as Dask tasks: "
        "on an embedded local cluster of every core by default, or on a running scheduler (--scheduler). A "
        "drain or network run packs first. Each run writes the command's files into OUT/runs/<id>/; runs.csv "
        "lists every finished run (status done / skipped / failed, seconds, the run's summary). A rerun skips "
        "the runs already done (recognised by a hash of their parameters) and reruns failed ones.",
    )
    p.add_argument("sweep_file", metavar="CONFIG.toml", help="the sweep file ([sweep] command and [sweep.grid])")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of a running Dask scheduler (tcp://host:8786; its workers must see --out and the "
                        "input files); default: an embedded local cluster")
    p.add_argument("--workers", type=_common.positive_int, default=None,
                   help="worker processes of the local cluster (default: every core); each gets cores / workers "
                        "numba threads")
    p.add_argument("--no-plots", action="store_true", help="skip the commands' PNG figures in the run folders")
    _common.add_common(p, "poregas-sweep")
    p.set_defaults(func=run, resumable=True)


def report_page(result, figures: list[tuple[str, str]]) -> str:
    """``report.html`` of a sweep: the grid, the spread over realisations, its figures, failures and versions."""
    from ..report import Report
    from ..sweep.aggregate import spread_table

    out, config = Path(result.out), result.config
    page = Report(f"poregas sweep: {config.command}")
    page.section("Parameters")
    counts = result.counts()
    page.parameters({"command": config.command, "sweep file": config.source, "runs": len(config.runs),
                     **{f"runs {k}": v for k, v in counts.items()}}, caption="The sweep")
    values: dict[str, list] = {}
    for run in config.runs:
        for k, v in run.params.items():
            values.setdefault(k, [])
            if v not in values[k]:
                values[k].append(v)
    page.table(["option", "values"], [[k, ", ".join(map(str, v))] for k, v in values.items()],
               caption="The grid: every combination of these values is a run")
    spread = spread_table(config, result.records)
    if len(spread):
        page.section("Spread over realisations")
        stages = [s for s, _ in config.runs[0].stages][::-1]  # the command's own summary first, then the pack's
        keys = [c for c in spread.columns if "/" not in c]
        means = [c for s in stages for c in spread.columns if c.startswith(f"{s}/") and c.endswith("/mean")]
        cols = (keys + means)[:16]
        head, rows = [], []
        for c in cols:
            head.append(c.replace("/mean", " (mean ± std)"))
        for i in range(len(spread)):
            row = []
            for c in cols:
                v = spread[c][i]
                if c.endswith("/mean"):
                    s = spread[c[: -len("mean")] + "std"][i]
                    row.append(f"{v:.4g}" if math.isnan(s) else f"{v:.4g} ± {s:.2g}")
                else:
                    row.append(v)
            rows.append(row)
        page.table(head, rows, caption="Mean ± sample standard deviation over each group's realisations "
                                       "(spread.csv has every column)")
        for name, caption in figures:
            page.figure(out / name, caption)
    failed = [r for r in result.records if r is not None and r["status"] == "failed"]
    if failed:
        page.section("Failed runs")
        page.table(["run", "folder", "error"], [[r["index"], f"runs/{r['id'][:16]}", r["error"]] for r in failed])
    page.versions()
    return page.html()


def run(args: argparse.Namespace) -> int:
    """Read and check the sweep file -> the engine's options -> :func:`~poregas.sweep.run_sweep` -> aggregate."""
    from ..sweep import (
        Engine,
        SweepConfigError,
        read_sweep_config,
        run_sweep,
        write_aggregate,
    )

    try:
        config = read_sweep_config(args.sweep_file)
        engine = Engine(args.scheduler, args.workers)
    except (SweepConfigError, TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None
    out = _common.out_dir(args)
    try:  # the engine starts only if a run is left to do
        result = run_sweep(config, out, engine=engine, plots=not args.no_plots, progress=not args.quiet)
    except ValueError as exc:  # a scheduler that cannot be reached
        raise _common.UserError(str(exc)) from None
    figures = write_aggregate(result, plots=not args.no_plots)
    atomic_write(out / "report.html", report_page(result, figures))
    counts = result.counts()
    _common.say(args, f"{len(config.runs)} runs of poregas {config.command}: {counts['done']} done, "
                      f"{counts['skipped']} skipped (done before), {counts['failed']} failed -> {out}/runs.csv")
    if counts["failed"]:
        print(f"poregas sweep: {counts['failed']} run(s) failed; their errors are in {out}/runs.csv (column error) "
              "and runs/<id>/error.txt; a rerun retries them", file=sys.stderr)
        return 1
    return 0
