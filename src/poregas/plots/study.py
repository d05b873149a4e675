"""Figures of a sorting study: the paper's Fig. 7 (C-Sw), Fig. 8 (throat CDF), Fig. 9 and Fig. 10 analogues.

Every figure takes the study table (:attr:`poregas.study.StudyResult.table`)
and draws each sediment in its own colour, line style and marker
(:func:`sediment_styles`), so no curve hides under another. The paper's
published numbers (:data:`poregas.study.PAPER_CLAIMS`) are drawn beside
poregas's where a figure has room for them.
"""

from __future__ import annotations

import numpy as np

from ..network.geometry import eq1_throat_radius
from ..paper import paper_claim
from .figure import new_figure

_LINESTYLES = ("-", "--", "-.", (0, (6, 1.5, 1, 1.5, 1, 1.5)))  # no ":" (it marks rings off)
_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "h", "p", "d", "8")  # no "*": the paper's marks
_C_LABEL = r"dimensionless curvature $C = \kappa \bar R$"
_SW_LABEL = r"wetting-phase saturation $S_w$"


def sediment_styles(names) -> dict[str, dict]:
    """Matplotlib line keywords per sediment: a distinct colour, line style and marker for each.

    Colours cycle through ``tab10`` (``tab20`` beyond ten sediments); line styles
    and markers cycle independently, so two sediments never share all three.
    """
    names = list(names)
    cmap = "tab10" if len(names) <= 10 else "tab20"
    from matplotlib import colormaps

    colours = colormaps[cmap].colors
    return {
        name: {"color": colours[i % len(colours)], "ls": _LINESTYLES[i % len(_LINESTYLES)],
               "marker": _MARKERS[i % len(_MARKERS)], "ms": 4, "lw": 1.4}
        for i, name in enumerate(names)
    }


def _label(table: dict, i: int) -> str:
    name, s0 = table["sediment"][i], float(table["trask_sorting"][i])
    phi = float(table["porosity"][i])
    return f"{name}: $S_0$ = {s0:.2f}, φ = {phi:.3f}"


_MARKEVERY = 0.12  # markers evenly spaced along each curve's length on screen, wherever its steps fall


def _legend(fig, ax, **kw) -> None:
    """The sediments' legend outside the axes, right of them (room for Table 1's thirteen sediments)."""
    fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper", fontsize=7, **kw)


def drainage_curves_figure(table: dict, curves: dict, curves_no_rings: dict | None = None,
                           spread: dict | None = None):
    """Fig. 7: C against Sw per sediment (thin dotted: ring connectivity off); the paper's bands shaded;
    ``spread`` (:attr:`poregas.study.StudyResult.curve_spread`) adds each sediment's mean ± std. dev. band."""
    fig, ax = new_figure(1, size=(8.2, 4.8))
    styles = sediment_styles(table["sediment"])
    for claim, text in ((paper_claim("threshold_well_sorted"), "paper:\n$S_0$ < 1.1"),
                        (paper_claim("threshold_sorted"), "paper:\n$S_0$ > 1.2")):
        ax.axhspan(*claim.value, color="0.88", zorder=0, lw=0)
        ax.text(0.01, claim.value[1] - 0.06, text, fontsize=6.5, va="top", color="0.3")
    for i, name in enumerate(table["sediment"]):
        c, st = curves[name], styles[name]
        ax.plot(c["sw"], c["curvature"], label=_label(table, i), markevery=_MARKEVERY, **st)
        if spread and name in spread:
            b = spread[name]
            ax.fill_betweenx(b["curvature"], b["sw_mean"] - b["sw_std"], b["sw_mean"] + b["sw_std"],
                             color=st["color"], alpha=0.18, lw=0)
        if curves_no_rings:
            d = curves_no_rings[name]
            ax.plot(d["sw"], d["curvature"], ls=":", color=st["color"], lw=0.8)
    ax.set_xlabel(_SW_LABEL)
    ax.set_ylabel(_C_LABEL)
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    _legend(fig, ax, title="thin dotted: the same\nwith rings not\nconnecting water" if curves_no_rings else None,
            title_fontsize=7)
    ax.set_title("Drainage of periodic networks (Fig. 7 analogue)", fontsize=9)
    return fig


def throat_cdf_figure(table: dict, throat_radii: dict):
    """Fig. 8: cumulative fraction of throat radius / R_avg, each sediment's Eq. 1 throat at its threshold
    marked (a filled marker), and the paper's 50 % marks of its packs 4 and 57 (black stars)."""
    fig, ax = new_figure(1, size=(8.2, 4.8))
    styles = sediment_styles(table["sediment"])
    for i, name in enumerate(table["sediment"]):
        r, st = np.sort(throat_radii[name]), styles[name]
        cdf = np.arange(1, r.size + 1) / r.size
        ax.plot(r, cdf, label=_label(table, i), markevery=_MARKEVERY, mfc="none", **st)
        c = float(table["threshold_curvature"][i])
        if np.isfinite(c):
            rt = float(eq1_throat_radius(c))
            ax.plot([rt], [np.searchsorted(r, rt) / r.size], marker=st["marker"], color=st["color"], ms=8,
                    ls="none", mec="k", mew=0.6, zorder=5 - 0.01 * i)  # the first sediment's on top
    ax.axhline(0.5, color="0.5", lw=0.8)
    for key, text, where in (("pack4_median_throat", "paper, pack 4", (0.02, 0.66)),
                             ("pack57_median_throat", "paper, pack 57", (0.62, 0.36))):
        r50 = paper_claim(key).value
        ax.plot([r50], [0.5], marker="*", color="k", ms=11, ls="none", zorder=6)
        ax.annotate(f"{text}:\n50 % at {r50:.2f}", (r50, 0.5), xytext=where, textcoords="data", fontsize=7,
                    arrowprops={"arrowstyle": "-", "color": "0.3", "lw": 0.6})
    ax.set_xlabel(r"throat radius $r_{throat}/\bar R$")
    ax.set_ylabel("cumulative fraction of throats")
    ax.set_xlim(0, min(1.5, float(max(np.max(v) for v in throat_radii.values())) * 1.02))
    ax.set_ylim(0, 1.02)
    ax.set_title("Throat sizes (Fig. 8 analogue); large markers: the Eq. 1 throat "
                 r"$2/(C+1.6)$ at each threshold", fontsize=8)
    _legend(fig, ax)
    return fig


def connected_interface_figure(table: dict, curves: dict):
    """Fig. 9: fraction of gas/water interface area on connected (percolating) water against Sw."""
    fig, ax = new_figure(1, size=(8.2, 4.8))
    styles = sediment_styles(table["sediment"])
    for i, name in enumerate(table["sediment"]):
        c = curves[name]
        ax.plot(c["sw"], c["interface_area_connected_fraction"], label=_label(table, i),
                markevery=_MARKEVERY, **styles[name])
    ax.set_xlabel(_SW_LABEL)
    ax.set_ylabel("gas/water interface area on connected water / total")
    ax.set_xlim(1, 0)
    ax.set_ylim(0, 1.05)
    _legend(fig, ax)
    ax.set_title("Interfaces on percolating water (Fig. 9 analogue)", fontsize=9)
    return fig


def regimes_figure(curve: dict, regimes: np.ndarray | None = None, title: str = ""):
    """Fig. 10: connected water fraction, total interface area and connected menisci against Sw,
    the Sw intervals shaded by the hydrate-growth limiting regime."""
    fig, ax = new_figure(1, size=(6.4, 5.0))
    sw = np.asarray(curve["sw"], float)
    with np.errstate(invalid="ignore", divide="ignore"):
        conn = np.where(sw > 0, np.asarray(curve["sw_connected"]) / sw, 0.0)
    area = np.asarray(curve["interface_area"], float)
    men = np.asarray(curve["menisci_connected"], float)
    ax.plot(sw, conn, color="tab:red", label="connected water / all water")
    ax.plot(sw, area / max(area.max(), 1e-300), color="tab:blue", ls="--",
            label="gas/water interface area / its maximum")
    ax.plot(sw, men / max(men.max(), 1e-300), color="k", ls="-.", label="menisci on connected water / their maximum")
    if regimes is not None and len(regimes) == len(sw):
        colours = {"not_limited": ("#e8f4e8", "regime: not limited by supply"),
                   "salinity_limited": ("#fff4d6", "regime: salinity-diffusion limited"),
                   "water_limited": ("#f8e0e0", "regime: water limited")}
        seen = set()
        for k in range(1, len(sw)):  # shade each step's Sw interval by the regime reached there
            col, label = colours.get(regimes[k], ("white", regimes[k]))
            ax.axvspan(sw[k], sw[k - 1], color=col, zorder=0, lw=0,
                       label=None if regimes[k] in seen else label)
            seen.add(regimes[k])
    ax.set_xlim(1, 0)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel(_SW_LABEL)
    ax.set_ylabel("fraction (area and menisci scaled to their maximum)")
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="outside lower center", ncols=2)
    ax.set_title(f"Hydrate-growth limiting regimes along drainage (Fig. 10 analogue){': ' + title if title else ''}",
                 fontsize=9)
    return fig


def boundary_effect_figure(periodic_curve: dict, finite_curve: dict, name: str):
    """Periodic against finite network of the same pack: C against Sw."""
    fig, ax = new_figure(1, size=(6.4, 4.8))
    ax.plot(periodic_curve["sw"], periodic_curve["curvature"], color="tab:blue",
            label=f"{name}: periodic (infinite-acting) network")
    ax.plot(finite_curve["sw"], finite_curve["curvature"], color="tab:orange", ls="--",
            label=f"{name}: finite sub-box network, gas in at x-, water out at x+")
    ax.set_xlabel(_SW_LABEL)
    ax.set_ylabel(_C_LABEL)
    ax.set_xlim(0, 1)
    ax.legend(fontsize=7)
    ax.set_title("Boundary effect: the same pack as a periodic and a finite network", fontsize=9)
    return fig
