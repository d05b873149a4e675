"""Figures of a sorting study: the paper's Fig. 7 (C-Sw), Fig. 8 (throat CDF), Fig. 9 and Fig. 10 analogues."""

from __future__ import annotations

import numpy as np

from .figure import new_figure


def _label(table: dict, i: int) -> str:
    return f"{table['sediment'][i]} (S0 = {table['trask_sorting'][i]:.2f})"


def drainage_curves_figure(table: dict, curves: dict, curves_no_rings: dict | None = None):
    """Fig. 7: dimensionless curvature C against Sw for each sediment (dashed: rings off)."""
    fig, ax = new_figure(1, size=(5.5, 4.2))
    for i, name in enumerate(table["sediment"]):
        c = curves[name]
        line, = ax.plot(c["sw"], c["curvature"], label=_label(table, i))
        if curves_no_rings:
            d = curves_no_rings[name]
            ax.plot(d["sw"], d["curvature"], ls="--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("wetting-phase saturation Sw")
    ax.set_ylabel("dimensionless curvature C = kappa R_avg")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=7, title="solid: rings on; dashed: throats only" if curves_no_rings else None, title_fontsize=7)
    return fig


def throat_cdf_figure(table: dict, throat_radii: dict):
    """Fig. 8: cumulative distribution of throat radius / R_avg, the 50 % mark and the Eq. 1 threshold."""
    fig, ax = new_figure(1, size=(5.5, 4.2))
    for i, name in enumerate(table["sediment"]):
        r = np.sort(throat_radii[name])
        line, = ax.plot(r, np.arange(1, r.size + 1) / r.size, label=_label(table, i))
        c = table["threshold_curvature"][i]
        if np.isfinite(c):
            ax.axvline(2.0 / (c + 1.6), color=line.get_color(), ls=":", lw=0.9)
    ax.axhline(0.5, color="0.5", lw=0.8)
    ax.set_xlabel("throat radius r / R_avg")
    ax.set_ylabel("cumulative fraction of throats")
    ax.set_title("dotted: Eq. 1 throat radius at the drainage threshold", fontsize=8)
    ax.legend(fontsize=7)
    return fig


def connected_interface_figure(table: dict, curves: dict):
    """Fig. 9: fraction of gas/water interface area on connected (percolating) water against Sw."""
    fig, ax = new_figure(1, size=(5.5, 4.2))
    for i, name in enumerate(table["sediment"]):
        c = curves[name]
        ax.plot(c["sw"], c["interface_area_connected_fraction"], label=_label(table, i))
    ax.set_xlabel("wetting-phase saturation Sw")
    ax.set_ylabel("interface area on connected water / total")
    ax.set_xlim(1, 0)
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7)
    return fig


def regimes_figure(curve: dict, regimes: np.ndarray | None = None, title: str = ""):
    """Fig. 10: connected water fraction, total interface area and connected menisci against Sw."""
    fig, ax = new_figure(1, size=(6, 4.2))
    sw = np.asarray(curve["sw"], float)
    with np.errstate(invalid="ignore", divide="ignore"):
        conn = np.where(sw > 0, np.asarray(curve["sw_connected"]) / sw, 0.0)
    area = np.asarray(curve["interface_area"], float)
    men = np.asarray(curve["menisci_connected"], float)
    ax.plot(sw, conn, color="tab:red", label="connected water / all water")
    ax.plot(sw, area / max(area.max(), 1e-300), color="tab:blue", label="gas/water interface area (scaled)")
    ax.plot(sw, men / max(men.max(), 1e-300), color="k", ls="--", label="menisci on connected water (scaled)")
    if regimes is not None and len(regimes) == len(sw):
        colours = {"not_limited": ("#e8f4e8", "not limited by supply"),
                   "salinity_limited": ("#fff4d6", "salinity-diffusion limited"),
                   "water_limited": ("#f8e0e0", "water limited")}
        seen = set()
        for k in range(1, len(sw)):  # shade each step's Sw interval by the regime reached there
            col, label = colours.get(regimes[k], ("white", regimes[k]))
            ax.axvspan(sw[k], sw[k - 1], color=col, zorder=0, lw=0,
                       label=None if regimes[k] in seen else label)
            seen.add(regimes[k])
    ax.set_xlim(1, 0)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("wetting-phase saturation Sw")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(title, fontsize=9)
    return fig


def boundary_effect_figure(periodic_curve: dict, finite_curve: dict, name: str):
    """Periodic against finite network of the same pack: C against Sw."""
    fig, ax = new_figure(1, size=(5.5, 4.2))
    ax.plot(periodic_curve["sw"], periodic_curve["curvature"], label=f"{name}: periodic (infinite-acting)")
    ax.plot(finite_curve["sw"], finite_curve["curvature"], label=f"{name}: finite sub-box, inlet x-, outlet x+")
    ax.set_xlabel("wetting-phase saturation Sw")
    ax.set_ylabel("dimensionless curvature C")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=7)
    return fig
