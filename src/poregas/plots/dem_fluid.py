"""Figures of the coupled DEM-fluid lab tests: uniaxial pressurization profiles against the 1D solution."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .figure import new_figure

__all__ = ["uniaxial_figure"]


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
