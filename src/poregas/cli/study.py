"""``poregas study``: the default main job — sorting versus drainage, with a report folder."""

from __future__ import annotations

import argparse
import dataclasses
import html
import time
from pathlib import Path

import numpy as np

from ..io.files import atomic_write, write_csv, write_json
from . import _common


def register(sub) -> None:
    """Add the ``study`` sub-command."""
    p = sub.add_parser(
        "study",
        help="the main job: pack sediments of different sorting, drain their periodic networks, write a report",
        description="Pack a set of model sediments of increasing sorting (like the paper's Table 1), extract "
        "their infinite-acting networks, drain them with and without pendular-ring connectivity, and write a "
        "report folder: Table 1, Fig. 7-10 analogues, the numbers behind them and a short summary.",
    )
    p.add_argument("--full", action="store_true", help="the paper's sizes (5,000-7,000 grains a pack)")
    p.add_argument("--n", type=int, default=None, help="grains per sediment, overriding the default sizes")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--sources", type=int, default=5, help="gas source pores per drainage (default 5)")
    p.add_argument("--dc", type=float, default=0.05, help="dimensionless curvature step (default 0.05)")
    _common.add_common(p, "poregas-study")
    p.set_defaults(func=run)


def _fmt(v) -> str:
    if isinstance(v, (float, np.floating)):
        return "nan" if not np.isfinite(v) else f"{v:.4g}"
    return str(v)


def _summary_text(table: dict, finite: dict, first: dict) -> str:
    rows = len(table["sediment"])
    s0 = np.asarray(table["trask_sorting"])
    ct = np.asarray(table["threshold_curvature"], float)
    lines = ["poregas study: drainage of infinite-acting networks of model sediments", ""]
    for i in range(rows):
        lines.append(
            f"- {table['sediment'][i]}: N = {table['n'][i]}, porosity {table['porosity'][i]:.3f}, S0 = {s0[i]:.3f}: "
            f"threshold C = {ct[i]:.2f} (wrap at {table['wrap_curvature'][i]:.2f}), throats open at threshold "
            f"{table['throats_open_at_threshold'][i]:.2f}, invaded {table['throats_invaded_at_threshold'][i]:.3f}, "
            f"Sw_irr = {table['sw_irreducible'][i]:.3f} with rings, {table['sw_irreducible_no_rings'][i]:.3f} throats only"
        )
    order = np.argsort(s0)
    falls = bool(np.all(np.diff(ct[order]) <= 0.05))
    lines += [
        "",
        f"Threshold curvature {'falls' if falls else 'does not fall monotonically'} as sorting widens "
        f"(from {ct[order][0]:.2f} at S0 = {s0[order][0]:.2f} to {ct[order][-1]:.2f} at S0 = {s0[order][-1]:.2f}); "
        "the paper: 5-6 for S0 < 1.1, 2-3 for S0 > 1.2.",
        f"Irreducible Sw with rings: mean {np.mean(table['sw_irreducible']):.3f} (paper: 0.19, 0.1675 for equal spheres); "
        f"throats only: mean {np.mean(table['sw_irreducible_no_rings']):.3f}.",
        f"Fraction of throats with C_crit below C at the threshold: mean {np.mean(table['throats_open_at_threshold']):.2f} "
        "(bond percolation on the 4-connected network: about 0.5).",
    ]
    if finite:
        lines.append(
            f"Boundary effect ({table['sediment'][0]}): finite sub-box network (inlet x-, outlet x+) drains at "
            f"C = {finite.get('threshold_curvature', float('nan')):.2f} with Sw_irr = "
            f"{finite.get('sw_irreducible', float('nan')):.3f}; periodic: C = {first.get('threshold_curvature', float('nan')):.2f}, "
            f"Sw_irr = {first.get('sw_irreducible', float('nan')):.3f}. In the finite network gas enters over a whole "
            "face and water escapes wherever it still touches the outlet face, so water beside the outlet is never "
            "trapped and the threshold is set by a path across a small box; the periodic network has no boundary, "
            "and escape requires a wetting cluster that wraps the cell."
        )
    return "\n".join(lines) + "\n"


def _html(table: dict, text: str, figures: list[tuple[str, str]]) -> str:
    cols = list(table)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(_fmt(table[c][i]))}</td>" for c in cols) + "</tr>"
        for i in range(len(table["sediment"]))
    )
    figs = "".join(
        f'<figure><img src="{html.escape(f)}" width="520"><figcaption>{html.escape(cap)}</figcaption></figure>'
        for f, cap in figures
    )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>poregas study</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse;"
        "font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px}figure{display:inline-block;margin:8px}"
        "figcaption{font-size:12px;max-width:520px}</style></head><body>"
        f"<h1>poregas study</h1><h2>Table 1: model sediments and their drainage</h2><table><tr>{head}</tr>{body}</table>"
        f"<h2>Summary</h2><pre>{html.escape(text)}</pre><h2>Figures</h2>{figs}</body></html>"
    )


def run(args: argparse.Namespace) -> int:
    """Run the study and write the report folder."""
    from ..analysis import hydrate_regimes
    from ..plots import save_figure
    from ..plots import study as figs
    from ..study import default_sediments, run_study

    if args.sources < 1:
        raise _common.UserError(f"--sources must be >= 1, got {args.sources}")
    if not args.dc > 0:
        raise _common.UserError(f"--dc must be > 0, got {args.dc}")
    if args.n is not None and args.n < 100:
        raise _common.UserError(f"--n must be >= 100 for a meaningful network, got {args.n}")
    out = _common.out_dir(args)
    t0 = time.perf_counter()
    sediments = default_sediments(args.full)
    if args.n is not None:
        sediments = [dataclasses.replace(s, n=args.n) for s in sediments]
    res = run_study(sediments, seed=args.seed, sources=args.sources, dc=args.dc,
                    progress=not args.quiet)
    table = res.table
    write_csv(out / "table1.csv", {k: np.asarray(v) for k, v in table.items()})
    curves_dir = Path(out) / "curves"
    for name, curve in res.curves.items():
        safe = name.replace("~", "").replace("/", "_")
        write_csv(curves_dir / f"drainage_{safe}.csv", curve)
        write_csv(curves_dir / f"drainage_{safe}_no_rings.csv", res.curves_no_rings[name])
    if res.finite_curve:
        write_csv(curves_dir / "drainage_finite_subbox.csv", res.finite_curve)
    last = table["sediment"][-1]
    lc = res.curves[last]
    regimes = hydrate_regimes(lc["curvature"], lc["interface_area_connected_fraction"],
                              table["threshold_curvature"][-1])
    figures = [
        ("fig7_drainage_curves.png", "Fig. 7 analogue: C against Sw; wider sorting drains at lower C."),
        ("fig8_throat_cdf.png", "Fig. 8 analogue: throat-size CDF; dotted lines mark the Eq. 1 radius at threshold."),
        ("fig9_connected_interface.png", "Fig. 9 analogue: fraction of interface area on connected water."),
        ("fig10_regimes.png", f"Fig. 10 analogue ({last}): hydrate-growth limiting regimes along drainage."),
        ("boundary_effect.png", "Periodic against finite network of the same pack."),
    ]
    save_figure(figs.drainage_curves_figure(table, res.curves, res.curves_no_rings), out / figures[0][0])
    save_figure(figs.throat_cdf_figure(table, res.throat_radii), out / figures[1][0])
    save_figure(figs.connected_interface_figure(table, res.curves), out / figures[2][0])
    save_figure(figs.regimes_figure(res.curves[last], regimes, title=last), out / figures[3][0])
    if res.finite_curve:
        first = table["sediment"][0]
        save_figure(figs.boundary_effect_figure(res.curves[first], res.finite_curve, first), out / figures[4][0])
    else:
        figures.pop()
    text = _summary_text(table, res.finite_summary, res.periodic_summary_first)
    text += f"\nWall time {time.perf_counter() - t0:.1f} s.\n"
    atomic_write(out / "summary.txt", text)
    write_json(out / "summary.json", {"table": table, "finite_subbox": res.finite_summary,
                                      "full": args.full, "seed": args.seed})
    atomic_write(out / "report.html", _html(table, text, figures))
    _common.say(args, text + f"Report: {out}/report.html")
    return 0
