"""Figures of model sediments: grain-size distribution and a view of the pack."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle

from ..packing.packing import Packing
from ..packing.stats import quantile_diameter
from .figure import new_figure


def grain_size_figure(packing: Packing, title: str | None = None):
    """Histogram and cumulative number distribution of grain radii, with d25, d75 and S0 marked."""
    fig, (ax, cx) = new_figure(2)
    r = packing.radii / packing.mean_radius
    bins = max(10, min(60, int(np.sqrt(packing.n))))
    if np.ptp(r) < 1e-9:
        ax.bar([1.0], [packing.n], width=0.03, color="tab:blue")
        ax.set_xlim(0.5, 1.5)
        cx_lim = (0.5, 1.5)
    else:
        ax.hist(r, bins=bins, color="tab:blue", alpha=0.8)
    ax.set_xlabel("r / R_avg")
    ax.set_ylabel("number of grains")
    rs = np.sort(r)
    cx.plot(rs, np.arange(1, rs.size + 1) / rs.size, color="k")
    d25, d75 = (quantile_diameter(packing.radii, q) / (2 * packing.mean_radius) for q in (25, 75))
    for q, d in ((0.25, d25), (0.75, d75)):
        cx.axhline(q, color="0.7", lw=0.8)
        cx.axvline(d, color="tab:red", lw=0.8)
    if np.ptp(r) < 1e-9:
        cx.set_xlim(*cx_lim)
    cx.set_xlabel("r / R_avg")
    cx.set_ylabel("cumulative number fraction")
    cx.set_title(f"S0 = sqrt(d75/d25) = {packing.trask_sorting:.3f}", fontsize=9)
    fig.suptitle(
        title
        or f"N = {packing.n}, R_avg = {packing.mean_radius:.3g}, std = {packing.std_radius:.3g}, "
        f"porosity = {packing.porosity:.3f}",
        fontsize=9,
    )
    return fig


def packing_view_figure(packing: Packing):
    """The disks of a 2D pack, or a section of a 3D pack (grains cut by the mid-plane z = Lz/2).

    Axes are x and y in the packing's length unit (that of its radii); the title
    gives N, the porosity and S0 of the whole pack.
    """
    fig, ax = new_figure(1, size=(5, 5))
    if packing.dim == 2:
        c, r = packing.centers, packing.radii
    else:
        from ..packing.known import cross_section

        sec = cross_section(packing, axis=2)
        c, r = sec.centers, sec.radii
    lo, hi = packing.box.origin[:2], packing.box.upper[:2]
    box = packing.box if packing.dim == 2 else sec.box  # a section keeps the periodic flags of x and y
    if box.periodic.any():  # draw the periodic copies that reach into the cell (periodic axes only)
        c, index, _ = box.images(c, float(r.max()))
        r = r[index]
        near = np.all(((c + r[:, None] > lo) & (c - r[:, None] < hi)) | ~box.periodic, axis=1)
        c, r = c[near], r[near]
    ax.add_collection(PatchCollection([Circle(xy, rr) for xy, rr in zip(c, r)], facecolor="0.35", edgecolor="k", lw=0.3))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (length unit of the radii)")
    ax.set_ylabel("y (length unit of the radii)")
    view = "pack" if packing.dim == 2 else "section z = Lz/2"
    ax.set_title(
        f"{view}: N = {packing.n}, porosity = {packing.porosity:.4f}, S0 = {packing.trask_sorting:.3f}", fontsize=9
    )
    return fig
