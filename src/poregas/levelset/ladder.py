"""The curvature ladder of a PQS run: the schedule of applied curvatures the stepping driver follows."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

#: slack on the ends of the ladder, so that float sums of dkappa keep the end point
_TOL = 1e-12


class LadderPosition(Protocol):
    """What the ladder reads of a run to choose the next curvature."""

    state: object  # with .kappa, .phase, .breakthrough, .rows

    def nw_connected_inside(self) -> bool:
        """Is non-wetting phase connected to its source left inside the sample?"""


@dataclass(frozen=True)
class CurvatureLadder:
    """Drainage up from ``start`` in steps of ``dkappa`` (then imbibition down to ``kappa_min``).

    Parameters
    ----------
    start : float or None
        First curvature; None: drainage begins with the Eq. 3 step (whose steady
        curvature is the first rung), imbibition at ``kappa_max``.
    dkappa : float
        Curvature increment (> 0).
    kappa_max : float or None
        Drainage ends past this curvature; None: at breakthrough (open-ended).
    kappa_min : float
        Imbibition ends below this curvature, or when the connected non-wetting
        phase has left the sample.
    cycle : {"drainage", "imbibition", "both"}
    max_stride : int
        Most rungs one step may climb (1: every rung). See :meth:`stride`.
    jump_sw : float
        The Sw change of an event (:class:`~poregas.levelset.state.PQSParams`).

    Notes
    -----
    :meth:`next` gives ``(kappa, phase)`` for the next step, ``(None, "drainage")``
    for the Eq. 3 step, or None when the ladder is over; rungs are float sums
    ``kappa + m dkappa`` of the previous curvature (``m`` the stride, read from the
    rows), so a resumed run repeats them.

    Examples
    --------
    >>> CurvatureLadder(3.0, 0.5, 4.0, 2.0, "both").total()
    7
    >>> CurvatureLadder(3.0, 0.5, None, 0.0, "drainage").total() is None
    True
    """

    start: float | None
    dkappa: float
    kappa_max: float | None = None
    kappa_min: float = 0.0
    cycle: str = "drainage"
    max_stride: int = 1
    jump_sw: float = 0.02

    def __post_init__(self) -> None:
        if int(self.max_stride) != self.max_stride or self.max_stride < 1:
            raise ValueError(f"PQS: max_stride must be an integer >= 1, got {self.max_stride}")
        if not self.dkappa > 0:
            raise ValueError(f"PQS: dkappa must be > 0, got {self.dkappa}")
        if self.cycle not in ("drainage", "imbibition", "both"):
            raise ValueError(f"PQS: cycle must be 'drainage', 'imbibition' or 'both', got {self.cycle!r}")
        if self.cycle == "imbibition" and self.start is None and self.kappa_max is None:
            raise ValueError("PQS: cycle='imbibition' needs curvature_start (or kappa_max)")

    @property
    def first_phase(self) -> str:
        """The phase of the first step."""
        return "imbibition" if self.cycle == "imbibition" else "drainage"

    def next(self, run: LadderPosition, done: int) -> tuple[float | None, str] | None:
        """``(kappa, phase)`` of the step after the run's last one, or None when the ladder is over.

        Cost: one labelling of the non-wetting phase when the step would be an imbibition step.
        """
        st = run.state
        if st.kappa is None:
            if self.start is not None:
                return float(self.start), st.phase
            if st.phase == "imbibition":
                return float(self.kappa_max), st.phase
            return None, st.phase  # Eq. 3 first step
        if st.phase == "drainage":
            over = (self.kappa_max is not None and st.kappa + self.dkappa > self.kappa_max + _TOL) or (
                self.kappa_max is None and st.breakthrough)
            if not over:
                m = self.stride(st, "drainage")
                if self.kappa_max is not None:
                    m = max(1, min(m, math.floor((self.kappa_max + _TOL - st.kappa) / self.dkappa)))
                return st.kappa + m * self.dkappa, "drainage"
            if self.cycle != "both":
                return None
        if st.kappa - self.dkappa < self.kappa_min - _TOL or not run.nw_connected_inside():
            return None
        m = max(1, min(self.stride(st, "imbibition"), math.floor((st.kappa - self.kappa_min + _TOL) / self.dkappa)))
        return st.kappa - m * self.dkappa, "imbibition"

    def stride(self, state, phase: str) -> int:
        """Rungs the next ``phase`` step after ``state.rows`` climbs: 1 after an event or a phase change, twice the last step's
        stride (at most ``max_stride``) after a step that changed Sw by at most ``jump_sw / 2``, else the same.

        A step of more than one rung is kept only when it is quiet (:func:`quiet_step`); otherwise
        :class:`~poregas.levelset.PQSSimulation` redoes it as one rung, so every event lands on the rung the
        fixed ladder gives it.
        """
        if self.max_stride == 1:
            return 1
        rows = state.rows
        if len(rows) < 2 or rows[-1]["cycle"] != phase or rows[-2]["cycle"] != phase:
            return 1
        last, prev = rows[-1], rows[-2]
        if last["event"]:
            return 1
        m = max(1, round(abs(last["curvature"] - prev["curvature"]) / self.dkappa))
        if abs(last["sw"] - prev["sw"]) <= 0.5 * self.jump_sw:
            m *= 2
        return min(m, self.max_stride)

    def total(self, cap: int | None = None) -> int | None:
        """Number of rungs when the ladder is finite (at most ``cap``), else None (it ends at breakthrough).

        Imbibition may end earlier, when the non-wetting phase has left the sample.
        Cost: one addition per rung counted.
        """
        start = self.start
        if start is None and self.cycle == "imbibition":
            start = self.kappa_max
        if start is None or (self.cycle != "imbibition" and self.kappa_max is None):
            return None
        k, n = float(start), 1
        if self.cycle != "imbibition":
            while (cap is None or n < cap) and not k + self.dkappa > self.kappa_max + _TOL:
                k, n = k + self.dkappa, n + 1
        if self.cycle != "drainage":
            while (cap is None or n < cap) and not k - self.dkappa < self.kappa_min - _TOL:
                k, n = k - self.dkappa, n + 1
        return n if cap is None else min(n, cap)
