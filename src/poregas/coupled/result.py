"""The result of a coupled PQS run: the PQS curve and interface, and the grain positions after every step."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.results import load_result, register_result, save_result
from ..levelset.result import PQSResult
from ..packing.box import Box
from ..packing.neighbours import NeighbourList

__all__ = ["CoupledResult", "throat_gaps"]


def throat_gaps(centers: np.ndarray, radii: np.ndarray, box: Box, pairs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Surface gaps ``|x_i - x_j| - r_i - r_j`` (minimum image) of the grain pairs ``(i, j)``."""
    i, j = pairs
    d = np.linalg.norm(box.minimum_image(centers[i] - centers[j]), axis=1)
    return d - radii[i] - radii[j]


def _covering_box(box: Box, x: np.ndarray, margin: float) -> Box:
    """``box`` with its wall axes widened to hold every centre of ``x`` (a sub-box pack has grains cut by its faces)."""
    lo = np.where(box.periodic, box.origin, np.minimum(box.origin, x.min(axis=0) - margin))
    hi = np.where(box.periodic, box.origin + box.lengths,
                  np.maximum(box.origin + box.lengths, x.max(axis=0) + margin))
    return Box(hi - lo, periodic=box.periodic, origin=lo)


@register_result(kind="coupled", version=1)
@dataclass
class CoupledResult:
    """A coupled (or stationary, ``c_move = 0``) PQS drainage run.

    Attributes
    ----------
    pqs : PQSResult
        Curve (the columns of ``pqs.csv``), entry curvature, final phi, phi snapshots.
    positions : ndarray, shape (n_steps + 1, n, d)
        ``positions[s]``: grain centres while step s relaxed; the last entry after the last move.
    moved : ndarray of bool, shape (n_steps, n)
        Grains moved after step s.
    wetted_fraction : ndarray, shape (n_steps, n)
        r of each grain at the converged interface of step s.
    radii : ndarray, shape (n,)
    box : Box
        The pack's box (minimum image on its periodic axes).
    c_move : float
        C of s = 4 r (1 - r) C f (a length).
    length_scale : float
        R for the dimensionless curvature C = kappa R (the mean grain radius).
    """

    pqs: PQSResult
    positions: np.ndarray
    moved: np.ndarray
    wetted_fraction: np.ndarray
    radii: np.ndarray
    box: Box
    c_move: float
    length_scale: float = 1.0

    @property
    def curve(self) -> dict:
        """The PQS curve plus ``grains_moved`` and ``max_displacement`` per step."""
        out = dict(self.pqs.curve)
        n = len(out["step"])
        steps = np.diff(self.positions, axis=0)[:n] if n else np.zeros((0,) + self.positions.shape[1:])
        out["grains_moved"] = self.moved[:n].sum(axis=1).astype(np.int64)
        out["max_displacement"] = np.linalg.norm(steps, axis=2).max(axis=1) if n else np.zeros(0)
        return out

    def throat_change(self, skin: float | None = None) -> dict:
        """Gap change of neighbouring grain pairs, initial to final positions.

        Pairs: closer than ``r_i + r_j + skin`` at the start (the one neighbour
        list; default skin half the mean radius). ``front`` pairs are those
        whose two grains both touched the gas at some step (the invaded region and
        its front), ``edge`` pairs those with one grain that did and one that never
        did (gas-pushed grains against the undrained pack behind the leading edge). Returns counts, mean gaps and the fraction of pairs narrowed
        (gap shrunk by more than 1e-9 R) and widened.
        """
        skin = 0.5 * self.length_scale if skin is None else skin
        x0, x1 = self.positions[0], self.positions[-1]
        pairs = NeighbourList(_covering_box(self.box, x0, float(self.radii.max()) + skin), skin).build(x0, self.radii)
        g0 = throat_gaps(x0, self.radii, self.box, pairs)
        g1 = throat_gaps(x1, self.radii, self.box, pairs)
        touched = (self.wetted_fraction > 0).any(axis=0) if self.wetted_fraction.size else np.zeros(len(self.radii), bool)
        front = touched[pairs[0]] & touched[pairs[1]]
        edge = touched[pairs[0]] != touched[pairs[1]]
        tol = 1e-9 * self.length_scale
        out = {}
        for name, sel in (("all", np.ones(g0.size, bool)), ("front", front), ("edge", edge)):
            k = int(sel.sum())
            out[f"pairs_{name}"] = k
            out[f"gap_initial_{name}"] = float(g0[sel].mean()) if k else None
            out[f"gap_final_{name}"] = float(g1[sel].mean()) if k else None
            out[f"narrowed_{name}"] = float(np.mean(g1[sel] < g0[sel] - tol)) if k else None
            out[f"widened_{name}"] = float(np.mean(g1[sel] > g0[sel] + tol)) if k else None
        return out

    def to_record(self) -> tuple[dict, dict]:
        """The result as a record of :func:`poregas.io.save_result`: the PQS record under ``pqs/``, the grain arrays."""
        pmeta, parrays = self.pqs.to_record()
        arrays = {f"pqs/{k}": v for k, v in parrays.items()}
        arrays.update(positions=self.positions, moved=self.moved, wetted_fraction=self.wetted_fraction,
                      radii=self.radii)
        meta = {"pqs": pmeta, "box": self.box.to_dict(), "c_move": float(self.c_move),
                "length_scale": float(self.length_scale)}
        return meta, arrays

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> CoupledResult:
        """Inverse of :meth:`to_record`."""
        pqs = PQSResult.from_record(meta["pqs"], {k[4:]: v for k, v in arrays.items() if k.startswith("pqs/")})
        return cls(pqs=pqs, positions=arrays["positions"], moved=arrays["moved"],
                   wetted_fraction=arrays["wetted_fraction"], radii=arrays["radii"], box=Box.from_dict(meta["box"]),
                   c_move=meta["c_move"], length_scale=meta["length_scale"])

    def save(self, path) -> Path:
        """Write the result to one file (:func:`poregas.io.save_result`)."""
        return save_result(self, path)

    @classmethod
    def load(cls, path) -> CoupledResult:
        """Read a file written by :meth:`save` (:func:`poregas.io.load_result`)."""
        return load_result(path, cls)

    def summary(self) -> dict:
        """Flat scalars: entry curvature (kappa and C = kappa R), Sw irreducible, grains moved, displacements, gaps."""
        curve = self.pqs.curve
        n = len(curve["step"])
        drain = np.asarray(curve["cycle"]) == "drainage" if n else np.zeros(0, bool)
        disp = np.linalg.norm(self.positions[-1] - self.positions[0], axis=1)
        entry = float(self.pqs.entry_curvature)
        out = {
            "entry_curvature": entry, "entry_c": entry * self.length_scale,
            "sw_irreducible": float(np.asarray(curve["sw"])[drain][-1]) if drain.any() else None,
            "curvature_final": float(curve["curvature"][-1]) if n else None,
            "grains_moved": int(self.moved.any(axis=0).sum()) if self.moved.size else 0,
            "mean_displacement": float(disp.mean()), "max_displacement": float(disp.max()),
            "c_move": float(self.c_move), "n_grains": int(self.radii.size), "n_steps": int(n),
            "length_scale": float(self.length_scale),
        }
        out |= self.throat_change()
        return out
