"""Time series of VTK frames: the ``.pvd`` collection ParaView opens as one dataset with a time axis.

The frames are written by the writers of :mod:`poregas.io.vtk` (``.vtp``, ``.vtu``, ``.vti``); the collection
is rewritten atomically after every frame, so a run stopped mid-way leaves a valid series of the frames written
so far, and a resumed run continues it (:class:`VTKSeries`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from .files import atomic_write
from .vtk import BYTE_ORDER, write_vti, write_vtp, write_vtu
from .vtk_read import read_pvd

__all__ = ["VTKSeries"]

#: The writer of each frame kind of a :class:`VTKSeries`.
_FRAME_WRITERS: dict[str, Callable[..., Path]] = {"vtp": write_vtp, "vtu": write_vtu, "vti": write_vti}


class VTKSeries:
    """A time series of ``.vtp``, ``.vtu`` or ``.vti`` frames with the ``.pvd`` collection ParaView opens.

    Frames are ``folder/name_00000.vtp``, ``name_00001.vtp``, ... (the suffix is
    the series' ``kind``); after each frame
    ``folder/name.pvd`` is rewritten atomically to list every frame with its time.
    A frame whose writing fails (bad input, a full disk) leaves the previous
    collection as it was, and the next frame takes its number.

    Parameters
    ----------
    folder : path-like
        Where the files go (created when the first frame is written).
    name : str
        Base name of the files: letters, digits, ``_``, ``-`` and ``.``.
    encoding : {"raw", "base64"}
        Encoding of the frames (see :func:`write_vtp`).
    kind : {"vtp", "vtu", "vti"}
        The frames' format, written by :func:`write_vtp` (default),
        :func:`write_vtu` or :func:`write_vti`.
    resume : bool
        Continue the series an interrupted run left (``name.pvd`` is read if it
        exists): the first frame written drops the listed frames at or after its
        time (a run resumed from a checkpoint replays them) and takes the next
        number. Otherwise a new series starts and replaces ``name.pvd`` at its
        first frame; files of an older series beyond its frame count stay on disk,
        unlisted.

    Notes
    -----
    Each frame costs what its writer costs plus rewriting the collection,
    O(number of frames) bytes.

    Examples
    --------
    >>> import numpy as np, tempfile
    >>> series = VTKSeries(tempfile.mkdtemp(), "grains")
    >>> for t in (0.0, 0.5):
    ...     _ = series.write(t, np.zeros((1, 3)), radius=np.ones(1))
    >>> [(t, p.name) for t, p in read_pvd(series.pvd_path)]
    [(0.0, 'grains_00000.vtp'), (0.5, 'grains_00001.vtp')]
    """

    def __init__(self, folder: str | os.PathLike, name: str, *, encoding: str = "raw", kind: str = "vtp",
                 resume: bool = False) -> None:
        if not isinstance(name, str) or not name or not all(c.isalnum() or c in "_-." for c in name) or name[0] == ".":
            raise ValueError(f"VTKSeries: name must be letters, digits, '_', '-' or '.', not starting with '.', got {name!r}")
        if encoding not in ("raw", "base64"):
            raise ValueError(f"VTKSeries: encoding must be 'raw' or 'base64', got {encoding!r}")
        if kind not in _FRAME_WRITERS:
            raise ValueError(f"VTKSeries: kind must be one of {', '.join(map(repr, _FRAME_WRITERS))}, got {kind!r}")
        self.kind = kind
        self.folder = Path(folder)
        self.name = name
        self.encoding = encoding
        self._frames: list[tuple[float, str]] = []
        self._truncate = False
        if resume and self.pvd_path.is_file():
            self._frames = [(t, p.name) for t, p in read_pvd(self.pvd_path)]
            self._truncate = True

    @property
    def pvd_path(self) -> Path:
        """The collection file, ``folder/name.pvd``."""
        return self.folder / f"{self.name}.pvd"

    @property
    def frames(self) -> tuple[tuple[float, Path], ...]:
        """``(time, file)`` of every frame listed in the collection."""
        return tuple((t, self.folder / f) for t, f in self._frames)

    def write(self, time: float, data: np.ndarray | Mapping[str, np.ndarray],
              **frame: np.ndarray | Mapping[str, np.ndarray] | float | Sequence[float] | None) -> Path:
        """Write the next frame at ``time`` and rewrite the collection.

        Parameters
        ----------
        time : float
            Simulation time of the frame, finite and after the previous frame's.
        data : ndarray or mapping
            The writer's first argument: ``points`` (``vtp``, ``vtu``) or
            ``fields`` (``vti``).
        **frame
            The writer's keywords: ``radius``, ``point_data``, ``lines``,
            ``cell_data`` (:func:`write_vtp`); ``point_data``, ``cells``,
            ``cell_data`` (:func:`write_vtu`); ``spacing``, ``origin``
            (:func:`write_vti`).

        Returns
        -------
        Path
            The frame file.
        """
        t = float(time)
        if not np.isfinite(t):
            raise ValueError(f"VTKSeries.write: time must be finite, got {time!r}")
        frames = [f for f in self._frames if f[0] < t] if self._truncate else list(self._frames)
        if frames and t <= frames[-1][0]:
            raise ValueError(f"VTKSeries.write: time {t!r} must be after the previous frame's, {frames[-1][0]!r}")
        file = f"{self.name}_{len(frames):05d}.{self.kind}"
        written = _FRAME_WRITERS[self.kind](self.folder / file, data, encoding=self.encoding, **frame)
        frames.append((t, file))
        self._write_pvd(frames)
        self._frames = frames
        self._truncate = False
        return written

    def add(self, time: float, file: str | os.PathLike) -> Path:
        """List a frame already written in ``folder`` (a ``.vti`` image, say) at ``time`` and rewrite the collection.

        The same rules as :meth:`write` (times strictly increase; a resumed series
        drops its frames at or after ``time``); the file keeps its own name.
        Cost: rewriting the collection.
        """
        t = float(time)
        if not np.isfinite(t):
            raise ValueError(f"VTKSeries.add: time must be finite, got {time!r}")
        path = Path(file)
        if path.parent != Path(".") and path.parent.resolve() != self.folder.resolve():
            raise ValueError(f"VTKSeries.add: {path} is not in the series folder {self.folder}")
        if not (self.folder / path.name).is_file():
            raise ValueError(f"VTKSeries.add: no file {self.folder / path.name}")
        frames = [f for f in self._frames if f[0] < t] if self._truncate else list(self._frames)
        if frames and t <= frames[-1][0]:
            raise ValueError(f"VTKSeries.add: time {t!r} must be after the previous frame's, {frames[-1][0]!r}")
        frames.append((t, path.name))
        self._write_pvd(frames)
        self._frames = frames
        self._truncate = False
        return self.folder / path.name

    def _write_pvd(self, frames: list[tuple[float, str]]) -> None:
        lines = [
            '<?xml version="1.0"?>',
            f'<VTKFile type="Collection" version="0.1" byte_order="{BYTE_ORDER}">',
            "  <Collection>",
        ]
        lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file="{f}"/>' for t, f in frames]
        lines += ["  </Collection>", "</VTKFile>", ""]
        atomic_write(self.pvd_path, "\n".join(lines))
