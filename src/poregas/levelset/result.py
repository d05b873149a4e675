"""``PQSResult``: the curvature-saturation curve of a PQS run and its level sets."""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from poregas.io.files import atomic_write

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
        ("drainage"/"imbibition"), ``iterations`` of Eq. 2 and ``converged``.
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

    @property
    def n_steps(self) -> int:
        """Number of rows of the curve."""
        return int(len(self.curve["step"]))

    def to_dict(self) -> dict:
        """JSON-ready summary: the curve as lists plus the scalars (no level-set arrays)."""
        return {
            "curve": {k: np.asarray(v).tolist() for k, v in self.curve.items()},
            "entry_curvature": float(self.entry_curvature),
            "dx": float(self.dx),
            "shape": list(self.phi.shape),
            "snapshot_steps": sorted(int(s) for s in self.snapshots),
        }

    def save(self, path: str | os.PathLike) -> Path:
        """Write everything to one ``.npz`` file (atomically)."""
        arrays = {"phi": self.phi, "meta": np.array(json.dumps({
            "entry_curvature": float(self.entry_curvature), "dx": float(self.dx),
            "columns": list(self.curve)}))}
        for k, v in self.curve.items():
            arrays[f"curve_{k}"] = np.asarray(v).astype(str) if np.asarray(v).dtype == object else np.asarray(v)
        for s, a in self.snapshots.items():
            arrays[f"snap_{int(s)}"] = a
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        return atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | os.PathLike) -> PQSResult:
        """Inverse of :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            curve = {}
            for k in meta["columns"]:
                v = z[f"curve_{k}"]
                curve[k] = v.astype(object) if v.dtype.kind == "U" else v
            snaps = {int(n[5:]): z[n] for n in z.files if n.startswith("snap_")}
            return cls(curve=curve, entry_curvature=meta["entry_curvature"], dx=meta["dx"],
                       phi=z["phi"], snapshots=snaps)
