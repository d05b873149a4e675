"""``PQSResult``: the curvature-saturation curve of a PQS run and its level sets."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.results import load_result, register_result, save_result
from ..io.table import Table

#: Columns of ``PQSResult.curve`` (and of ``pqs.csv``), in order; the first eight are the contract.
CURVE_COLUMNS = (
    "step",
    "curvature",
    "sw",
    "area_fluid_fluid",
    "area_fluid_solid",
    "components_w",
    "components_nw",
    "event",
    "cycle",
    "iterations",
    "converged",
)

#: Declared type of each column of :data:`CURVE_COLUMNS`.
CURVE_TYPES = {
    "step": "int64", "curvature": "float64", "sw": "float64", "area_fluid_fluid": "float64",
    "area_fluid_solid": "float64", "components_w": "int64", "components_nw": "int64", "event": "str",
    "cycle": "str", "iterations": "int64", "converged": "bool",
}

#: Event names counted by :meth:`PQSResult.summary` (``event`` joins them with "+").
EVENTS = ("haines", "melrose", "snap-off", "breakthrough", "unconverged")


@register_result(kind="pqs", version=1)
@dataclass
class PQSResult:
    """Outcome of a PQS drainage / imbibition run.

    Attributes
    ----------
    curve : dict of str -> ndarray
        One entry per curvature step, columns :data:`CURVE_COLUMNS`:
        ``step`` (0 = the Eq. 3 initial step), ``curvature`` kappa (1/length,
        ``1/r1 + 1/r2``; ``1/r`` in 2-D), ``sw`` (wetting saturation of the pore
        space, reservoir layers excluded), ``area_fluid_fluid``,
        ``area_fluid_solid`` (grain surface covered by the non-wetting phase),
        ``components_w``, ``components_nw`` (connected components of each
        phase, trapped ones included), ``event`` ("", "haines", "melrose",
        "snap-off", "breakthrough", "unconverged", joined by "+"), ``cycle``
        ("drainage"/"imbibition"), ``iterations`` of Eq. 2 and ``converged``;
        typed columns (:data:`CURVE_TYPES`; ``event`` and ``cycle`` are str
        arrays, never objects), also as a :class:`~poregas.io.table.Table`: :attr:`table`.
    entry_curvature : float
        First curvature at which the non-wetting phase reached the outlet
        (NaN if it never did).
    dx : float
        Cell size.
    phi : ndarray
        Final fluid level set (``phi < 0`` in the non-wetting phase).
    snapshots : dict of int -> ndarray
        ``phi`` (float32) after selected steps, keyed by step.
    """

    curve: dict[str, np.ndarray]
    entry_curvature: float
    dx: float
    phi: np.ndarray
    snapshots: dict[int, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.curve = self.table.to_dict()  # typed columns: one check of lengths and types

    @property
    def table(self) -> Table:
        """The curve as a :class:`~poregas.io.table.Table` of :data:`CURVE_TYPES` (its arrays, not copies)."""
        return Table(self.curve, {k: t for k, t in CURVE_TYPES.items() if k in self.curve})

    @property
    def n_steps(self) -> int:
        """Number of rows of the curve."""
        return int(len(self.curve["step"]))

    def summary(self) -> dict:
        """The run's scalars, a flat dict of JSON scalars (what a sweep collects per run).

        ``entry_curvature`` (NaN if never entered), ``dx``, ``dim``, ``n_cells``,
        ``n_steps``, the last row's ``curvature_final`` and ``sw_final``, ``sw_min``
        (NaN for an empty curve), ``n_<event>`` for each of :data:`EVENTS`
        (``n_snap_off`` for snap-off) and ``n_snapshots``.
        """
        ev = [str(e) for e in self.curve.get("event", [])]
        sw = np.asarray(self.curve.get("sw", []), float)
        k = np.asarray(self.curve.get("curvature", []), float)
        out = {
            "entry_curvature": float(self.entry_curvature), "dx": float(self.dx), "dim": int(self.phi.ndim),
            "n_cells": int(self.phi.size), "n_steps": self.n_steps,
            "curvature_final": float(k[-1]) if k.size else float("nan"),
            "sw_final": float(sw[-1]) if sw.size else float("nan"),
            "sw_min": float(sw.min()) if sw.size else float("nan"),
        }
        for name in EVENTS:
            out[f"n_{name.replace('-', '_')}"] = sum(name in e.split("+") for e in ev)
        out["n_snapshots"] = len(self.snapshots)
        return out

    def to_dict(self) -> dict:
        """JSON-ready summary: the curve as lists plus the scalars (no level-set arrays)."""
        return {
            "curve": {k: np.asarray(v).tolist() for k, v in self.curve.items()},
            "entry_curvature": float(self.entry_curvature),
            "dx": float(self.dx),
            "shape": list(self.phi.shape),
            "snapshot_steps": sorted(int(s) for s in self.snapshots),
        }

    def to_record(self) -> tuple[dict, dict]:
        """The result as a record (:func:`poregas.io.save_result`): scalars; phi, the curve and ``snap/<step>``."""
        meta = {"entry_curvature": float(self.entry_curvature), "dx": float(self.dx),
                "snapshot_steps": sorted(int(s) for s in self.snapshots)}
        arrays = {"phi": self.phi, "curve": self.table}
        arrays.update({f"snap/{int(s)}": a for s, a in self.snapshots.items()})
        return meta, arrays

    @classmethod
    def from_rows(cls, rows: list[dict], *, entry_curvature, dx: float, phi: np.ndarray, snapshots: dict,
                  snapshot_every: int = 0) -> PQSResult:
        """The result of a run's rows (one dict a step, keys :data:`CURVE_COLUMNS`) and final ``phi``; with
        ``snapshot_every`` the last step's ``phi`` (float32) joins ``snapshots`` (modified) if it is not there."""
        curve = {k: np.array([r[k] for r in rows], dtype=object if k in ("event", "cycle") else None)
                 for k in CURVE_COLUMNS}
        if not rows:
            curve = {k: np.zeros(0) for k in CURVE_COLUMNS}
        if snapshot_every and rows:
            snapshots.setdefault(rows[-1]["step"], phi.astype(np.float32))
        return cls(curve=curve, entry_curvature=entry_curvature, dx=dx, phi=phi.copy(), snapshots=dict(snapshots))

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> PQSResult:
        """Inverse of :meth:`to_record`."""
        snaps = {int(s): arrays[f"snap/{int(s)}"] for s in meta["snapshot_steps"]}
        return cls(curve=arrays["curve"].to_dict(), entry_curvature=meta["entry_curvature"], dx=meta["dx"],
                   phi=arrays["phi"], snapshots=snaps)

    @classmethod
    def from_legacy(cls, z) -> PQSResult | None:
        """A result saved before result files (``meta`` JSON, ``phi``, ``curve_<column>``, ``snap_<step>``)."""
        if "meta" not in z.files or "phi" not in z.files:
            return None
        meta = json.loads(str(z["meta"]))
        curve = {k: z[f"curve_{k}"] for k in meta["columns"]}
        snaps = {int(n[5:]): z[n] for n in z.files if n.startswith("snap_")}
        return cls(curve=curve, entry_curvature=meta["entry_curvature"], dx=meta["dx"], phi=z["phi"],
                   snapshots=snaps)

    def save(self, path: str | os.PathLike) -> Path:
        """Write everything as a result file (:func:`poregas.io.save_result`, atomic)."""
        return save_result(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> PQSResult:
        """Read a PQS result file (:func:`poregas.io.load_result`; files of earlier poregas too)."""
        return load_result(path, cls)
