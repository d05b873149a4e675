"""A sweep's results together: the tidy table of every run's summary and the spread over realisations.

Realisations are runs that differ only in their seeds (grid keys named
``seed``: ``seed``, ``pack.seed``, ``drain.seed``); :func:`group_runs` groups
the finished runs by every other grid key. :func:`results_table` is one row a
finished run (its grid values and every scalar of its summaries, as
``<stage>/<key>``), :func:`spread_table` one row a group (``n_runs`` and the
mean and standard deviation of every numeric summary column). For ``drain``
sweeps, :func:`drainage_band_figure` draws each group's mean C-Sw curve with
a band of +- one standard deviation of Sw at each curvature, and
:func:`threshold_sorting_figure` the threshold curvature against Trask S0
with error bars of both (one standard deviation over the realisations).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io.table import Table, read_csv
from .config import SweepConfig

__all__ = ["drainage_band_figure", "group_runs", "realisation_keys", "results_table", "spread_table",
           "threshold_sorting_figure", "write_aggregate"]


def realisation_keys(keys) -> list[str]:
    """The grid keys that make realisations (an option named ``seed``, of any stage)."""
    return [k for k in keys if k.replace("-", "_").rsplit(".", 1)[-1] == "seed"]


def _finished(records) -> list[dict]:
    return [r for r in records if r is not None and r["status"] in ("done", "skipped")]


def _scalar(v):
    """A summary value as a table cell: scalars as they are, lists space-separated, tables dropped (None)."""
    if isinstance(v, dict):
        return None
    if isinstance(v, (list, tuple)):
        return " ".join(str(x) for x in v)
    return v


def _typed(name: str, values: list) -> np.ndarray:
    """One column with one type: bool, int64, float64 (None as NaN) or str (None as '')."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present) and len(present) == len(values):
        return np.array(values, dtype=bool)
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present) and len(present) == len(values):
        return np.array(values, dtype=np.int64)
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return np.array([math.nan if v is None else float(v) for v in values], dtype=np.float64)
    return np.array(["" if v is None else str(v) for v in values], dtype=str)


def results_table(config: SweepConfig, records) -> Table:
    """The tidy table: one row a finished (done or skipped) run, in grid order.

    Columns: ``run``, ``id``, ``seconds``, the grid keys, then every scalar of
    the runs' summaries as ``<stage>/<key>`` (lists space-separated; nested
    tables left out), each column of one type (a number missing in some run is
    NaN, a text '').
    """
    rows = _finished(records)
    cols: dict[str, list] = {"run": [], "id": [], "seconds": [], **{k: [] for k in config.keys}}
    summary_cols: dict[str, None] = {}
    for r in rows:
        for stage, summary in r["summaries"].items():
            for k, v in summary.items():
                if not isinstance(v, dict):
                    summary_cols.setdefault(f"{stage}/{k}", None)
    cols |= {c: [] for c in summary_cols}
    for r in rows:
        values = {"run": r["index"], "id": r["id"][:16], "seconds": r["seconds"], **r["params"]}
        for stage, summary in r["summaries"].items():
            values |= {f"{stage}/{k}": _scalar(v) for k, v in summary.items()}
        for c in cols:
            cols[c].append(_scalar(values.get(c)))
    return Table({c: _typed(c, v) for c, v in cols.items()})


def group_runs(config: SweepConfig, records) -> list[tuple[dict, list[dict]]]:
    """The finished runs grouped by every grid key but the seeds: ``(values, records)`` in grid order."""
    seeds = set(realisation_keys(config.keys))
    fixed = [k for k in config.keys if k not in seeds]
    groups: dict[str, tuple[dict, list]] = {}
    for r in _finished(records):
        values = {k: r["params"][k] for k in fixed}
        key = repr(sorted(values.items()))
        groups.setdefault(key, (values, []))[1].append(r)
    return list(groups.values())


def _labels(groups: list[tuple[dict, list]]) -> list[str]:
    """Each group's legend label: the grid values that differ between the groups (``all runs`` if none do)."""
    varying = [k for k in (groups[0][0] if groups else {}) if len({repr(v[k]) for v, _ in groups}) > 1]
    return [", ".join(f"{k} = {v[k]}" for k in varying) or "all runs" for v, _ in groups]


def spread_table(config: SweepConfig, records) -> Table:
    """One row a group of realisations: its grid values, ``n_runs``, and ``<column>/mean``, ``<column>/std``.

    Every numeric (float or int) summary column of :func:`results_table` gets
    the mean and the sample standard deviation (ddof 1; NaN for a single run)
    over the group's runs, NaN values left out.
    """
    table = results_table(config, records)
    groups = group_runs(config, records)
    numeric = [c for c in table.columns if "/" in c and table.types[c] in ("float64", "int64")]
    ids = list(table["id"]) if len(table) else []
    cols: dict[str, list] = {k: [] for k in config.keys if k not in realisation_keys(config.keys)}
    cols["n_runs"] = []
    for c in numeric:
        cols[f"{c}/mean"], cols[f"{c}/std"] = [], []
    for values, runs in groups:
        for k, v in values.items():
            cols[k].append(_scalar(v))
        cols["n_runs"].append(len(runs))
        rows = [ids.index(r["id"][:16]) for r in runs]
        for c in numeric:
            x = np.asarray(table[c], dtype=float)[rows]
            x = x[np.isfinite(x)]
            cols[f"{c}/mean"].append(float(np.mean(x)) if x.size else math.nan)
            cols[f"{c}/std"].append(float(np.std(x, ddof=1)) if x.size > 1 else math.nan)
    return Table({c: _typed(c, v) for c, v in cols.items()})


def band(curves: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and standard deviation of Sw over drainage curves, at the union of their curvatures.

    Each curve's Sw is interpolated linearly in C between its rows and held
    at its first (last) value below (above) its range; cost O(curves x points).

    Returns
    -------
    c, mean, std : ndarray
        The curvatures (sorted, unique), the mean Sw and its sample standard
        deviation (ddof 1; zeros for one curve).
    """
    c = np.unique(np.concatenate([np.asarray(k["curvature"], float) for k in curves]))
    sw = np.array([np.interp(c, np.asarray(k["curvature"], float), np.asarray(k["sw"], float)) for k in curves])
    std = np.std(sw, axis=0, ddof=1) if len(curves) > 1 else np.zeros(c.size)
    return c, sw.mean(axis=0), std


def drainage_band_figure(groups: list[tuple[dict, list[dict]]], out: Path):
    """C against Sw per group: the mean curve over its realisations and a band of +- one standard deviation.

    Reads each run's ``drainage.csv`` from ``out/runs/<id>/``.
    """
    from ..plots.figure import new_figure
    from ..plots.study import sediment_styles

    fig, ax = new_figure(1, size=(6.4, 5.2))
    labels = _labels(groups)
    styles = sediment_styles(labels)
    for (values, runs), label in zip(groups, labels):
        curves = [read_csv(out / "runs" / r["id"][:16] / "drainage.csv") for r in runs]
        c, mean, std = band(curves)
        st = styles[label]
        ax.fill_betweenx(c, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=st["color"], alpha=0.25,
                         lw=0)
        ax.plot(mean, c, color=st["color"], ls=st["ls"], lw=st["lw"], label=f"{label} ({len(runs)} runs)")
    ax.set_xlabel(r"wetting-phase saturation $S_w$")
    ax.set_ylabel(r"dimensionless curvature $C = \kappa \bar R$")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", fontsize=7, ncols=2)
    ax.set_title("Drainage: mean over realisations, band +- 1 std of Sw", fontsize=9)
    return fig


def threshold_sorting_figure(spread: Table):
    """Threshold curvature against Trask S0, one point a group, error bars +- one standard deviation of both."""
    from ..plots.figure import new_figure

    fig, ax = new_figure(1, size=(6.0, 4.6))
    x, y = np.asarray(spread["drain/trask_sorting/mean"]), np.asarray(spread["drain/threshold_curvature/mean"])
    xe = np.nan_to_num(np.asarray(spread["drain/trask_sorting/std"]))
    ye = np.nan_to_num(np.asarray(spread["drain/threshold_curvature/std"]))
    ax.errorbar(x, y, xerr=xe, yerr=ye, fmt="o", ms=5, capsize=3, color="tab:blue")
    ax.set_xlabel(r"Trask sorting $S_0$")
    ax.set_ylabel(r"threshold curvature $C = \kappa \bar R$")
    ax.set_title("Threshold curvature against sorting (+- 1 std over realisations)", fontsize=9)
    return fig


def write_aggregate(result, *, plots: bool = True) -> list[tuple[str, str]]:
    """Write ``results.csv`` (:func:`results_table`), ``spread.csv`` (:func:`spread_table`) and, for a drain
    sweep with finished runs, ``drainage_spread.png`` and ``threshold_vs_sorting.png`` into the sweep's folder.

    Returns the figures written as (file name, caption) pairs. Cost: one read of each run's
    ``drainage.csv`` for the band figure, about a second per figure.
    """
    from ..plots import save_figure

    out, config, records = Path(result.out), result.config, result.records
    results_table(config, records).write_csv(out / "results.csv", float_format="%.12g")
    spread = spread_table(config, records)
    spread.write_csv(out / "spread.csv", float_format="%.12g")
    figures: list[tuple[str, str]] = []
    if not plots or config.command != "drain" or not len(spread):
        return figures
    save_figure(drainage_band_figure(group_runs(config, records), out), out / "drainage_spread.png")
    figures.append(("drainage_spread.png", "C against Sw: mean over each group's realisations, band +- 1 std."))
    save_figure(threshold_sorting_figure(spread), out / "threshold_vs_sorting.png")
    figures.append(("threshold_vs_sorting.png", "Threshold C against Trask S0, error bars +- 1 std of both."))
    return figures
