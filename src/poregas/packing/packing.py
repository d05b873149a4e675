"""The ``Packing``: grain centres and radii in a box (periodic or finite)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .box import Box
from .stats import trask_sorting


@dataclass(frozen=True)
class Packing:
    """Spheres (3D) or disks (2D) in a box.

    Parameters
    ----------
    centers : ndarray, shape (n, d)
        Grain centres. In a periodic box they are wrapped into ``[0, L)``.
    radii : ndarray, shape (n,)
        Grain radii, all > 0.
    box : Box
        The cell. A finite pack has ``box.periodic`` all False; its box is the
        bounding box of the grains unless given.
    """

    centers: np.ndarray
    radii: np.ndarray
    box: Box

    def __post_init__(self) -> None:
        centers = np.ascontiguousarray(self.centers, dtype=float)
        radii = np.ascontiguousarray(self.radii, dtype=float).reshape(-1)
        if centers.ndim != 2 or centers.shape[1] != self.box.dim:
            raise ValueError(f"packing: centers must have shape (n, {self.box.dim}), got {centers.shape}")
        if radii.shape[0] != centers.shape[0]:
            raise ValueError(f"packing: {centers.shape[0]} centres but {radii.shape[0]} radii")
        if centers.shape[0] == 0:
            raise ValueError("packing: no grains")
        if not (np.all(np.isfinite(centers)) and np.all(np.isfinite(radii))):
            raise ValueError("packing: centres and radii must be finite")
        if np.any(radii <= 0):
            raise ValueError(f"packing: radii must be > 0 (grain {int(np.argmin(radii))} has r = {radii.min()})")
        if self.box.is_periodic and np.any(2 * radii.max() > self.box.lengths):
            raise ValueError("packing: a grain is larger than the periodic box")
        centers = self.box.wrap(centers)
        for name, value in (("centers", centers), ("radii", radii)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def finite(cls, centers: np.ndarray, radii: np.ndarray) -> Packing:
        """A non-periodic pack whose box is the bounding box of its grains."""
        centers = np.asarray(centers, dtype=float)
        radii = np.asarray(radii, dtype=float).reshape(-1)
        lo = (centers - radii[:, None]).min(axis=0)
        hi = (centers + radii[:, None]).max(axis=0)
        return cls(centers, radii, Box(hi - lo, periodic=False, origin=lo))

    # -- basic properties -------------------------------------------------
    @property
    def n(self) -> int:
        """Number of grains."""
        return int(self.radii.size)

    @property
    def dim(self) -> int:
        """2 (disks) or 3 (spheres)."""
        return self.box.dim

    @property
    def periodic(self) -> bool:
        """True for a fully periodic cell."""
        return self.box.is_periodic

    @property
    def mean_radius(self) -> float:
        """Number-mean grain radius ``R_avg`` (the length unit of dimensionless curvature)."""
        return float(self.radii.mean())

    @property
    def std_radius(self) -> float:
        """Standard deviation of the grain radius (population, ddof = 0)."""
        return float(self.radii.std())

    @property
    def trask_sorting(self) -> float:
        """Trask sorting coefficient ``S0 = sqrt(d75/d25)`` on a number basis."""
        return trask_sorting(self.radii)

    def grain_volumes(self) -> np.ndarray:
        """Volume of each sphere (area of each disk in 2D)."""
        if self.dim == 3:
            return 4.0 / 3.0 * np.pi * self.radii**3
        return np.pi * self.radii**2

    @property
    def porosity(self) -> float:
        """Porosity of a periodic cell: ``1 - sum(grain volumes) / box volume``.

        Overlaps are ignored (they are below 0.1 % of R in generated packs). For a
        finite pack the box is the grains' bounding box, so this value includes the
        loose boundary layer; use a sub-box of the interior for a bulk value.
        """
        return float(1.0 - self.grain_volumes().sum() / self.box.volume)

    # -- neighbours --------------------------------------------------------
    def _tree(self) -> cKDTree:
        if self.periodic:
            return cKDTree(self.centers - self.box.origin, boxsize=self.box.lengths)
        return cKDTree(self.centers)

    def pairs_within(self, gap: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Grain pairs whose surface separation is at most ``gap``.

        Returns
        -------
        pairs : ndarray of int, shape (m, 2)
        separation : ndarray, shape (m,)
            Surface separation ``|xi - xj| - ri - rj`` (negative = overlap),
            minimum image in a periodic box.
        """
        reach = 2.0 * self.radii.max() + max(gap, 0.0)
        pairs = self._tree().query_pairs(reach, output_type="ndarray")
        if pairs.size == 0:
            return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
        d = self.box.minimum_image(self.centers[pairs[:, 1]] - self.centers[pairs[:, 0]])
        sep = np.linalg.norm(d, axis=1) - self.radii[pairs[:, 0]] - self.radii[pairs[:, 1]]
        keep = sep <= gap
        return pairs[keep].astype(np.int64), sep[keep]

    @property
    def max_overlap(self) -> float:
        """Largest pairwise overlap as a fraction of the mean radius (0 if none)."""
        _, sep = self.pairs_within(0.0)
        return float(max(0.0, -sep.min()) / self.mean_radius) if sep.size else 0.0

    # -- derived packs -----------------------------------------------------
    def translated(self, shift: np.ndarray) -> Packing:
        """The same pack moved by ``shift`` (wrapped back into a periodic box)."""
        return Packing(self.centers + np.asarray(shift, float), self.radii, self.box)

    def sub_box(self, bounds: tuple[float, ...] | np.ndarray) -> Packing:
        """A finite pack of the grains whose centres fall inside ``bounds``.

        Parameters
        ----------
        bounds : sequence of 2*d floats
            ``(xmin, xmax, ymin, ymax[, zmin, zmax])``.

        Returns
        -------
        Packing
            Finite pack with box exactly ``bounds`` (not the grains' bounding box).
        """
        b = np.asarray(bounds, dtype=float).reshape(-1)
        if b.size != 2 * self.dim:
            raise ValueError(f"sub_box: need {2 * self.dim} numbers (min max per axis), got {b.size}")
        lo, hi = b[0::2], b[1::2]
        if np.any(hi <= lo):
            raise ValueError(f"sub_box: each max must exceed its min, got {b.tolist()}")
        inside = np.all((self.centers >= lo) & (self.centers <= hi), axis=1)
        if not inside.any():
            raise ValueError(f"sub_box: no grain centre inside {b.tolist()}")
        return Packing(self.centers[inside], self.radii[inside], Box(hi - lo, periodic=False, origin=lo))

    def stats(self) -> dict:
        """The columns of the paper's Table 1 plus N and the largest overlap."""
        return {
            "n": self.n,
            "dim": self.dim,
            "mean_radius": self.mean_radius,
            "std_radius": self.std_radius,
            "porosity": self.porosity,
            "trask_sorting": self.trask_sorting,
            "max_overlap": self.max_overlap,
        }
