"""The uniform cell-centred grid that carries the level sets psi (grains) and phi (fluids)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poregas.packing.box import Box


@dataclass(frozen=True)
class Grid:
    """A uniform cell-centred grid in 2-D or 3-D.

    Cell ``(i, j[, k])`` has its centre at ``origin + (index + 0.5) * dx``; the
    grid covers ``[origin, origin + shape * dx)``.

    Parameters
    ----------
    shape : tuple of int
        Cells per axis, ``(nx, ny)`` or ``(nx, ny, nz)``, each >= 1.
    dx : float
        Cell size (> 0), in the length unit of the packing.
    origin : sequence of float, optional
        Lower corner; zeros by default.
    periodic : bool or sequence of bool, optional
        Periodic flag per axis (a scalar applies to all axes); walls (False) by
        default. A periodic axis wraps cell ``n - 1`` onto cell 0: the grid's
        period is ``shape * dx``.

    Examples
    --------
    >>> g = Grid(shape=(4, 2), dx=0.5)
    >>> g.dim, g.lengths.tolist(), g.axes()[0].tolist()
    (2, [2.0, 1.0], [0.25, 0.75, 1.25, 1.75])
    >>> g.box.periodic.tolist()
    [False, False]
    """

    shape: tuple[int, ...]
    dx: float
    origin: tuple[float, ...] | None = None
    periodic: tuple[bool, ...] | bool = False

    def __post_init__(self) -> None:
        shape = tuple(int(s) for s in np.atleast_1d(self.shape))
        if len(shape) not in (2, 3):
            raise ValueError(f"Grid: shape must have 2 or 3 entries, got {shape}")
        if any(s < 1 for s in shape):
            raise ValueError(f"Grid: every entry of shape must be >= 1, got {shape}")
        dx = float(self.dx)
        if not np.isfinite(dx) or dx <= 0:
            raise ValueError(f"Grid: dx must be finite and > 0, got {self.dx}")
        origin = (0.0,) * len(shape) if self.origin is None else tuple(float(o) for o in np.atleast_1d(self.origin))
        if len(origin) != len(shape):
            raise ValueError(f"Grid: origin has {len(origin)} entries but shape has {len(shape)}")
        if not all(np.isfinite(origin)):
            raise ValueError(f"Grid: origin must be finite, got {origin}")
        flags = np.asarray(self.periodic)
        if flags.dtype != bool or flags.ndim > 1 or flags.size not in (1, len(shape)):
            raise ValueError(f"Grid: periodic must be a bool or {len(shape)} bools, got {self.periodic!r}")
        periodic = tuple(bool(p) for p in np.broadcast_to(flags, (len(shape),)))
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "dx", dx)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "periodic", periodic)

    @classmethod
    def covering(cls, box: Box, dx: float) -> Grid:
        """The grid of cell size ``dx`` whose cells tile ``box`` (rounded to whole cells), with its periodicity.

        An axis is periodic when it is in ``box`` and the cells tile it exactly
        (``n dx = L`` to 1e-9 of ``L``); a periodic axis that ``dx`` does not
        divide is a wall axis of the grid, since its period would be off by up
        to ``dx / 2``. O(d).
        """
        lengths = np.asarray(box.lengths)
        n = np.maximum(1, np.round(lengths / dx)).astype(int)
        tiles = np.abs(n * float(dx) - lengths) <= 1e-9 * lengths
        periodic = tuple(bool(p) for p in (np.asarray(box.periodic) & tiles))
        return cls(shape=tuple(n.tolist()), dx=dx, origin=tuple(np.asarray(box.origin).tolist()), periodic=periodic)

    @property
    def box(self) -> Box:
        """The grid as a :class:`~poregas.packing.box.Box`: ``[origin, origin + shape dx)`` with its periodic flags."""
        return Box(self.lengths, periodic=np.array(self.periodic), origin=np.asarray(self.origin))

    @property
    def dim(self) -> int:
        """2 or 3."""
        return len(self.shape)

    @property
    def size(self) -> int:
        """Number of cells."""
        return int(np.prod(self.shape))

    @property
    def lengths(self) -> np.ndarray:
        """Edge lengths ``shape * dx``."""
        return np.asarray(self.shape, dtype=float) * self.dx

    @property
    def cell_volume(self) -> float:
        """``dx**dim`` (an area in 2-D)."""
        return self.dx**self.dim

    def axes(self) -> tuple[np.ndarray, ...]:
        """Cell-centre coordinates along each axis."""
        return tuple(o + (np.arange(n) + 0.5) * self.dx for o, n in zip(self.origin, self.shape))

    def coords(self) -> tuple[np.ndarray, ...]:
        """Cell-centre coordinate arrays of the grid's shape (``numpy.meshgrid``, ``ij`` indexing)."""
        return tuple(np.meshgrid(*self.axes(), indexing="ij"))

    def to_dict(self) -> dict:
        """Plain-Python form for JSON; ``periodic`` only when an axis is (a wall grid's dict, and so a
        PQS run identity, is that of a grid without flags)."""
        d = {"shape": list(self.shape), "dx": self.dx, "origin": list(self.origin)}
        if any(self.periodic):
            d["periodic"] = list(self.periodic)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Grid:
        """Inverse of :meth:`to_dict`."""
        return cls(shape=tuple(d["shape"]), dx=d["dx"], origin=tuple(d["origin"]),
                   periodic=tuple(d.get("periodic", (False,) * len(d["shape"]))))


def as3d(a: np.ndarray) -> np.ndarray:
    """View a 2-D field as ``(nx, ny, 1)`` for the kernels (3-D arrays pass through)."""
    return a[:, :, None] if a.ndim == 2 else a
