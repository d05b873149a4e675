"""Figures of drainage results: C-Sw curves, throat-size CDF with the threshold, interface areas."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..network.geometry import eq1_throat_radius
from .figure import new_figure, save_figure


def _curves(results) -> dict:
    if isinstance(results, Mapping):
        return dict(results)
    return {"": results}


def plot_drainage_curve(results, path: str | os.PathLike | None = None):
    """Applied curvature against wetting saturation (paper Fig. 7).

    Parameters
    ----------
    results : DrainageResult or mapping label -> DrainageResult
    path : path-like, optional
        Save the figure there (PNG).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = new_figure()
    for label, res in _curves(results).items():
        c = res.curve
        line, = ax.plot(c["sw"], c["curvature"], label=label or "Sw")
        ax.plot(c["sw_connected"], c["curvature"], ls=":", color=line.get_color(),
                label=f"{label} connected" if label else "Sw connected")
        if np.isfinite(res.threshold_curvature):
            ax.axhline(res.threshold_curvature, color=line.get_color(), lw=0.6, ls="--",
                       label=f"{label + ': ' if label else ''}threshold C = {res.threshold_curvature:.2f}")
    ax.set_xlabel("wetting saturation $S_w$")
    ax.set_ylabel(r"dimensionless curvature $C = \kappa R_{avg}$")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_throat_cdf(networks, thresholds: Mapping[str, float] | float | None = None,
                    path: str | os.PathLike | None = None):
    """Cumulative distribution of throat radius / R_avg, threshold throat marked (paper Fig. 8).

    Parameters
    ----------
    networks : PoreNetwork or mapping label -> PoreNetwork
    thresholds : float or mapping label -> float, optional
        Threshold curvature(s); the matching throat radius (Eq. 1 inverted,
        ``r / R_avg = 2 / (C + 1.6)``) is marked on the curve.
    path : path-like, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    nets = _curves(networks)
    if thresholds is not None and not isinstance(thresholds, Mapping):
        thresholds = {k: float(thresholds) for k in nets}
    fig, ax = new_figure()
    for label, net in nets.items():
        r = np.sort(np.asarray(net.throat_r_inscribed) / net.r_avg)
        cdf = np.arange(1, r.size + 1) / r.size
        # fraction of throats LARGER than r: invaded first
        line, = ax.plot(r, 1 - cdf, label=label or "throats")
        if thresholds and label in thresholds and np.isfinite(thresholds[label]):
            rt = float(eq1_throat_radius(thresholds[label]))
            frac = float(np.mean(r >= rt))
            ax.plot([rt], [frac], "o", color=line.get_color())
            ax.annotate(f"C={thresholds[label]:.2f}\n{100 * frac:.0f}% open", (rt, frac), fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
    ax.axhline(0.5, color="0.6", lw=0.6, ls="--",
               label="50 %: the drainage threshold of equal spheres (Bryant et al. 1996)")
    ax.set_xlabel(r"throat radius $r_{throat}/R_{avg}$")
    ax.set_ylabel("fraction of throats with a larger radius")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_interfaces(results, path: str | os.PathLike | None = None):
    """Gas/water interface area, its connected fraction and connected menisci against Sw (Fig. 9-10).

    Parameters
    ----------
    results : DrainageResult or mapping label -> DrainageResult
    path : path-like, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(ncols=2)
    for i, (label, res) in enumerate(_curves(results).items()):
        c = res.curve
        a = np.asarray(c["interface_area"], float)
        line, = axes[0].plot(c["sw"], a / max(a.max(), 1e-300), label=f"{label} total area" if label else "total area")
        col = line.get_color()
        axes[0].plot(c["sw"], c["sw_connected"] / np.maximum(c["sw"], 1e-300), color=col, ls="-.",
                     label="connected water fraction" if i == 0 else None)
        m = np.asarray(c["menisci_connected"], float)
        axes[0].plot(c["sw"], m / max(m.max(), 1.0), color=col, ls="--", label="connected menisci" if i == 0 else None)
        axes[1].plot(c["sw"], c["interface_area_connected_fraction"], color=col, label=label or None)
    axes[0].set_xlabel("wetting saturation $S_w$")
    axes[0].set_ylabel("fraction (area and menisci / their maximum)")
    axes[0].invert_xaxis()
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("wetting saturation $S_w$")
    axes[1].set_ylabel("interface area on connected water / total")
    axes[1].invert_xaxis()
    axes[1].set_ylim(0, 1.02)
    if len(_curves(results)) > 1:
        axes[1].legend(fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_all(result, network, folder: str | os.PathLike) -> list[Path]:
    """The three standard figures of one drainage run into ``folder``; returns their paths."""
    folder = Path(folder)
    paths = [folder / "drainage_curve.png", folder / "throat_cdf.png", folder / "interfaces.png"]
    plot_drainage_curve(result, paths[0])
    plot_throat_cdf(network, result.threshold_curvature, paths[1])
    plot_interfaces(result, paths[2])
    return paths
