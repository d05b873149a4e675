"""Figure of the multistep inflow/outflow test (Fig. 17): pressure, net inflow and pore volume at a pore."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .figure import new_figure

__all__ = ["inflow_outflow_figure"]


def inflow_outflow_figure(table: Mapping[str, np.ndarray], *, title: str | None = None):
    """Three panels against time: boundary, mid-depth and deep pore pressures; the pores' net inflow; the
    relative change of the mid-depth pore's volume and of its layer's (``layer_pore_volume``, when present).

    Parameters
    ----------
    table : mapping
        Columns of ``inflow_outflow.csv``.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        Cost O(rows).
    """
    t = np.asarray(table["time"], dtype=float) * 1e3
    fig, ax = new_figure(3, size=(13.5, 3.8))
    ax[0].plot(t, table["boundary_pressure"], "k-", drawstyle="steps-pre", label="boundary")
    ax[0].plot(t, table["pore_pressure"], "C0-", label="interior pore")
    if "deep_pore_pressure" in table:
        ax[0].plot(t, table["deep_pore_pressure"], "C1--", label="deep pore")
    ax[0].set(xlabel="time (ms)", ylabel="pressure (Pa)")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, table["net_inflow"], "C0-", label="interior pore")
    if "deep_net_inflow" in table:
        ax[1].plot(t, table["deep_net_inflow"], "C1--", label="deep pore")
    ax[1].axhline(0.0, color="0.6", lw=0.8)
    ax[1].set(xlabel="time (ms)", ylabel="net inflow (kg/s)")
    ax[1].legend(fontsize=8)
    v = np.asarray(table["pore_volume"], dtype=float)
    ax[2].plot(t, v / v[0] - 1.0, "C0-", label="interior pore")
    if "layer_pore_volume" in table:
        lv = np.asarray(table["layer_pore_volume"], dtype=float)
        ax[2].plot(t, lv / lv[0] - 1.0, "C2--", label="its layer")
        ax[2].legend(fontsize=8)
    ax[2].set(xlabel="time (ms)", ylabel="pore volume change (relative to the start)")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig
