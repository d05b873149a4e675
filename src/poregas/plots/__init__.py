"""Matplotlib figures for every result type (one module per result: packing, network, drainage, levelset).

Figures are built with the object-oriented API (``matplotlib.figure.Figure``), so
importing poregas never touches pyplot's global state or the display backend.
"""

from .figure import new_figure, save_figure

__all__ = ["new_figure", "save_figure"]
