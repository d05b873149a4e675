"""``DrainageResult``: the drainage curve, its summary numbers and the per-pore drain state."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.files import atomic_write

#: keys of ``summary.json`` (DESIGN.md)
SUMMARY_KEYS = (
    "threshold_curvature",
    "wrap_curvature",
    "sw_irreducible",
    "sw_irreducible_pores",
    "sw_irreducible_with_rings",
    "c_irreducible",
    "throats_open_at_threshold",
    "throats_invaded_at_threshold",
    "periodic",
    "rings",
)


@dataclass
class DrainageResult:
    """Outcome of :func:`poregas.drainage.drain`.

    Attributes
    ----------
    curve : dict of str -> ndarray (S,)
        One row per curvature step: the columns of ``drainage.csv``
        (:data:`poregas.analysis.CURVE_COLUMNS`), extra diagnostics
        (``sw_rings``, ``interface_area_throats``, ``interface_area_rings``,
        ``menisci``, ``throats_open_fraction``) and ``regime`` (hydrate-growth
        limiting regime, :func:`poregas.analysis.hydrate_regimes`).
    threshold_curvature : float
        Curvature at which Sw falls most steeply (largest ``-dSw/dC`` between
        consecutive steps; the upper curvature of that step).
    wrap_curvature : float
        First curvature at which the gas wraps the periodic cell (a gas loop
        with non-zero net shift) or reaches an outlet pore; NaN if never.
    sw_irreducible : float
        Alias of ``sw_irreducible_with_rings`` (the name of the public contract).
    sw_irreducible_pores : float
        Water left in the pores that never drain (trapped or unreachable), as a
        fraction of the pore volume; no ring water.
    sw_irreducible_with_rings : float
        ``sw_irreducible_pores`` plus the pendular-ring water of every drained
        pore at curvature ``c_irreducible`` (whatever the schedule's last step).
    c_irreducible : float
        Curvature (units of 1 / R_avg) of ``sw_irreducible_with_rings``.
    throats_open_at_threshold : float
        Fraction of all throats with ``C_crit <= threshold_curvature``.
    throats_invaded_at_threshold : float
        Fraction of all throats holding gas at the threshold step.
    periodic, rings : bool
        Network kind and whether ring connectivity was on.
    sources : ndarray of int
        Pores holding gas at the start.
    drain_step : ndarray of int (Np,)
        First step at which each pore holds gas (-1 sources, S if never): pore
        ``p`` is drained at step ``s`` iff ``drain_step[p] <= s``.
    connected_until : ndarray of int (Np,)
        Pore ``p`` is wet and on an escaping cluster at step ``s`` iff
        ``s < connected_until[p]``.
    invasion_curvature : ndarray (Np,)
        Curvature at which each pore drains in a continuous ramp (the limit of
        infinitesimal steps): -inf sources, inf if it never drains (trapped or
        unreachable).
    trapped : ndarray of bool (Np,)
        Pores that became candidates but whose water could not escape.
    """

    curve: dict[str, np.ndarray]
    threshold_curvature: float
    wrap_curvature: float
    sw_irreducible: float
    throats_open_at_threshold: float
    throats_invaded_at_threshold: float
    periodic: bool
    rings: bool
    sources: np.ndarray
    drain_step: np.ndarray
    connected_until: np.ndarray
    invasion_curvature: np.ndarray
    trapped: np.ndarray
    sw_irreducible_pores: float = float("nan")
    sw_irreducible_with_rings: float = float("nan")
    c_irreducible: float = float("nan")
    info: dict = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        """Number of curvature steps (rows of the curve)."""
        return int(self.curve["curvature"].size)

    @property
    def pore_drain_curvature(self) -> np.ndarray:
        """Applied curvature of the step at which each pore drained (NaN if never, -inf sources)."""
        c = self.curve["curvature"]
        out = np.full(self.drain_step.size, np.nan)
        ok = (self.drain_step >= 0) & (self.drain_step < c.size)
        out[ok] = c[self.drain_step[ok]]
        out[self.drain_step < 0] = -np.inf
        return out

    def drained_at(self, step: int) -> np.ndarray:
        """Boolean mask of the pores holding gas at ``step`` (negative counts from the end)."""
        s = range(self.n_steps)[step]
        return self.drain_step <= s

    def summary(self) -> dict:
        """The ``summary.json`` keys (DESIGN.md) plus a few counts."""
        out = {k: getattr(self, k) for k in SUMMARY_KEYS}
        out.update({k: self.info[k] for k in sorted(self.info)})
        return out

    def to_dict(self) -> dict:
        """Plain dictionary of every field (arrays stay numpy arrays)."""
        d = {k: getattr(self, k) for k in SUMMARY_KEYS}
        d.update(curve=dict(self.curve), sources=self.sources, drain_step=self.drain_step,
                 connected_until=self.connected_until, invasion_curvature=self.invasion_curvature,
                 trapped=self.trapped, info=dict(self.info))
        return d

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result to one ``.npz`` file (atomically)."""
        import io

        arrays = {f"curve.{k}": np.asarray(v) for k, v in self.curve.items()}
        for k in ("sources", "drain_step", "connected_until", "invasion_curvature", "trapped"):
            arrays[k] = getattr(self, k)
        meta = {k: getattr(self, k) for k in SUMMARY_KEYS}
        meta["info"] = self.info
        arrays["meta"] = np.array(json.dumps(meta, default=float))
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        return atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | os.PathLike) -> DrainageResult:
        """Read a result written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            curve = {k[6:]: z[k] for k in z.files if k.startswith("curve.")}
            arrays = {k: z[k] for k in ("sources", "drain_step", "connected_until", "invasion_curvature", "trapped")}
        info = meta.pop("info", {})
        meta = {k: (np.nan if v is None else v) for k, v in meta.items()}
        return cls(curve=curve, info=info, **meta, **arrays)
