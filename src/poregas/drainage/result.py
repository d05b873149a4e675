"""``DrainageResult``: the drainage curve, its summary numbers and the per-pore drain state."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.results import load_result, register_result, save_result
from ..io.table import Table

#: The per-pore arrays of a result, as stored.
PORE_ARRAYS = ("sources", "drain_step", "connected_until", "invasion_curvature", "trapped")

#: Pore states of :meth:`DrainageResult.pore_states`: gas, water on an escaping cluster, trapped water.
GAS, CONNECTED_WATER, TRAPPED_WATER = 0, 1, 2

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


@register_result(kind="drainage", version=1)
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
        limiting regime, :func:`poregas.analysis.hydrate_regimes`). Typed
        columns (float64, int64, bool or str; never objects); :attr:`table`
        is the same columns as a :class:`~poregas.io.table.Table`.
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

    def __post_init__(self) -> None:
        self.curve = Table(self.curve).to_dict()  # typed columns: one check of lengths and types

    @property
    def table(self) -> Table:
        """The curve as a :class:`~poregas.io.table.Table` (its arrays, not copies)."""
        return Table(self.curve)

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

    def pore_states(self, step: int) -> np.ndarray:
        """State of every pore at ``step`` (negative counts from the end): uint8 ``GAS`` (0), ``CONNECTED_WATER``
        (1, wet and on a cluster that escapes: wraps the cell or holds an outlet pore) or ``TRAPPED_WATER`` (2).

        From ``drain_step`` and ``connected_until`` alone, O(Np). The curve's row of the step agrees: the water
        pores hold ``(sw - sw_rings)`` of the pore volume, and ``menisci_connected`` counts the throats between a
        gas pore and a connected-water pore.
        """
        s = range(self.n_steps)[step]
        out = np.where(s < self.connected_until, CONNECTED_WATER, TRAPPED_WATER).astype(np.uint8)
        out[self.drain_step <= s] = GAS
        return out

    def summary(self) -> dict:
        """The ``summary.json`` keys (DESIGN.md) plus a few counts: a flat dict of JSON scalars."""
        out = {k: getattr(self, k) for k in SUMMARY_KEYS}
        out.update({k: self.info[k] for k in sorted(self.info)})
        return out

    def to_dict(self) -> dict:
        """Plain dictionary of every field (arrays stay numpy)."""
        d = {k: getattr(self, k) for k in SUMMARY_KEYS}
        d.update(curve=dict(self.curve), sources=self.sources, drain_step=self.drain_step,
                 connected_until=self.connected_until, invasion_curvature=self.invasion_curvature,
                 trapped=self.trapped, info=dict(self.info))
        return d

    def to_record(self) -> tuple[dict, dict]:
        """The result as a record (:func:`poregas.io.save_result`): summary scalars, ``info``, curve, per-pore arrays."""
        meta = {k: getattr(self, k) for k in SUMMARY_KEYS}
        meta["info"] = dict(self.info)
        arrays = {"curve": self.table, **{k: getattr(self, k) for k in PORE_ARRAYS}}
        return meta, arrays

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> DrainageResult:
        """Inverse of :meth:`to_record`."""
        meta = dict(meta)
        info = meta.pop("info", {})
        return cls(curve=arrays["curve"].to_dict(), info=info, **meta, **{k: arrays[k] for k in PORE_ARRAYS})

    @classmethod
    def from_legacy(cls, z) -> DrainageResult | None:
        """A result saved before result files (``meta`` JSON, ``curve.<column>`` arrays); None otherwise."""
        if "meta" not in z.files or "drain_step" not in z.files:
            return None
        meta = json.loads(str(z["meta"]))
        info = meta.pop("info", {})
        meta = {k: (np.nan if v is None else v) for k, v in meta.items()}
        curve = {k[6:]: z[k] for k in z.files if k.startswith("curve.")}
        return cls(curve=curve, info=info, **meta, **{k: z[k] for k in PORE_ARRAYS})

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result as a result file (:func:`poregas.io.save_result`, atomic)."""
        return save_result(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> DrainageResult:
        """Read a drainage result file (:func:`poregas.io.load_result`; files of earlier poregas too)."""
        return load_result(path, cls)
