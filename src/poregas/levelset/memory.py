"""Memory a PQS run needs, checked before anything grid-sized is allocated."""

from __future__ import annotations

import numpy as np

from ..machine import machine_memory

#: Peak bytes per grid cell of a PQS run (geometry, phi, psi and the trapping curvatures at 8 bytes
#: each, the band-rebuild scratch at about 17, masks and labels of the trapping pass, the measures'
#: temporaries and the checkpoint buffer). Measured: the peak RSS of a 3-D tube3d run with a
#: checkpoint grows by 87-95 bytes per cell from 64 000 to 884 000 cells.
PQS_BYTES_PER_CELL = 100


class GridTooLarge(ValueError):
    """A grid whose PQS run would need more memory than the machine has.

    Attributes
    ----------
    cells : float
        Number of grid cells.
    need, have : float
        Estimated bytes and the machine's physical memory in bytes.
    """

    def __init__(self, cells: float, need: float, have: float, option: str = "dx") -> None:
        self.cells, self.need, self.have = float(cells), float(need), float(have)
        super().__init__(self.message(option))

    def message(self, option: str) -> str:
        """One line with the estimate and the machine's memory, naming ``option`` as the remedy."""
        return (f"a grid of {self.cells:.3g} cells needs about {_gib(self.need)} for PQS "
                f"({PQS_BYTES_PER_CELL} bytes per cell), more than this machine's {_gib(self.have)}; "
                f"use a larger {option}")


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def pqs_memory_bytes(cells: float) -> float:
    """Estimated peak memory of a PQS run on ``cells`` grid cells, snapshots kept in memory excluded.

    ``PQS_BYTES_PER_CELL * cells``; each snapshot kept adds 4 bytes per cell
    (float32), and the band about 100 bytes per band cell.
    """
    return float(PQS_BYTES_PER_CELL) * float(cells)


def check_grid_memory(shape, *, option: str = "dx") -> None:
    """Refuse a grid of ``shape`` whose PQS run would not fit in the machine's memory.

    Cost: nothing is allocated.

    Raises
    ------
    GridTooLarge
        If :func:`pqs_memory_bytes` exceeds :func:`machine_memory`; the message names ``option``.
    """
    cells = float(np.prod([float(n) for n in shape]))  # float product: no int64 overflow
    have = machine_memory()
    need = pqs_memory_bytes(cells)
    if have is not None and need > have:
        raise GridTooLarge(cells, need, have, option)
