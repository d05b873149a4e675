"""When a PQS step is steady: two tests over windows of iterations.

:class:`VolumeTest` (the default): the non-wetting volume's change over a
window, plus the geometric series of what is still to come, below a tolerance
twice in a row. :class:`SteadyTest` (with ``creep_tol``): the interface no
longer moves anywhere.

The explicit scheme on a grid with a band rebuilt every ``reinit_every``
iterations does not always reach a fixed point: a meniscus pinned at the grid
may settle into a cycle in which a few cells change sign back and forth with
a period of one to a few windows, while a meniscus that still creeps towards
a Haines jump moves one way. So the test compares the interface with its
state one, two and three windows back and takes the smallest net motion: a
cycle of up to three windows shows none, creep shows its full rate.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ._kernels.speed import interface_motion
from .grid import as3d

#: windows back the interface is compared with (a pinned cycle of up to this many windows counts as steady)
LAGS = 3


@dataclass
class SteadyTest:
    """The net motion of the interface over the last windows, from the band cells' values at each window's start.

    Parameters
    ----------
    creep_tol : float
        Largest net displacement of the zero level set over a window, in cells.
    vol_tol : float
        Largest net change of the non-wetting volume over the same lag, in cells.
    """

    creep_tol: float
    vol_tol: float
    past: deque = field(default_factory=lambda: deque(maxlen=LAGS))
    passed: int = 0
    motion: float = float("nan")

    def start(self, phi: np.ndarray, band: np.ndarray, cells: float) -> None:
        """Record the state at the start of a window: the band cells, their values, the volume in cells."""
        self.past.append((band.copy(), phi.ravel()[band], cells))

    def steady(self, phi: np.ndarray, band: np.ndarray, cells: float, dx: float) -> bool:
        """At a window's end: steady when, for two windows in a row, the net motion since one of the last
        :data:`LAGS` window starts is below ``creep_tol`` cells with no cell of another sign and the volume
        within ``vol_tol`` cells. Records the window start that follows. Cost: one pass over the band per lag.
        """
        best = np.inf
        p3 = as3d(phi)
        for old_band, old_vals, old_cells in self.past:
            moved, flips = interface_motion(p3, old_band, old_vals)
            if flips == 0 and abs(cells - old_cells) <= self.vol_tol:
                best = min(best, moved / dx)
        self.motion = best
        self.passed = self.passed + 1 if best <= self.creep_tol else 0
        self.start(phi, band, cells)
        return self.passed >= 2

    def hold(self) -> None:
        """Not steady at this window (the trapped set changed): two more quiet windows are needed."""
        self.passed = 0


@dataclass
class VolumeTest:
    """Steady when, for two windows in a row, the non-wetting volume's change over the window plus the change
    still to come (the geometric series of the shrinking changes) is below ``vol_tol`` cells.

    It can stop while a grid-pinned meniscus still creeps towards a Haines jump (fracture2d's third jump found
    at 7.73 where :class:`SteadyTest` finds 7.20, 2/g = 6.67), but it ends steps where the interface wobbles
    irregularly, where :class:`SteadyTest` may run to ``max_iter`` (finney75 at dx 0.16, C = 3.4: 40,000
    iterations unconverged against 360). Cost: nothing beyond the volume.
    """

    vol_tol: float
    last: float = float("nan")
    last_dv: float = float("nan")
    settled: bool = False

    def start(self, phi: np.ndarray, band: np.ndarray, cells: float) -> None:
        """Record the volume at the start of the first window."""
        self.last = cells

    def steady(self, phi: np.ndarray, band: np.ndarray, cells: float, dx: float) -> bool:
        """At a window's end: steady when this window and the one before settled."""
        dv = cells - self.last
        ratio = dv / self.last_dv if self.last_dv != 0.0 else 0.0
        to_come = 0.0 if ratio <= 0.0 else (abs(dv) * ratio / (1.0 - ratio) if ratio < 1.0 else np.inf)
        settled = dv == 0.0 or abs(dv) + to_come < self.vol_tol
        steady = settled and self.settled
        self.settled, self.last_dv, self.last = settled, dv, cells
        return steady

    def hold(self) -> None:
        """Not steady at this window (the trapped set changed); the window's settling still counts."""
