"""The ``Packing``: grain centres and radii in a box (periodic or finite)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from .box import Box, format_bounds, format_option
from .overlaps import cell_list_candidates
from .stats import trask_sorting

#: Largest grain overlap accepted by ``read_packing`` and ``extract_network``, as a
#: fraction of the smaller radius of the pair. Generated packs have none (their
#: generator stops below 0.1 % of the mean radius); Finney's measured pack has
#: measurement overlaps up to 3.4 %; a lens of 5 % keeps pairwise overlap
#: corrections exact (no point lies in three grains) and refuses duplicated or
#: misplaced grains.
OVERLAP_TOLERANCE = 0.05


def _as_float_array(value, name: str) -> np.ndarray:
    """``value`` as a float array, or a one-line TypeError naming ``name``."""
    if value is None or isinstance(value, (str, bytes, dict)):
        raise TypeError(f"packing: {name} must be an array of numbers, got {type(value).__name__}")
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"packing: {name} must be an array of numbers, got {type(value).__name__}") from None


def _as_box(box) -> Box:
    """A :class:`Box`, or a periodic one from plain lengths; TypeError otherwise."""
    if isinstance(box, Box):
        return box
    if box is None or isinstance(box, (str, bytes, dict)):
        raise TypeError(
            f"packing: box must be a Box or 2-3 periodic box lengths, got {type(box).__name__} "
            "(use Packing.finite(centers, radii) for a finite pack)"
        )
    try:
        lengths = np.array(box, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"packing: box must be a Box or 2-3 periodic box lengths, got {box!r:.40}") from None
    return Box(lengths, periodic=True)


def lens_volume(r1: np.ndarray, r2: np.ndarray, d: np.ndarray, dim: int = 3) -> np.ndarray:
    """Volume (area in 2D) of the intersection of two spheres (disks) of radii ``r1, r2`` ``d`` apart.

    Zero for ``d >= r1 + r2``; the smaller grain for ``d <= |r1 - r2|``. Elementwise, O(n).
    """
    r1, r2, d = np.broadcast_arrays(*(np.asarray(v, float) for v in (r1, r2, d)))
    small, big = np.minimum(r1, r2), np.maximum(r1, r2)
    out = np.zeros(d.shape)
    inside = d <= big - small
    out[inside] = (4.0 / 3.0 * np.pi * small[inside] ** 3) if dim == 3 else np.pi * small[inside] ** 2
    lens = ~inside & (d < r1 + r2)
    a, b, x = r1[lens], r2[lens], d[lens]
    if dim == 3:
        out[lens] = np.pi * (a + b - x) ** 2 * (x**2 + 2 * x * (a + b) - 3 * (a - b) ** 2) / (12.0 * x)
    else:
        ca = np.clip((x**2 + a**2 - b**2) / (2 * x * a), -1.0, 1.0)
        cb = np.clip((x**2 + b**2 - a**2) / (2 * x * b), -1.0, 1.0)
        kite = np.sqrt(np.maximum((-x + a + b) * (x + a - b) * (x - a + b) * (x + a + b), 0.0))
        out[lens] = a**2 * np.arccos(ca) + b**2 * np.arccos(cb) - 0.5 * kite
    return out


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
        box = _as_box(self.box)
        centers = np.ascontiguousarray(_as_float_array(self.centers, "centers"))
        radii = np.ascontiguousarray(_as_float_array(self.radii, "radii"))
        if centers.ndim != 2 or centers.shape[1] != box.dim:
            raise ValueError(
                f"packing: centers must have shape (n, {box.dim}) for a {box.dim}D box, got {centers.shape}"
            )
        if radii.ndim != 1 and radii.size == centers.shape[0]:
            radii = radii.reshape(-1)  # a column, or one scalar radius for a single grain
        if radii.shape != (centers.shape[0],):
            raise ValueError(
                f"packing: radii must have shape ({centers.shape[0]},) (one per centre), got {radii.shape}"
            )
        if centers.shape[0] == 0:
            raise ValueError("packing: no grains")
        if not (np.all(np.isfinite(centers)) and np.all(np.isfinite(radii))):
            bad = int(np.nonzero(~(np.isfinite(centers).all(axis=1) & np.isfinite(radii)))[0][0])
            raise ValueError(f"packing: centres and radii must be finite (grain {bad} is not)")
        if np.any(radii <= 0):
            raise ValueError(f"packing: radii must be > 0 (grain {int(np.argmin(radii))} has r = {radii.min()})")
        if box.periodic.any():
            k = int(np.argmax(radii))
            axis = int(np.argmin(np.where(box.periodic, box.lengths, np.inf)))
            if 2 * radii[k] > box.lengths[axis]:
                raise ValueError(
                    f"packing: grain {k} of diameter {2 * radii[k]:.6g} is larger than the periodic "
                    f"box length L{'xyz'[axis]} {box.lengths[axis]:.6g}"
                )
        centers = box.wrap(centers)
        object.__setattr__(self, "box", box)
        for name, value in (("centers", centers), ("radii", radii)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        kind = "periodic" if self.periodic else "finite"
        lengths = " x ".join(f"{v:.6g}" for v in self.box.lengths)
        return (
            f"Packing({self.n} grains, {self.dim}D, {kind} box {lengths}, mean radius "
            f"{self.mean_radius:.6g}, radii {self.radii.min():.6g}-{self.radii.max():.6g})"
        )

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
        """Porosity of the cell: ``1 - solid_volume() / box volume``.

        Overlapping pairs are counted once (see :meth:`solid_volume`); generated
        packs have no overlap, so this is ``1 - sum(grain volumes) / box volume``
        exactly. For a finite pack the box is the grains' bounding box, so this
        value includes the loose boundary layer; use a sub-box of the interior
        for a bulk value.
        """
        return float(1.0 - self.solid_volume() / self.box.volume)

    def solid_volume(self) -> float:
        """Volume (area in 2D) of the union of the grains.

        The grain volumes minus the lens of each overlapping pair; exact while no
        point lies in three grains, which overlaps within :data:`OVERLAP_TOLERANCE`
        exclude (three equal spheres share a point only past 27 % of R; a small
        grain in the crevice of two large ones stays 4 times its radius from
        their lens). Cost: one KD-tree search (cached), O(N log N).
        """
        total = self.grain_volumes().sum()
        pairs, _ = self.overlapping_pairs()
        if pairs.size:
            total = total - self.pair_lens_volumes().sum()
        return float(total)

    def pair_lens_volumes(self) -> np.ndarray:
        """Lens volume of each pair of :meth:`overlapping_pairs` (areas in 2D)."""
        pairs, overlap = self.overlapping_pairs()
        ri, rj = self.radii[pairs[:, 0]], self.radii[pairs[:, 1]]
        return lens_volume(ri, rj, ri + rj - overlap, self.dim)

    # -- neighbours --------------------------------------------------------
    def _kd_frame(self, points: np.ndarray, cut: float) -> tuple[np.ndarray, np.ndarray | None]:
        """``points`` (rows of ``centers``) and the ``boxsize`` for a cKDTree that finds pairs up to ``cut`` apart.

        Periodic: relative to the origin, folded into ``[0, L)``, ``boxsize = L``.
        Finite: relative to the origin, no ``boxsize``. A mixed box (cKDTree has
        no per-axis periodicity): on each wall axis the points are moved to
        start at 0 and the axis given a period longer than their extent plus
        ``2 cut``, so no pair closer than ``cut`` wraps there. O(n d).
        """
        if self.periodic:
            L = self.box.lengths
            rel = points - self.box.origin
            return np.where(rel >= L, rel - L, np.maximum(rel, 0.0)), L
        if not self.box.periodic.any():
            return points - self.box.origin, None
        per = self.box.periodic
        rel = points - self.box.origin
        L = self.box.lengths
        lo, hi = rel.min(axis=0), rel.max(axis=0)
        folded = np.where(rel >= L, rel - L, np.maximum(rel, 0.0))
        pts = np.where(per, folded, rel - lo)
        size = np.where(per, L, (hi - lo) + 2.0 * cut + 1.0)
        return pts, size

    def _tree(self, cut: float) -> cKDTree:
        """KD-tree of the centres that finds every pair up to ``cut`` apart (minimum image on periodic axes)."""
        if self.periodic:
            return cKDTree(self.centers - self.box.origin, boxsize=self.box.lengths)
        if not self.box.periodic.any():
            return cKDTree(self.centers)
        pts, size = self._kd_frame(self.centers, cut)
        return cKDTree(pts, boxsize=size)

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
        pairs = self._tree(reach).query_pairs(reach, output_type="ndarray")
        if pairs.size == 0:
            return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
        d = self.box.minimum_image(self.centers[pairs[:, 1]] - self.centers[pairs[:, 0]])
        sep = np.linalg.norm(d, axis=1) - self.radii[pairs[:, 0]] - self.radii[pairs[:, 1]]
        keep = sep <= gap
        return pairs[keep].astype(np.int64), sep[keep]

    def overlapping_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Grain pairs that overlap (minimum image in a periodic box), each once.

        Returns
        -------
        pairs : ndarray of int, shape (m, 2)
            ``i < j``, sorted by ``(i, j)``.
        overlap : ndarray, shape (m,)
            ``ri + rj - |xi - xj|`` > 0.

        Notes
        -----
        The candidates come from the packer's cell list
        (:func:`poregas.packing._kernels.build_pairs`: cells of two mean radii,
        each pair found from its larger grain, so a wide size distribution
        costs O(sum r_i^d)) over the grains in cell order, at a skin of
        ``1e-12`` of the largest diameter; each candidate's overlap is then
        measured with :meth:`Box.minimum_image`, so the answer does not depend
        on how the candidates were found. A periodic box too small for the
        cell list (the two largest radii reaching half a periodic length)
        takes KD-trees per radius class instead. O(N) time and memory for a
        dense pack (10^6 grains of std/mean 0.5: 1.4 s CPU, against 8.9 s for
        the KD-trees; 7.5 s for the cell list over the grains in a saved
        file's order); computed once per pack and cached.
        """
        return self._overlaps

    @cached_property
    def _overlaps(self) -> tuple[np.ndarray, np.ndarray]:
        pairs = cell_list_candidates(self.centers, self.radii, self.box)
        if pairs is None:
            pairs = self._kd_candidates()
        if pairs.size == 0:
            return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
        d = self.box.minimum_image(self.centers[pairs[:, 1]] - self.centers[pairs[:, 0]])
        overlap = self.radii[pairs[:, 0]] + self.radii[pairs[:, 1]] - np.linalg.norm(d, axis=1)
        keep = overlap > 0
        pairs, overlap = pairs[keep], overlap[keep]
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        return pairs[order], overlap[order]

    def _kd_candidates(self) -> np.ndarray:
        """Pairs within reach of their radius classes' largest radii (factors of 2), ``i < j``, by KD-trees.
        O(N log N)."""
        r_max = float(self.radii.max())
        pts, boxsize = self._kd_frame(self.centers, 2.0 * r_max)
        level = np.minimum(np.floor(np.log2(r_max / self.radii)), 30).astype(np.int64)
        groups = [np.nonzero(level == k)[0] for k in np.unique(level)]
        trees = [cKDTree(pts[g], boxsize=boxsize) for g in groups]
        reach = [float(self.radii[g].max()) for g in groups]
        found = []
        for a in range(len(groups)):
            for b in range(a, len(groups)):
                cut = reach[a] + reach[b]
                if a == b:
                    p = trees[a].query_pairs(cut, output_type="ndarray")
                    found.append(np.column_stack([groups[a][p[:, 0]], groups[a][p[:, 1]]]) if p.size else None)
                else:
                    m = trees[a].sparse_distance_matrix(trees[b], cut, output_type="ndarray")
                    found.append(np.column_stack([groups[a][m["i"]], groups[b][m["j"]]]) if m.size else None)
        found = [f for f in found if f is not None]
        if not found:
            return np.zeros((0, 2), dtype=np.int64)
        return np.sort(np.concatenate(found).astype(np.int64), axis=1)

    def excess_overlaps(self, tolerance: float = OVERLAP_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
        """Pairs overlapping by more than ``tolerance`` times the smaller radius, worst first.

        Returns
        -------
        pairs : ndarray of int, shape (m, 2)
        fraction : ndarray, shape (m,)
            Overlap over the smaller radius of each pair (1 or more: a grain
            inside the other, e.g. a duplicated line).
        """
        pairs, overlap = self.overlapping_pairs()
        fraction = overlap / np.minimum(self.radii[pairs[:, 0]], self.radii[pairs[:, 1]])
        bad = np.nonzero(fraction > tolerance)[0]
        bad = bad[np.argsort(-fraction[bad], kind="stable")]
        return pairs[bad], fraction[bad]

    def check_overlaps(self, tolerance: float = OVERLAP_TOLERANCE, labels=None, where: str = "packing") -> None:
        """Refuse pairs overlapping by more than ``tolerance`` of the smaller radius.

        Parameters
        ----------
        tolerance : float
            Fraction of the smaller radius (default :data:`OVERLAP_TOLERANCE`).
        labels : sequence of str, optional
            How to name grain i in the message (default ``"grain i"``; files pass
            ``"line N"``).
        where : str
            Prefix of the message (``"extract_network"``, a file name, ...).

        Raises
        ------
        ValueError
            Naming the worst pair, its overlap and the number of such pairs.
        """
        pairs, fraction = self.excess_overlaps(tolerance)
        if not pairs.size:
            return
        i, j = (int(v) for v in pairs[0])
        name = (lambda k: f"grain {k}") if labels is None else (lambda k: str(labels[k]))
        d = float(np.linalg.norm(self.box.minimum_image(self.centers[j] - self.centers[i])))
        how = "have the same centre" if d == 0 else f"overlap by {fraction[0]:.1%} of the smaller radius"
        more = f" ({len(pairs)} pairs overlap that much)" if len(pairs) > 1 else ""
        raise ValueError(
            f"{where}: {name(i)} and {name(j)} {how} (centres {d:.6g} apart, radii {self.radii[i]:.6g} "
            f"and {self.radii[j]:.6g}); more than {tolerance:.0%} is refused{more}"
        )

    @property
    def max_overlap(self) -> float:
        """Largest pairwise overlap as a fraction of the mean radius (0 if none).

        From :meth:`overlapping_pairs` (the packer's cell list, cached): O(N) time and memory for a dense pack
        of any size distribution.
        """
        _, overlap = self.overlapping_pairs()
        return float(overlap.max() / self.mean_radius) if overlap.size else 0.0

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

    # -- sub-boxes ---------------------------------------------------------
    @cached_property
    def _hull(self) -> np.ndarray:
        """Facet equations ``n . x + b <= 0`` (unit ``n``) of the convex hull of the centres."""
        try:
            return ConvexHull(self.centers).equations
        except (QhullError, ValueError) as exc:
            raise ValueError(degenerate_message(exc, self.n)) from None

    @cached_property
    def _wall_hull(self) -> np.ndarray:
        """Facet equations of the hull of the centres projected on the wall axes (the hull itself when finite).

        Periodic copies fill the periodic axes, so the hull of a mixed box's
        grains and copies is this projection times the periodic axes. One wall
        axis: the interval of the centres, as two facets.
        """
        walls = ~self.box.periodic
        if walls.all():
            return self._hull
        x = self.centers[:, walls]
        if x.shape[1] == 1:
            return np.array([[1.0, -float(x.max())], [-1.0, float(x.min())]])
        try:
            return ConvexHull(x).equations
        except (QhullError, ValueError) as exc:
            raise ValueError(degenerate_message(exc, self.n)) from None

    def interior_box(self, margin: float | None = None) -> np.ndarray:
        """A sub-box well inside a finite pack, to suggest or use for bulk properties.

        The centres' bounding box shrunk by ``margin`` on every side, then scaled
        about its centre until it lies ``margin`` inside the convex hull of the
        centres (so a round pack gets the cube inscribed in it). O(N log N).

        Parameters
        ----------
        margin : float, optional
            Default two mean grain diameters (``4 * mean_radius``).

        Returns
        -------
        ndarray, shape (d, 2)

        Raises
        ------
        ValueError
            When the pack is too small or thin to hold such a box.
        """
        m = 4.0 * self.mean_radius if margin is None else float(margin)
        eq = self._hull
        lo, hi = self.centers.min(axis=0), self.centers.max(axis=0)
        c, half = 0.5 * (lo + hi), 0.5 * (hi - lo) - m
        depth = -(eq[:, :-1] @ c + eq[:, -1]) - m  # room between the centre and each shrunk facet
        reach = np.abs(eq[:, :-1]) @ np.maximum(half, 0.0)
        scale = min(1.0, float(np.min(np.where(reach > 0, depth / np.where(reach > 0, reach, 1.0), np.inf))))
        if np.any(half <= 0) or not np.all(depth > 0) or scale <= 0:
            raise ValueError(
                f"the pack of {self.n} grains is too small for a sub-box {m:.3g} (two mean diameters) inside its grains"
            )
        step = 10.0 ** np.floor(np.log10(0.01 * self.mean_radius))
        return np.column_stack([np.ceil((c - scale * half) / step) * step, np.floor((c + scale * half) / step) * step])

    def check_sub_box(self, bounds, name: str = "sub_box") -> np.ndarray | None:
        """Validate a sub-box of this pack; the one rule of networks, drainage and PQS.

        Periodic packs: :meth:`Box.check_sub_box` (the sub-box must intersect the
        cell; ``None`` means the whole, infinite-acting cell). Finite packs: a
        sub-box is required and must lie inside the convex hull of the grain
        centres. A box periodic on some axes only: a sub-box is required (a
        network is periodic on every axis or on none), must intersect the cell
        on the periodic axes and lie inside the hull of the centres projected
        on the wall axes (the copies fill the periodic ones). Beyond it the tessellation has only thin hull cells and the
        pack's loose outer layer: a whole-Finney network has pore porosity 0.35
        against 0.70 from the grains, 2.4 % negative pores and negative critical
        curvatures, none of which occur in sub-boxes inside the hull.

        Parameters
        ----------
        bounds : sequence of 2*d floats or None
        name : str
            The sub-box as the caller names it (``"sub_box"`` or ``"--sub-box"``).

        Returns
        -------
        ndarray (d, 2) or None
            ``None`` for a periodic pack without a sub-box.

        Raises
        ------
        ValueError
            One line naming ``name``, with a sub-box that would do (:meth:`interior_box`).
        """
        walls = ~self.box.periodic
        if bounds is None and not walls.any():
            return None
        if bounds is None and walls.all():
            raise ValueError(
                f"a finite pack (no periodic box) needs {name} inside it: the whole pack's network has thin "
                f"cells on its hull and a loose outer layer (negative pores and curvatures); "
                f"{self._suggest(name)}"
            )
        if bounds is None:
            raise ValueError(
                f"a pack periodic along {_axes(~walls)} only (walls along {_axes(walls)}) needs {name}: a network "
                f"is periodic on every axis or on none, and its wall faces need a sub-box inside the grains; "
                f"{self._suggest(name)}"
            )
        b = self.box.check_sub_box(bounds, name)
        if not walls.any():
            return b
        corners = np.stack(np.meshgrid(*b, indexing="ij"), axis=-1).reshape(-1, self.dim)
        eq = self._wall_hull
        excess = corners[:, walls] @ eq[:, :-1].T + eq[:, -1]
        if np.any(excess > 0):
            k = int(np.argmax(excess.max(axis=1)))
            where = ", ".join(f"{v:.6g}" for v in corners[k])
            hull = (
                "the convex hull of the grain centres"
                if walls.all()
                else (f"the grain centres' extent along the wall axes {_axes(walls)}")
            )
            raise ValueError(
                f"{name} {format_bounds(b, name)} reaches outside the pack: its corner ({where}) lies "
                f"{excess[k].max():.3g} outside {hull}, where cells are thin "
                f"hull slivers; {self._suggest(name)}"
            )
        return b

    def _suggest(self, name: str) -> str:
        """``e.g. <name> <interior box>``, written as the caller writes ``name``."""
        try:
            box = self.interior_box()
        except ValueError as exc:
            return f"no sub-box fits: {exc}"
        return f"e.g. {format_option(box, name)} (two mean diameters inside the hull of the centres)"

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

    def summary(self) -> dict:
        """The pack's scalars, a flat dict of JSON scalars: :meth:`stats`, ``periodic``, ``box_x``, ``box_y`` (, ``box_z``)."""
        lengths = {f"box_{a}": float(v) for a, v in zip("xyz", self.box.lengths)}
        return self.stats() | {"periodic": bool(self.periodic)} | lengths


def _axes(mask: np.ndarray) -> str:
    """Axis names of a boolean mask, ``"x, z"``."""
    return ", ".join("xyz"[k] for k in np.flatnonzero(mask))


def degenerate_message(exc: Exception, n: int | None = None) -> str:
    """One line for a Qhull failure: the centres are degenerate, plus the first line Qhull wrote."""
    first = next((line.strip() for line in str(exc).splitlines() if line.strip()), type(exc).__name__)
    count = "" if n is None else f"{n} "
    return f"the {count}grain centres are degenerate (all on a plane or a line, or too few); Qhull says: {first}"
