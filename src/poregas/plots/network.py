"""Figures of pore networks: the throat-size distribution (the paper's Fig. 8) and pore sizes."""

from __future__ import annotations

import numpy as np

from ..network.geometry import critical_curvature
from ..network.network import PoreNetwork
from .figure import new_figure


def throat_size_figure(net: PoreNetwork, title: str | None = None):
    """Throat radii ``r / R_avg``: histogram (centred vs constrained throats) and cumulative fraction.

    The cumulative panel marks the median throat: the paper (Fig. 8) places the
    drainage threshold where about half of the throats could be invaded, the
    empirical threshold of equal-sphere packs (Bryant et al. 1996); the bond
    percolation threshold of a four-coordinated (diamond-like) lattice is lower,
    about 0.39.
    """
    fig, (ax, cx) = new_figure(2)
    r = net.throat_r_inscribed / net.r_avg
    if r.size == 0:
        ax.text(0.5, 0.5, "no throats", ha="center", transform=ax.transAxes)
        return fig
    bins = np.linspace(0.0, max(float(r.max()), 1e-3) * 1.02, max(10, min(80, int(np.sqrt(r.size)))))
    centred = net.throat_centered if net.throat_centered.size == r.size else np.ones(r.size, bool)
    ax.hist([r[centred], r[~centred]], bins=bins, stacked=True, color=["tab:blue", "tab:orange"],
            label=["tangent circle centred in face", "constrained (centred on an edge)"])
    ax.set_xlabel("throat radius r / R_avg")
    ax.set_ylabel("number of throats")
    ax.legend(fontsize=7)
    rs = np.sort(r)
    cx.plot(rs, np.arange(1, rs.size + 1) / rs.size, color="k")
    med = float(np.median(r))
    c_med = float(critical_curvature(med, 1.0))
    cx.axhline(0.5, color="0.7", lw=0.8)
    cx.axvline(med, color="tab:red", lw=0.8)
    cx.set_title(f"median r/R_avg = {med:.3f}  ->  C_crit (Eq. 1) = {c_med:.2f}", fontsize=9)
    cx.set_xlabel("throat radius r / R_avg")
    cx.set_ylabel("cumulative fraction of throats")
    kind = "periodic" if net.periodic else "finite"
    fig.suptitle(
        title or f"{kind} {net.tessellation} network: {net.n_pores} pores, {net.n_throats} throats, "
        f"porosity {net.porosity:.3f}",
        fontsize=9,
    )
    return fig


def pore_size_figure(net: PoreNetwork):
    """Histograms of pore inscribed radius and pore volume (negative volumes shown in red)."""
    fig, (ax, vx) = new_figure(2)
    ax.hist(net.pore_r_inscribed / net.r_avg, bins=60, color="tab:blue")
    ax.set_xlabel("pore inscribed radius / R_avg")
    ax.set_ylabel("number of pores")
    v = net.pore_volume / net.r_avg**3
    bins = np.linspace(min(float(v.min()), 0.0), float(v.max()), 60) if v.size else 10
    vx.hist(v[v >= 0], bins=bins, color="tab:blue")
    if np.any(v < 0):
        vx.hist(v[v < 0], bins=bins, color="tab:red", label=f"{net.n_negative_pores} negative")
        vx.legend(fontsize=7)
    vx.set_xlabel("pore volume / R_avg^3")
    return fig
