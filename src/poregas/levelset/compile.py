"""Compiling the PQS numba kernels ahead of a run, so a progress bar can say so while it happens.

Other commands can do the same: check :func:`kernels_need_compiling` (numba's
disk-cache index files, nothing compiled), show "compiling (first run only)",
and call the kernels once on a tiny input.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _kernels
from .grid import Grid


def _kernel_dispatchers() -> list:
    """The numba kernels a PQS step calls."""
    return [_kernels.evolve, _kernels.build_band, _kernels.band_rebuild, _kernels.region_cells]


def kernels_need_compiling() -> bool:
    """Will the first PQS step compile numba kernels (none compiled in this process, none in the disk cache)?

    Reads numba's cache index files only; compiles nothing.
    """
    for d in _kernel_dispatchers():
        if d.signatures:
            continue
        try:
            index = Path(d._cache._cache_file._index_path)
        except AttributeError:  # another numba layout: assume a cold cache
            return True
        if not index.is_file():
            return True
    return False


def compile_kernels(dim: int = 2) -> None:
    """Compile (or load from numba's disk cache) every PQS kernel by one step on a tiny channel.

    Costs 60-110 s on a machine's first run (compiling), a few seconds once cached (loading).
    """
    shape = (10, 6) if dim == 2 else (10, 6, 3)
    grid = Grid(shape=shape, dx=0.25, origin=(0.0, -0.25) + (0.0,) * (dim - 2))
    y = grid.coords()[1]
    psi = np.maximum(-y, y - 1.0)
    from .pqs import PQSSimulation

    PQSSimulation(psi, grid, curvature_start=1.0, dkappa=0.5, max_steps=1, max_iter=60).prepare().step()
