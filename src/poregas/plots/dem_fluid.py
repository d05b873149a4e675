"""Figures of the coupled DEM-fluid lab tests: uniaxial pressurization profiles against the 1D solution, the
isochoric wall stress against pore pressure (Fig. 16), drained consolidation against Terzaghi (Fig. 19)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .figure import new_figure

__all__ = ["consolidation_figure", "isochoric_figure", "uniaxial_figure"]


def uniaxial_figure(profiles: Mapping[str, np.ndarray], *, length: float, boundary_pressure: float,
                    diffusivity: float, solution=None, title: str | None = None):
    """Width-averaged pressure against distance from the pressurised face, one curve per recorded time.

    Parameters
    ----------
    profiles : mapping
        ``time, position, pressure`` columns (``uniaxial.csv``).
    length, boundary_pressure, diffusivity : float
        H, p_b and the predicted D, for the analytic curves.
    solution : callable, optional
        ``solution(z, t, H, D, p_b)``: drawn dashed at each time when given.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        Cost O(rows).
    """
    t = np.asarray(profiles["time"], dtype=float)
    z = np.asarray(profiles["position"], dtype=float)
    p = np.asarray(profiles["pressure"], dtype=float)
    fig, ax = new_figure(1)
    times = np.unique(t)
    colours = [f"C{i % 10}" for i in range(len(times))]
    zz = np.linspace(0.0, length, 200)
    for c, ti in zip(colours, times):
        sel = t == ti
        ax.plot(z[sel] / length, p[sel] / boundary_pressure, "o", ms=3, color=c)
        if solution is not None:
            ax.plot(zz / length, solution(zz, ti, length, diffusivity, boundary_pressure) / boundary_pressure, "--",
                    lw=0.8, color=c)
    ax.set_xlabel("distance from the pressurised face / H")
    ax.set_ylabel("pressure / boundary pressure")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(title or "uniaxial pressurization: network (dots), 1D diffusion (dashed)", fontsize=9)
    return fig


def isochoric_figure(table: Mapping[str, np.ndarray], *, slope_predicted: float | None = None,
                     title: str | None = None):
    """Wall (total) stress against pore pressure for each material (Fig. 16), broken bonds per stage annotated.

    ``table``: the columns of ``isochoric.csv``; ``slope_predicted`` draws the expected initial line
    through the first point. Cost O(rows).
    """
    fig, ax = new_figure(1)
    mat = np.asarray(table["material"]).astype(str)
    p = np.asarray(table["fluid_pressure"], dtype=float)
    w = np.asarray(table["wall_stress"], dtype=float)
    nb = np.asarray(table["broken_bonds"], dtype=int)
    for c, name in zip(("C0", "C1"), ("tension", "no-tension")):
        sel = mat == name
        if not sel.any():
            continue
        ax.plot(p[sel], w[sel], "o-", ms=4, color=c, label=name)
        for pi, wi, ni in zip(p[sel], w[sel], nb[sel]):
            if ni:
                ax.annotate(str(ni), (pi, wi), textcoords="offset points", xytext=(4, -10), fontsize=7, color=c)
    if slope_predicted is not None and len(p):
        first = mat == mat[0]
        x0, y0 = p[first][0], w[first][0]
        xx = np.array([x0, p.max()])
        ax.plot(xx, y0 + slope_predicted * (xx - x0), "k--", lw=0.8, label=f"predicted slope {slope_predicted:.3f}")
    ax.plot([0, p.max()], [0, p.max()], ":", color="0.5", lw=0.8, label="slope 1 from 0")
    ax.set_xlabel("pore pressure (Pa)")
    ax.set_ylabel("wall (total) stress (Pa)")
    ax.legend(fontsize=8)
    ax.set_title(title or "isochoric pressurization (numbers: bonds broken in the stage)", fontsize=9)
    return fig


def consolidation_figure(table: Mapping[str, np.ndarray], *, title: str | None = None):
    """Degree of consolidation against T_v beside Terzaghi's, and total and effective stress against strain.

    ``table``: the columns of ``consolidation.csv`` (with ``strain, time_factor``). Cost O(rows).
    """
    fig, (a1, a2) = new_figure(2)
    tv = np.asarray(table["time_factor"], dtype=float)
    keep = tv > 0
    a1.semilogx(tv[keep], np.asarray(table["degree_of_consolidation"])[keep], "o", ms=3, label="DEM + fluid")
    tt = np.geomspace(max(tv[keep].min(), 1e-4), tv.max(), 200)
    from ..dem.consolidation import terzaghi_degree

    a1.semilogx(tt, terzaghi_degree(tt), "k-", lw=0.8, label="Terzaghi")
    a1.set_xlabel("time factor T_v")
    a1.set_ylabel("degree of consolidation U")
    a1.set_ylim(1.1, -0.1)
    a1.legend(fontsize=8)
    strain = np.asarray(table["strain"], dtype=float)
    a2.plot(strain, np.asarray(table["total_stress"]), "-", label="total stress")
    a2.plot(strain, np.asarray(table["effective_stress"]), "-", label="effective stress")
    a2.plot(strain, np.asarray(table["mean_excess_pressure"]), "--", label="mean excess pressure")
    a2.set_xlabel("axial strain")
    a2.set_ylabel("stress (Pa)")
    a2.legend(fontsize=8)
    fig.suptitle(title or "drained consolidation", fontsize=9)
    return fig
