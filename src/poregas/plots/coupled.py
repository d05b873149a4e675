"""Figures of the coupled PQS: C-Sw curves coupled against stationary, gas-and-grain snapshots, the animation."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Circle

from ..io.files import atomic_write
from .figure import new_figure

__all__ = ["couple_curves_figure", "grains_snapshot_figure", "write_animation"]


def couple_curves_figure(runs: dict, *, length_scale: float = 1.0, title: str | None = None):
    """C-Sw drainage curves of several runs (``label -> CoupledResult``) on one axes (Fig. 23 / 25)."""
    fig, ax = new_figure(size=(5.5, 4.0))
    for label, res in runs.items():
        cv = res.pqs.curve
        ax.plot(np.asarray(cv["sw"], float), np.asarray(cv["curvature"], float) * length_scale, "o-", ms=3,
                label=label)
    ax.set_xlabel("wetting saturation Sw")
    ax.set_ylabel("curvature C = κR")
    ax.set_xlim(0, 1)
    ax.legend()
    if title:
        ax.set_title(title)
    return fig


def _draw(ax, phi, psi, grid, centres, radii, title):
    x0, y0 = grid.origin[0], grid.origin[1]
    ext = [x0, x0 + grid.shape[0] * grid.dx, y0, y0 + grid.shape[1] * grid.dx]
    gas = ((phi < 0) & (psi < 0)).astype(float)
    ax.imshow(np.ma.masked_equal(gas.T, 0), origin="lower", extent=ext, cmap=ListedColormap(["red"]), vmin=0, vmax=1)
    for c, r in zip(centres, radii):
        ax.add_patch(Circle(c, r, fill=False, lw=0.8, color="k"))
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)


def grains_snapshot_figure(result, grid, steps: list[int], *, initial=None):
    """2-D panels of the gas (red) and the grains (black; the initial positions grey) at the given steps."""
    from ..levelset.solid import grain_levelset
    from ..packing.packing import Packing

    fig, axes = new_figure(ncols=len(steps), size=(4.2 * len(steps), 3.6))
    axes = np.atleast_1d(axes)
    cv = result.pqs.curve
    for ax, s in zip(axes, steps):
        x = result.positions[s]
        psi = grain_levelset(Packing(x, result.radii, result.box), grid)
        phi = np.asarray(result.pqs.snapshots[s], float).reshape(grid.shape)
        for c, r in zip(result.positions[0], result.radii):
            ax.add_patch(Circle(c, r, fill=False, lw=0.5, color="0.6"))
        _draw(ax, phi, psi, grid, x, result.radii, f"C = {cv['curvature'][s] * result.length_scale:.2f}, "
              f"Sw = {cv['sw'][s]:.2f}")
    return fig


def write_animation(result, grid, path: str | os.PathLike, *, fps: int = 4, dpi: int = 72) -> Path:
    """A GIF of the run (gas and grains at every snapshot step) with matplotlib's Pillow writer; written atomically.

    Cost: one grain level set and one drawing per frame (about 0.3-1 s a frame at 72 dpi on a loaded core).
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    from ..levelset.solid import grain_levelset
    from ..packing.packing import Packing

    steps = sorted(result.pqs.snapshots)
    fig, ax = new_figure(size=(5.0, 4.0))
    fig.set_layout_engine("none")  # a fixed layout: constrained layout per frame would double the cost
    cv = result.pqs.curve

    def frame(k):
        ax.clear()
        s = steps[k]
        x = result.positions[min(s, len(result.positions) - 1)]
        psi = grain_levelset(Packing(x, result.radii, result.box), grid)
        phi = np.asarray(result.pqs.snapshots[s], float).reshape(grid.shape)
        _draw(ax, phi, psi, grid, x, result.radii,
              f"step {s}: C = {cv['curvature'][s] * result.length_scale:.2f}, Sw = {cv['sw'][s]:.2f}")
        return []

    anim = FuncAnimation(fig, frame, frames=len(steps), blit=False)
    path = Path(path)
    with tempfile.TemporaryDirectory() as tmp:
        tmp_file = Path(tmp) / path.name
        anim.save(tmp_file, writer=PillowWriter(fps=fps), dpi=dpi)
        return atomic_write(path, tmp_file.read_bytes())
