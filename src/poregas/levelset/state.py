"""The parameters of a PQS run and its state: what the stepping driver checkpoints and resumes."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class PQSParams:
    """Numerical and physical parameters of a run (all lengths in grid units of length).

    The curvature ladder (``curvature_start``, ``dkappa``, ``kappa_max``,
    ``kappa_min``, ``cycle``) is read by :class:`~poregas.levelset.ladder.CurvatureLadder`;
    the cap on the number of steps is an argument of ``run``, not a parameter.
    """

    cycle: str = "drainage"
    inlet: str | None = "x-"
    outlet: str | None = "x+"
    open_faces: bool = False
    curvature_start: float | None = None
    dkappa: float | None = None
    kappa_max: float | None = None
    kappa_min: float = 0.0
    b: float = 1.0
    a0: float | None = None
    bulk_modulus: float = 2.0
    volume_gain: float = 0.25
    band: float = 5.0
    inlet_depth: float = 3.0
    sw_tol: float = 1e-4
    creep_tol: float | None = None
    window: int = 60
    reinit_every: int = 30
    max_iter: int = 40000
    cfl: float = 1.2
    jump_sw: float = 0.02
    max_stride: int = 1
    stages: int = 1
    super_cfl: float | None = None
    freeze: float = 0.0


@dataclass
class PQSState:
    """Everything a resumed PQS run needs: saved after every step by :func:`poregas.driver.run`.

    Attributes
    ----------
    phi : ndarray
        Fluid level set (``phi < 0`` in the non-wetting phase), on the grid.
    trap_kappa : ndarray
        Per cell, the curvature at which its water was cut off from the outlet
        during drainage (inf where never).
    rows : list of dict
        The curve so far, one row per finished step (:data:`~poregas.levelset.result.CURVE_COLUMNS`).
    kappa : float or None
        Curvature of the last finished step (None before the first).
    phase : str
        "drainage" or "imbibition": the cycle of the last (or first) step.
    entry_curvature : float
        Breakthrough curvature (NaN before breakthrough).
    breakthrough : bool
        Has the non-wetting phase reached the breakthrough layer?
    """

    phi: np.ndarray
    trap_kappa: np.ndarray
    rows: list[dict] = field(default_factory=list)
    kappa: float | None = None
    phase: str = "drainage"
    entry_curvature: float = float("nan")
    breakthrough: bool = False

    def __post_init__(self) -> None:
        self.phi = np.ascontiguousarray(self.phi, dtype=float)
        self.entry_curvature = float("nan") if self.entry_curvature is None else float(self.entry_curvature)
