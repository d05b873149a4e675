"""Figures of DEM lab tests: the triaxial (3D) / biaxial (2D) stress-strain and volumetric curves."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .figure import new_figure

__all__ = ["deviator_figure", "volumetric_figure"]


def _curve(curve: Mapping[str, np.ndarray], *names: str) -> list[np.ndarray]:
    missing = [n for n in names if n not in curve]
    if missing:
        raise ValueError(f"the triaxial curve has no column {', '.join(missing)} (columns: {', '.join(curve)})")
    cols = [np.asarray(curve[n], dtype=float) for n in names]
    if len({c.shape for c in cols}) != 1:
        raise ValueError("the triaxial curve's columns differ in length")
    return cols


def deviator_figure(curve: Mapping[str, np.ndarray], *, peak_friction_angle_deg: float | None = None,
                    residual_friction_angle_deg: float | None = None, title: str | None = None,
                    peak: Mapping | None = None):
    """Deviator stress ``q = s1 - s3`` (Pa, compression positive) against axial strain, with the peak marked.

    Parameters
    ----------
    curve : mapping of column name -> array
        At least ``axial_strain`` and ``deviator_stress`` (the columns of ``triaxial.csv``).
    peak_friction_angle_deg, residual_friction_angle_deg : float, optional
        Written in the title when given.
    title : str, optional
        Replaces the default title.
    peak : mapping, optional
        :func:`poregas.dem.triaxial.peak`'s keys (or a summary holding them): the top
        of the curve it fitted is shaded and the fitted peak's axial strain drawn.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; cost O(len(curve)).
    """
    ea, q = _curve(curve, "axial_strain", "deviator_stress")
    if peak is not None:
        lo, hi = peak["peak_top"]
        ax_peak = 100.0 * peak["axial_strain_at_peak"]
    fig, ax = new_figure(1)
    ax.plot(100.0 * ea, q, color="k", lw=1.2)
    if q.size:
        k = int(np.argmax(q))
        ax.plot([100.0 * ea[k]], [q[k]], "o", color="tab:red", ms=5, label=f"peak q = {q[k]:.4g} Pa")
        if peak is not None:
            ax.axvspan(100.0 * lo, 100.0 * hi, color="0.9", zorder=0,
                       label=f"top (q within {100 * peak['peak_window']:g} %)")
            ax.axvline(ax_peak, color="tab:red", lw=0.8, ls="--", label=f"fitted peak, axial strain {ax_peak:.2f} %")
        ax.legend(fontsize=8, loc="lower right")
    ax.set_xlabel("axial strain (%)")
    ax.set_ylabel("deviator stress s1 - s3 (Pa)")
    if title is None:
        parts = []
        if peak_friction_angle_deg is not None:
            parts.append(f"peak phi = {peak_friction_angle_deg:.1f} deg")
        if residual_friction_angle_deg is not None:
            parts.append(f"residual phi = {residual_friction_angle_deg:.1f} deg")
        title = "deviator stress" + (": " + ", ".join(parts) if parts else "")
    ax.set_title(title, fontsize=9)
    return fig


def volumetric_figure(curve: Mapping[str, np.ndarray], *, title: str | None = None, peak: Mapping | None = None):
    """Volumetric strain (compression positive, so dilation falls) against axial strain, both in percent.

    Parameters
    ----------
    curve : mapping of column name -> array
        At least ``axial_strain`` and ``volumetric_strain``.
    title : str, optional
        Replaces the default title.
    peak : mapping, optional
        :func:`poregas.dem.triaxial.peak`'s keys: the volumetric strain at the fitted peak is marked.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; cost O(len(curve)).
    """
    ea, ev = _curve(curve, "axial_strain", "volumetric_strain")
    fig, ax = new_figure(1)
    ax.plot(100.0 * ea, 100.0 * ev, color="tab:blue", lw=1.2)
    ax.axhline(0.0, color="0.7", lw=0.8)
    if peak is not None:
        e, v = 100.0 * peak["axial_strain_at_peak"], 100.0 * peak["volumetric_strain_at_peak"]
        ax.plot([e], [v], "o", color="tab:red", ms=5, label=f"at the peak: {v:.3g} %")
        ax.legend(fontsize=8, loc="lower left")
    ax.set_xlabel("axial strain (%)")
    ax.set_ylabel("volumetric strain (%, compression positive)")
    ax.set_title(title or "volumetric strain (below 0: dilation)", fontsize=9)
    return fig
