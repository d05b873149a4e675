"""``poregas study``: the default main job — sorting versus drainage, with a report folder.

The report states every number the paper publishes beside poregas's as
paper / poregas / difference (:func:`poregas.study.compare_with_paper`) and
flags those more than 10 % apart with the likely reason.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..io.files import atomic_write, write_csv, write_json
from . import _common

if TYPE_CHECKING:
    from ..study import StudyConfig, StudyResult

#: Table 1 of the report: the sediments and their packs (study-table columns, in order)
SEDIMENT_COLUMNS = ("sediment", "paper_pack", "n", "mean_radius", "std_radius", "porosity_target", "porosity",
                    "jammed", "paper_porosity", "trask_sorting", "paper_sorting", "max_overlap", "n_pores",
                    "negative_pores")
#: Table 2 of the report: drainage of the periodic networks
DRAINAGE_COLUMNS = ("sediment", "trask_sorting", "median_throat_radius", "median_throat_c_crit",
                    "threshold_curvature", "wrap_curvature", "throats_open_at_threshold",
                    "throats_invaded_at_threshold", "sw_irreducible_pores", "sw_irreducible_with_rings",
                    "c_irreducible", "sw_irreducible_no_rings", "realisations", "threshold_curvature_sd",
                    "sw_irreducible_with_rings_sd")
_DIGITS = {"mean_radius": 3, "std_radius": 3, "porosity_target": 3, "porosity": 3, "paper_porosity": 2,
           "trask_sorting": 3, "paper_sorting": 2, "median_throat_radius": 3,
           "median_throat_c_crit": 2, "threshold_curvature": 2, "wrap_curvature": 2, "c_irreducible": 2,
           "threshold_curvature_sd": 2, "porosity_sd": 3}


def register(sub) -> None:
    """Add the ``study`` sub-command."""
    p = sub.add_parser(
        "study",
        help="the main job: pack sediments of different sorting, drain their periodic networks, write a report",
        description="Pack a set of model sediments of increasing sorting (S0 1.0-1.65 by default; with --full "
        "the paper's Table 1), extract their infinite-acting networks, drain them with and without "
        "pendular-ring connectivity, and write a report folder: Table 1, Fig. 7-10 analogues, the numbers "
        "behind them, and every number the paper publishes beside poregas's (paper / poregas / difference).",
    )
    p.add_argument("--full", action="store_true",
                   help="the paper's Table 1: its twelve packs (5,000-7,000 grains) plus equal spheres")
    p.add_argument("--n", type=int, default=None, help="grains per sediment, overriding the default sizes (at least 100; below about 400 the widest sediments' largest grains often do not fit the periodic cell, and the study stops naming the sediment)")
    p.add_argument("--seed", type=_common.seed, default=0, help="random seed (default 0)")
    p.add_argument("--sources", type=int, default=5, help="gas source pores per drainage (default 5)")
    p.add_argument("--dc", type=float, default=0.05, help="dimensionless curvature step (default 0.05)")
    p.add_argument("--realisations", type=int, default=1,
                   help="packs per sediment, each with its own seed (default 1); the tables give their means and "
                        "standard deviations, the C-Sw figure their spread")
    p.add_argument("--workers", type=_common.positive_int, default=None,
                   help="run the sediments in parallel on an embedded Dask cluster of this many worker processes "
                        "(--full does so by default, on every core); the results do not change")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run the sediments on the workers of this running Dask scheduler (tcp://host:8786)")
    _common.add_common(p, "poregas-study")
    p.set_defaults(func=run)


# -- formatting -----------------------------------------------------------------------------------


def _fmt(v, col: str = "") -> str:
    """One table cell: floats to the column's decimals (4 significant digits otherwise), NaN blank."""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return "–" if np.isnan(v) else str(v)
        return f"{v:.{_DIGITS[col]}f}" if col in _DIGITS else f"{v:.3g}" if abs(v) < 1 else f"{v:.4g}"
    return str(v) if v != "" else "–"


def _num(v: float, sign: str = "", like: float | None = None) -> str:
    """A compared number: 2 decimals for values from 1 up (curvatures, S0), 3 below (fractions, porosities);
    ``like`` picks the decimals from another value (a difference is written like the value it is of)."""
    if not np.isfinite(v):
        return "–"
    ref = v if like is None else like
    digits = 2 if abs(ref) >= 1 else 3
    return f"{v + 0.0 if round(v, digits) else 0.0:{sign}.{digits}f}"  # no "-0.00"


def _fmt_paper(v) -> str:
    if isinstance(v, (list, tuple)):
        return f"{v[0]:g}–{v[1]:g}"
    return f"{v:g}"


def _fmt_diff(row: dict) -> str:
    d, r = row["difference"], row["relative_difference"]
    if not np.isfinite(row["poregas"]):
        return "–"
    return f"{_num(d, '+', like=row['poregas'])} ({100 * r:+.0f} %)"


def _columns(table: dict, names) -> list[str]:
    return [c for c in names if c in table]


def _reasons(comparisons: list[dict]) -> list[str]:
    """The distinct likely reasons of the flagged comparisons, in order of appearance (footnotes)."""
    out: list[str] = []
    for row in comparisons:
        if row["flagged"] and row["likely_reason"] and row["likely_reason"] not in out:
            out.append(row["likely_reason"])
    return out


_SW_TEXT = {"sw_irreducible_pores": "pore water", "sw_irreducible_with_rings": "with rings",
            "sw_irreducible_no_rings": "with rings when rings do not connect water"}


# -- summary.txt ----------------------------------------------------------------------------------


def _sediment_lines(table: dict) -> list[str]:
    lines = []
    for i, name in enumerate(table["sediment"]):
        packed = "jammed" if table["jammed"][i] else "at its target porosity"
        sw = [f"{table[c][i]:.3f} {label}" for c, label in _SW_TEXT.items() if c in table]
        lines.append(
            f"- {name}: N {table['n'][i]}, porosity {table['porosity'][i]:.3f} ({packed}), "
            f"S0 {table['trask_sorting'][i]:.3f}. Threshold C {table['threshold_curvature'][i]:.2f} "
            f"(gas wraps the cell at {table['wrap_curvature'][i]:.2f}); at the threshold "
            f"{100 * table['throats_open_at_threshold'][i]:.0f} % of throats have C_crit <= C and "
            f"{100 * table['throats_invaded_at_threshold'][i]:.0f} % hold gas. Sw_irr " + ", ".join(sw) + "."
        )
    return lines


def _trend_line(table: dict) -> str:
    """How the threshold curvature goes with sorting, naming every rise between neighbours in S0."""
    s0 = np.asarray(table["trask_sorting"], float)
    ct = np.asarray(table["threshold_curvature"], float)
    order = np.argsort(s0, kind="stable")
    s, c = s0[order], ct[order]
    rises = [f"{c[k]:.2f} at S0 {s[k]:.2f} to {c[k + 1]:.2f} at S0 {s[k + 1]:.2f}"
             for k in range(len(c) - 1) if c[k + 1] > c[k]]
    how = ("monotonically." if not rises else
           "but not monotonically: it rises from " + "; from ".join(rises) + ". For scale: the threshold of one "
           "2,000-grain pack has a standard deviation of 0.10-0.13 over seeds, and looser packs of one "
           "distribution drain at lower C (see the porosity effect).")
    return f"Threshold curvature falls from {c[0]:.2f} at S0 {s[0]:.2f} to {c[-1]:.2f} at S0 {s[-1]:.2f}, {how}"


def _comparison_lines(comparisons: list[dict]) -> list[str]:
    reasons = _reasons(comparisons)
    flagged = sum(r["flagged"] for r in comparisons)
    lines = [f"Paper / poregas / difference ({flagged} of {len(comparisons)} more than 10 % apart, marked !):"]
    for row in comparisons:
        note = f" [{reasons.index(row['likely_reason']) + 1}]" if row["flagged"] and row["likely_reason"] else ""
        lines.append(
            f"{'!' if row['flagged'] else ' '} {row['quantity']}, {row['sediment']}: paper {_fmt_paper(row['paper'])}"
            f" / poregas {_num(row['poregas'])} / {_fmt_diff(row)}{note}"
        )
    if reasons:
        lines += ["", "Likely reasons:"] + [f"[{k + 1}] {r}." for k, r in enumerate(reasons)]
    return lines


def _porosity_lines(rows: list[dict]) -> list[str]:
    if not rows:
        return []
    lines = ["Porosity effect (one grain-size distribution, jammed against looser packs):"]
    for r in rows:
        target = "jammed" if not np.isfinite(r["porosity_target"]) else f"target {r['porosity_target']:.3f}"
        if r["jammed"] and np.isfinite(r["porosity_target"]):
            target += ", below what these grains jam at: jammed"
        sw = ", ".join(f"Sw_irr {_SW_TEXT[k]} {r[k]:.3f}" for k in _SW_TEXT if k in r)
        lines.append(f"- {r['group']}: {r['sediment']} ({target}), porosity {r['porosity']:.3f}: "
                     f"threshold C {r['threshold_curvature']:.2f}, {sw}")
    return lines


def _boundary_lines(table: dict, finite: dict, first: dict) -> list[str]:
    if not finite:
        return []
    return [
        f"Boundary effect ({table['sediment'][0]}): the finite sub-box network (inlet x-, outlet x+) drains at "
        f"C = {finite['threshold_curvature']:.2f} with Sw_irr {finite['sw_irreducible_pores']:.3f} in pores, "
        f"{finite['sw_irreducible_with_rings']:.3f} with rings; the periodic one at "
        f"C = {first['threshold_curvature']:.2f} with Sw_irr {first['sw_irreducible_pores']:.3f} in pores, "
        f"{first['sw_irreducible_with_rings']:.3f} with rings (rings at C = {first['c_irreducible']:g}).",
        "In the finite network gas enters over a whole face and water escapes wherever it still touches the "
        "outlet face, so water beside the outlet is never trapped and the threshold is set by a path across a "
        "small box; the periodic network has no boundary, and escape requires a wetting cluster that wraps "
        "the cell.",
    ]


def _summary_text(table: dict, comparisons: list[dict], porosity_rows: list[dict], finite: dict,
                  first: dict) -> str:
    """summary.txt: short paragraphs and lists (sediments, trend, comparisons, porosity, boundary)."""
    paragraphs = [
        ["poregas study: drainage of infinite-acting (periodic) networks of model sediments.",
         "C = κR̄ is the dimensionless curvature: interface curvature times the mean grain radius."],
        ["Sediments:"] + _sediment_lines(table),
        [_trend_line(table),
         "The paper's 50 % of throats at the threshold is the empirical drainage threshold of equal-sphere "
         "packs (Bryant et al. 1996), not a lattice constant: bond percolation on a 4-coordinated "
         "(diamond-like) network sets in at about 0.39 (diamond lattice 0.388)."],
        _comparison_lines(comparisons),
        _porosity_lines(porosity_rows),
        _boundary_lines(table, finite, first),
    ]
    return "\n\n".join("\n".join(p) for p in paragraphs if p) + "\n"


# -- report.html ----------------------------------------------------------------------------------


def _table_rows(table: dict, cols: list[str]) -> tuple[list[str], list[list[str]]]:
    """Header (human names) and formatted rows of study-table columns."""
    from ..study import TABLE_COLUMNS

    header = [TABLE_COLUMNS.get(c, c) for c in cols]
    return header, [[_fmt(table[c][i], c) for c in cols] for i in range(len(table["sediment"]))]


def _report_comparisons(page, comparisons: list[dict]) -> None:
    reasons = _reasons(comparisons)
    flagged = sum(r["flagged"] for r in comparisons)
    page.section("Paper / poregas / difference")
    page.paragraph(f"{flagged} of {len(comparisons)} comparisons differ from the paper by more than 10 % (shaded).")
    rows = []
    for r in comparisons:
        note = f"[{reasons.index(r['likely_reason']) + 1}]" if r["flagged"] and r["likely_reason"] else ""
        rows.append([r["quantity"], r["sediment"], _fmt_paper(r["paper"]), _num(r["poregas"]), _fmt_diff(r), note,
                     r["source"]])
    page.table(["Quantity", "Sediment", "Paper", "poregas", "Difference", "Likely reason", "Where the paper says it"],
               rows, row_classes=["flag" if r["flagged"] else "ok" for r in comparisons])
    if reasons:
        page.paragraph("Likely reasons:\n" + "\n".join(f"- [{k + 1}] {r}." for k, r in enumerate(reasons)))


def _report_porosity(page, rows: list[dict]) -> None:
    from ..study import TABLE_COLUMNS

    if not rows:
        return
    cols = [c for c in rows[0] if c != "group"]
    page.section("Porosity effect")
    page.paragraph("The same grain-size distribution packed jammed and at a looser porosity (a looser pack is not "
                   "jammed: grains need not touch; contacts and rings are the network's near-contacts).")
    page.table(["Distribution"] + [TABLE_COLUMNS.get(c, c) for c in cols],
               [[r["group"]] + [_fmt(r[c], c) for c in cols] for r in rows])


def _report_parameters(page, res: StudyResult) -> None:
    """What made the study: its options, the drainage defaults and each sediment's distribution and size."""
    from ..drainage.quasistatic import C_IRREDUCIBLE

    page.section("Parameters")
    page.parameters({"set": "the paper's Table 1 (--full)" if res.full else "quick set", "--seed": res.seed,
                     "--sources": res.sources, "--dc": res.dc, "--realisations": res.realisations,
                     "c_irreducible (drain's default)": C_IRREDUCIBLE,
                     "finite sub-box of the first sediment": "central 70 % of the cell, inlet x-, outlet x+"},
                    caption="Options of this study")
    page.table(["Sediment", "Grains N", "Distribution", "Mean radius", "Std. dev.", "Target porosity",
                "Table 1 pack"],
               [[s.name, s.n, "truncated normal" if s.distribution == "normal" else s.distribution, s.mean_radius,
                 s.std, "jammed" if s.porosity is None else s.porosity,
                 "" if s.paper_pack is None else s.paper_pack] for s in res.sediments],
               caption="Sediments (each packed with its own seed from SeedSequence(seed).spawn)")


def _report_finite(page, res: StudyResult) -> None:
    keys = ("threshold_curvature", "wrap_curvature", "sw_irreducible_pores", "sw_irreducible_with_rings",
            "throats_open_at_threshold", "throats_invaded_at_threshold")
    first = res.table["sediment"][0]
    page.table(["network"] + [k.replace("_", " ") for k in keys],
               [[f"{first}: periodic"] + [_num(float(res.periodic_summary_first[k])) for k in keys],
                [f"{first}: finite sub-box"] + [_num(float(res.finite_summary[k])) for k in keys]],
               caption="Boundary effect: the same pack drained as a periodic and as a finite network")


def report_page(res: StudyResult, text: str, out: Path, figures: list[tuple[str, str]]) -> str:
    """``report.html`` of a study: one self-contained page (:class:`poregas.report.Report`).

    Sections: the parameters, each model that ran (packing: Table 1; pore network
    and drainage: Table 2 and Fig. 7-9; hydrate-growth regimes: Fig. 10; the
    finite network: the boundary effect), the summary, the paper's numbers beside
    poregas's, the porosity effect and the versions of the software. The
    figures, read from ``out``, are embedded as base64 PNG.
    """
    from ..report import Report

    table, fig = res.table, dict(figures)
    page = Report("poregas study")
    _report_parameters(page, res)
    page.section("Packing")
    page.table(*_table_rows(table, _columns(table, SEDIMENT_COLUMNS)), caption="Table 1: model sediments and their packs")
    page.section("Pore networks and drainage")
    page.table(*_table_rows(table, _columns(table, DRAINAGE_COLUMNS)),
               caption="Table 2: drainage of the periodic networks")
    for name in ("fig7_drainage_curves.png", "fig8_throat_cdf.png", "fig9_connected_interface.png"):
        page.figure(out / name, fig[name])
    page.section("Hydrate-growth regimes")
    page.figure(out / "fig10_regimes.png", fig["fig10_regimes.png"])
    if res.finite_curve:
        page.section("Finite network: the boundary effect")
        _report_finite(page, res)
        page.figure(out / "boundary_effect.png", fig["boundary_effect.png"])
    page.section("Summary")
    for p in text.strip().split("\n\n"):
        if not p.startswith("Paper / poregas"):
            page.paragraph(p)
    _report_comparisons(page, res.comparisons)
    _report_porosity(page, res.porosity_effect)
    page.versions()
    return page.html()


# -- run --------------------------------------------------------------------------------------------


def _write_figures(out: Path, res) -> list[tuple[str, str]]:
    """Draw the report's figures into ``out``; returns (file, caption) pairs."""
    from ..analysis import hydrate_regimes
    from ..plots import save_figure
    from ..plots import study as figs

    table = res.table
    last = table["sediment"][-1]
    lc = res.curves[last]
    regimes = hydrate_regimes(lc["curvature"], lc["interface_area_connected_fraction"],
                              table["threshold_curvature"][-1])
    figures = [
        ("fig7_drainage_curves.png", "Fig. 7 analogue: C against Sw; wider sorting drains at lower C. Grey bands: "
         "the paper's threshold ranges."),
        ("fig8_throat_cdf.png", "Fig. 8 analogue: throat-size CDF; large markers: the Eq. 1 throat at each "
         "threshold; stars: the paper's 50 % marks."),
        ("fig9_connected_interface.png", "Fig. 9 analogue: fraction of interface area on connected water."),
        ("fig10_regimes.png", f"Fig. 10 analogue ({last}): hydrate-growth limiting regimes along drainage."),
    ]
    if res.curve_spread:
        figures[0] = (figures[0][0], figures[0][1] + f" Coloured bands: mean ± std. dev. of Sw over {res.realisations} "
                      "realisations (lines: the first).")
    save_figure(figs.drainage_curves_figure(table, res.curves, res.curves_no_rings, res.curve_spread),
                out / figures[0][0])
    save_figure(figs.throat_cdf_figure(table, res.throat_radii), out / figures[1][0])
    save_figure(figs.connected_interface_figure(table, res.curves), out / figures[2][0])
    save_figure(figs.regimes_figure(res.curves[last], regimes, title=last), out / figures[3][0])
    if res.finite_curve:
        first = table["sediment"][0]
        figures.append(("boundary_effect.png", "Periodic against finite network of the same pack."))
        save_figure(figs.boundary_effect_figure(res.curves[first], res.finite_curve, first), out / figures[4][0])
    return figures


def config_from_args(args: argparse.Namespace) -> StudyConfig:
    """The :class:`~poregas.study.StudyConfig` of the parsed options (its refusals as UserError)."""
    from ..study import StudyConfig

    try:
        return StudyConfig.from_options(args)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def summary_text(res: StudyResult) -> str:
    """``summary.txt`` of a :class:`~poregas.study.StudyResult`, ending with the study's wall time."""
    text = _summary_text(res.table, res.comparisons, res.porosity_effect, res.finite_summary,
                         res.periodic_summary_first)
    return text + f"\nWall time {res.seconds:.1f} s.\n"


def write(res: StudyResult, out: str | Path) -> None:
    """Write the report folder of ``poregas study`` for a :class:`~poregas.study.StudyResult` into ``out``.

    ``table1.csv``, ``curves/drainage_<sediment>[_no_rings].csv`` (and
    ``drainage_finite_subbox.csv``; with several realisations
    ``drainage_<sediment>_spread.csv``: ``curvature, sw_mean, sw_std``), the figures (Fig. 7-10 analogues and the
    boundary effect), ``summary.txt`` (:func:`summary_text`), ``summary.json``
    (:meth:`StudyResult.summary`) and ``report.html``. The folder must exist.
    Cost: a few seconds, mostly the figures.
    """
    out = Path(out)
    table = res.table
    write_csv(out / "table1.csv", {k: np.asarray(v) for k, v in table.items()})
    curves_dir = out / "curves"
    for name, curve in res.curves.items():
        safe = name.replace("~", "").replace("/", "_")
        write_csv(curves_dir / f"drainage_{safe}.csv", curve)
        write_csv(curves_dir / f"drainage_{safe}_no_rings.csv", res.curves_no_rings[name])
        if name in res.curve_spread:
            write_csv(curves_dir / f"drainage_{safe}_spread.csv", res.curve_spread[name])
    if res.finite_curve:
        write_csv(curves_dir / "drainage_finite_subbox.csv", res.finite_curve)
    figures = _write_figures(out, res)
    text = summary_text(res)
    atomic_write(out / "summary.txt", text)
    write_json(out / "summary.json", res.summary())
    atomic_write(out / "report.html", report_page(res, text, out, figures))


def engine_from_args(args: argparse.Namespace, config: StudyConfig):
    """The Dask engine of the study (:class:`poregas.sweep.Engine`), or None to run it here, sediment by sediment.

    ``--full`` runs on an embedded local cluster of every core unless told
    otherwise; the quick set runs here unless ``--workers`` or ``--scheduler``
    is given.
    """
    from ..sweep.engine import Engine

    workers, scheduler = getattr(args, "workers", None), getattr(args, "scheduler", None)
    if not (config.full or workers or scheduler):
        return None
    try:
        return Engine(scheduler, workers)
    except (TypeError, ValueError) as exc:
        raise _common.UserError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    """Parse -> config -> :func:`~poregas.study.study_job` (on the engine, if any) -> :func:`write` -> print."""
    import contextlib

    from ..study import study_job

    config = config_from_args(args)
    engine = engine_from_args(args, config)
    out = _common.out_dir(args)
    try:
        with engine if engine is not None else contextlib.nullcontext():
            res = study_job(config, progress=not args.quiet, engine=engine)
    except ValueError as exc:  # a sediment these options cannot make (e.g. too few grains for its largest)
        raise _common.UserError(str(exc)) from None
    write(res, out)
    _common.say(args, summary_text(res) + f"Report: {out}/report.html")
    return 0
