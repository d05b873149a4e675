"""Figure creation and atomic saving shared by the plotting modules."""

from __future__ import annotations

import io
import os
from pathlib import Path

from matplotlib.figure import Figure

from ..io.files import atomic_write


def new_figure(ncols: int = 1, nrows: int = 1, size: tuple[float, float] | None = None, **kw):
    """A figure and its axes without pyplot (no global state, no display needed).

    Returns
    -------
    fig : Figure
    axes : Axes or ndarray of Axes
    """
    size = size or (4.8 * ncols, 3.8 * nrows)
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=True, **kw)
    return fig, axes


def save_figure(fig: Figure, path: str | os.PathLike, dpi: int = 130) -> Path:
    """Save ``fig`` as PNG (or the format of the suffix) atomically."""
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lstrip(".") or "png", dpi=dpi)
    return atomic_write(path, buf.getvalue())
