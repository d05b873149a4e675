"""The simulation cell shared by every model: lengths, origin and periodic flags.

One ``Box`` type is used by packings, networks, level sets and DEM so that
minimum-image and wrapping logic lives in exactly one place.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np


class KernelBox(NamedTuple):
    """A :class:`Box` in the form numba kernels take (see :meth:`Box.kernel_form`)."""

    lengths: np.ndarray  #: float64[d], edge lengths
    periodic: np.ndarray  #: bool[d], True on periodic axes, False on wall axes
    origin: np.ndarray  #: float64[d], lower corner


#: The faces of a box: name -> (axis, side), side 0 the lower face and 1 the upper one.
FACES: dict[str, tuple[int, int]] = {"x-": (0, 0), "x+": (0, 1), "y-": (1, 0), "y+": (1, 1), "z-": (2, 0), "z+": (2, 1)}


def face_names(dim: int) -> tuple[str, ...]:
    """Faces of a d-dimensional box: ``x-, x+, y-, y+`` (and ``z-, z+`` in 3D)."""
    if dim not in (2, 3):
        raise ValueError(f"box: faces exist for 2 or 3 dimensions, got {dim}")
    return tuple(FACES)[: 2 * dim]


@dataclass(frozen=True, eq=False)
class Box:
    """An axis-aligned cell ``[origin, origin + lengths)``.

    Parameters
    ----------
    lengths : array_like, shape (d,)
        Edge lengths, d = 2 or 3, all positive.
    periodic : bool or array_like of bool, shape (d,)
        Periodic flag per axis (a scalar applies to all axes).
    origin : array_like, shape (d,), optional
        Lower corner; zero by default (periodic packings always use zero).
    """

    lengths: np.ndarray
    periodic: np.ndarray = field(default=True)  # type: ignore[assignment]
    origin: np.ndarray | None = None

    def __post_init__(self) -> None:
        lengths = np.asarray(self.lengths, dtype=float).reshape(-1)
        if lengths.size not in (2, 3):
            raise ValueError(f"box: need 2 or 3 lengths, got {lengths.size}")
        if not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
            raise ValueError(f"box: lengths must be finite and > 0, got {lengths.tolist()}")
        periodic = np.broadcast_to(np.asarray(self.periodic, dtype=bool), lengths.shape).copy()
        origin = np.zeros_like(lengths) if self.origin is None else np.asarray(self.origin, float).reshape(-1)
        if origin.shape != lengths.shape:
            raise ValueError("box: origin and lengths must have the same size")
        for name, value in (("lengths", lengths), ("periodic", periodic), ("origin", origin)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __eq__(self, other: object) -> bool:
        """Same lengths, periodic flags and origin (exact comparison)."""
        if not isinstance(other, Box):
            return NotImplemented
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in ("lengths", "periodic", "origin"))

    def __hash__(self) -> int:
        return hash((tuple(self.lengths.tolist()), tuple(self.periodic.tolist()), tuple(self.origin.tolist())))

    @property
    def dim(self) -> int:
        """Number of spatial dimensions (2 or 3)."""
        return int(self.lengths.size)

    @property
    def volume(self) -> float:
        """Volume (area in 2D) of the cell."""
        return float(np.prod(self.lengths))

    @property
    def face_names(self) -> tuple[str, ...]:
        """This box's faces, ``x-, x+, y-, y+`` (and ``z-, z+`` in 3D); see :data:`FACES`."""
        return face_names(self.dim)

    @property
    def is_periodic(self) -> bool:
        """True when every axis is periodic (a torus)."""
        return bool(np.all(self.periodic))

    @property
    def upper(self) -> np.ndarray:
        """Upper corner ``origin + lengths``."""
        return self.origin + self.lengths

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Wrap points into the cell along periodic axes.

        Parameters
        ----------
        x : ndarray, shape (..., d)

        Returns
        -------
        ndarray, shape (..., d)
            Coordinates in ``[origin, origin + L)`` along periodic axes, unchanged elsewhere.
        """
        x = np.asarray(x, dtype=float)
        rel = x - self.origin
        wrapped = rel - np.floor(rel / self.lengths) * self.lengths
        # floor can round a tiny negative to exactly L; fold it back to 0
        wrapped = np.where(wrapped >= self.lengths, wrapped - self.lengths, wrapped)
        return np.where(self.periodic, wrapped + self.origin, x)

    def image_shift(self, x: np.ndarray) -> np.ndarray:
        """Integer image index of points: ``x = wrap(x) + shift * L`` on periodic axes."""
        rel = np.asarray(x, dtype=float) - self.origin
        return np.where(self.periodic, np.floor(rel / self.lengths), 0).astype(np.int64)

    def minimum_image(self, d: np.ndarray) -> np.ndarray:
        """Shortest periodic image of separation vectors ``d`` (shape (..., d)); wall axes unchanged.

        ``d - L * round(d / L)`` on periodic axes (a separation of exactly ``L/2``
        keeps its sign, round half to even), the bits of
        :func:`poregas.packing._kernels.minimum_image`. O(size of ``d``).
        """
        d = np.asarray(d, dtype=float)
        return np.where(self.periodic, d - np.round(d / self.lengths) * self.lengths, d)

    def images(
        self, points: np.ndarray, reach: float = 0.0, *, lower=None, upper=None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The periodic copies of ``points`` within ``reach`` of a box: the one place images are enumerated.

        A copy ``points[i] + shift * lengths`` (integer ``shift``, zero on wall
        axes) is kept when on every periodic axis ``lower - reach <= x < upper
        + reach``; wall axes are neither shifted nor tested. Copies come by
        increasing ``|shift|_1`` (the primary image, zero shift, first), ties
        in lexicographic order of the shift; within a shift, points keep their
        order. The order is part of the contract: a Delaunay tessellation of
        the copies depends on it.

        Parameters
        ----------
        points : array_like, shape (n, d)
            Points of this box's dimension (any position; centres are usually
            wrapped into the cell).
        reach : float
            Width (>= 0) of the shell around ``[lower, upper)`` to fill.
        lower, upper : array_like, shape (d,), optional
            The box to fill; the cell ``[origin, origin + lengths)`` by default.

        Returns
        -------
        copies : ndarray (m, d)
        index : ndarray of int64 (m,)
            Which point each copy is of.
        shift : ndarray of int64 (m, d)
            Its image shift: ``copies = points[index] + shift * lengths``.

        Notes
        -----
        Cost: O(n d) per candidate shift (:meth:`image_shifts`: per periodic
        axis, the shifts whose copy of the points' extent meets the shell; 3 for
        points in the cell and a shell narrower than it, so 27 in 3D); memory
        O(m).

        Examples
        --------
        >>> box = Box([2.0, 2.0], periodic=[True, False])
        >>> c, i, s = box.images([[0.5, 0.5], [1.75, 3.0]], 0.6)
        >>> c.tolist(), i.tolist(), s[:, 0].tolist()
        ([[0.5, 0.5], [1.75, 3.0], [-0.25, 3.0], [2.5, 0.5]], [0, 1, 1, 0], [0, 0, -1, 1])
        """
        d = self.dim
        x = np.asarray(points, dtype=float)
        if x.ndim != 2 or x.shape[1] != d:
            raise ValueError(f"box.images: points must have shape (n, {d}), got {x.shape}")
        reach = float(reach)
        if not (np.isfinite(reach) and reach >= 0):
            raise ValueError(f"box.images: reach must be finite and >= 0, got {reach}")
        lo = self.origin if lower is None else np.asarray(lower, dtype=float).reshape(-1)
        hi = self.upper if upper is None else np.asarray(upper, dtype=float).reshape(-1)
        if lo.shape != (d,) or hi.shape != (d,) or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError(f"box.images: lower and upper must be {d} finite numbers each")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"box.images: point {int(np.nonzero(~np.isfinite(x).all(axis=1))[0][0])} is not finite")
        shifts = self.image_shifts(x, reach, lower=lo, upper=hi)
        per = self.periodic
        lo_r, hi_r = (lo - reach)[per], (hi + reach)[per]
        index = np.arange(len(x), dtype=np.int64)
        out_x, out_i, out_s = [np.zeros((0, d))], [np.zeros(0, np.int64)], [np.zeros((0, d), np.int64)]
        for s in shifts:
            p = x + s * self.lengths
            q = p if per.all() else p[:, per]
            inside = np.all((q >= lo_r) & (q < hi_r), axis=1)
            out_x.append(p[inside])
            out_i.append(index[inside])
            out_s.append(np.broadcast_to(s, (int(inside.sum()), d)))
        return np.concatenate(out_x), np.concatenate(out_i), np.concatenate(out_s).astype(np.int64)

    def image_shifts(self, points: np.ndarray, reach: float = 0.0, *, lower=None, upper=None) -> np.ndarray:
        """Candidate image shifts (k, d) for :meth:`images`, in its order; zero on wall axes.

        Every shift that can bring a point of ``points`` within ``reach`` of
        ``[lower, upper)`` (default the cell) along the periodic axes (one more
        where round-off could decide), by increasing ``|shift|_1`` (zero first
        when it is a candidate), ties lexicographic. O(n d + k d).
        """
        x = np.asarray(points, dtype=float).reshape(-1, self.dim)
        lo = self.origin if lower is None else np.asarray(lower, dtype=float)
        hi = self.upper if upper is None else np.asarray(upper, dtype=float)
        ranges = []
        for k in range(self.dim):
            if not self.periodic[k] or x.shape[0] == 0:
                ranges.append(np.zeros(1, dtype=np.int64))
                continue
            # copies of [min, max] + s L that meet [lo - reach, hi + reach]; 1e-9 of a period for round-off
            first = int(np.ceil((lo[k] - reach - x[:, k].max()) / self.lengths[k] - 1e-9))
            last = int(np.floor((hi[k] + reach - x[:, k].min()) / self.lengths[k] + 1e-9))
            ranges.append(np.arange(first, last + 1, dtype=np.int64))
        grid = np.stack(np.meshgrid(*ranges, indexing="ij"), axis=-1).reshape(-1, self.dim)
        return grid[np.argsort(np.abs(grid).sum(axis=1), kind="stable")]

    # --- the kernel form: what numba kernels take ---------------------------------------

    def kernel_form(self) -> KernelBox:
        """The box as numba kernels take it: ``(lengths, periodic, origin)``.

        Three fresh, writable, C-contiguous arrays (one numba signature for every
        box): ``lengths`` float64[d], ``periodic`` bool[d] (per-axis flags; False
        is a wall axis) and ``origin`` float64[d]. Kernels measure separations
        with :func:`poregas.packing._kernels.minimum_image` (``lengths`` and
        ``periodic``; the same bits as :meth:`minimum_image`), and cell lists
        also need ``origin``. Costs O(d).

        Returns
        -------
        KernelBox
            A named tuple; ``kernel(x, *box.kernel_form())`` passes all three.
        """
        return KernelBox(
            np.array(self.lengths, dtype=np.float64),
            np.array(self.periodic, dtype=np.bool_),
            np.array(self.origin, dtype=np.float64),
        )

    def check_sub_box(self, bounds, name: str = "sub_box") -> np.ndarray:
        """Validate a sub-box ``(xmin, xmax, ymin, ymax[, zmin, zmax])`` of this cell.

        The rule shared by networks, drainage and PQS: ``2 d`` finite numbers,
        each max above its min, and on every periodic axis the sub-box must
        intersect the cell ``[origin, origin + L)``. It may reach beyond the cell
        (periodic images fill the rest), but a sub-box wholly in another image is
        refused rather than silently moved: the caller meant some other place.

        Parameters
        ----------
        bounds : sequence of 2*d floats
        name : str
            How the caller calls the sub-box in messages (``"sub_box"``, ``"--sub-box"``).

        Returns
        -------
        ndarray, shape (d, 2)
            ``[[min, max], ...]`` per axis.

        Raises
        ------
        ValueError
            One line naming ``name``, the values and the rule broken.
        """
        d = self.dim
        try:
            b = np.asarray(bounds, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be {2 * d} numbers, got {bounds!r:.60}") from None
        labels = " ".join(f"{a}min {a}max" for a in "xyz"[:d])
        if b.size != 2 * d or not np.all(np.isfinite(b)):
            raise ValueError(f"{name} must be {2 * d} finite numbers ({labels}), got {b.tolist()}")
        b = b.reshape(d, 2)
        if np.any(b[:, 1] <= b[:, 0]):
            raise ValueError(f"{name} max must exceed min on every axis, got {format_bounds(b, name)}")
        lo, hi = self.origin, self.upper
        out = self.periodic & ((b[:, 1] <= lo) | (b[:, 0] >= hi))
        if out.any():
            k = int(np.argmax(out))
            shift = np.where(self.periodic, np.floor((b[:, 0] - lo) / self.lengths) * self.lengths, 0.0)
            cell = " x ".join(f"[{a:.6g}, {c:.6g})" for a, c in zip(lo, hi))
            raise ValueError(
                f"{name} {format_bounds(b, name)} lies outside the periodic cell {cell} (axis {'xyz'[k]}); "
                f"a sub-box must intersect the cell (it may reach beyond it), e.g. "
                f"{format_option(b - shift[:, None], name)}"
            )
        return b

    def to_dict(self) -> dict:
        """Plain-Python form for JSON."""
        return {
            "lengths": self.lengths.tolist(),
            "periodic": self.periodic.tolist(),
            "origin": self.origin.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Box:
        """Inverse of :meth:`to_dict`."""
        return cls(d["lengths"], d.get("periodic", True), d.get("origin"))


def format_bounds(bounds: np.ndarray, name: str = "sub_box") -> str:
    """Sub-box bounds (d, 2) as the caller writes them: ``-1 2 ...`` for a CLI option, a tuple otherwise."""
    vals = [f"{v:.6g}" for v in np.asarray(bounds, float).reshape(-1)]
    return " ".join(vals) if name.startswith("-") else "(" + ", ".join(vals) + ")"


def format_option(bounds: np.ndarray, name: str = "sub_box") -> str:
    """A sub-box as the caller would pass it: ``--sub-box -1 2 ...`` or ``sub_box=(-1, 2, ...)``."""
    return f"{name}{' ' if name.startswith('-') else '='}{format_bounds(bounds, name)}"
