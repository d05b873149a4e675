"""Packing files: text ``x y z r`` / ``x y r`` with ``# box:`` for periodic cells, or ``.npz``.

Format (DESIGN.md, "Packing files"): one grain a line, ``#`` starts a comment; a
line ``# box: Lx Ly Lz`` (``# box: Lx Ly`` in 2D) makes the pack periodic with the
origin at 0, and centres outside ``[0, L)`` are wrapped in. Without it the pack is
finite. The binary form is ``.npz`` with arrays ``centers``, ``radii`` and ``box``
(an empty ``box`` array for a finite pack). Bad files are refused with a
:class:`PackingFileError` that names the file, the line and the problem:
binary data, text in a number (shown escaped, clipped to 40 characters), NaN,
r <= 0, a grain wider than the periodic box, and grain pairs overlapping by
more than 5 % of the smaller radius (both lines named). A UTF-8 byte-order
mark is ignored.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..io.files import atomic_write
from .box import Box
from .packing import OVERLAP_TOLERANCE, Packing


class PackingFileError(ValueError):
    """A packing file that cannot be read; the message names the file and line."""


def _parse_box(text: str, path, lineno: int) -> np.ndarray:
    try:
        vals = np.array([float(t) for t in text.split()])
    except ValueError:
        raise PackingFileError(f"{path}:{lineno}: box line must hold 2 or 3 numbers, got '{text.strip()}'") from None
    if vals.size not in (2, 3) or not np.all(np.isfinite(vals)) or np.any(vals <= 0):
        raise PackingFileError(f"{path}:{lineno}: box needs 2 or 3 positive finite lengths, got '{text.strip()}'")
    return vals


def _shown(token: str, width: int = 40) -> str:
    """A token as it appears in a message: a repr with escapes, clipped to ``width`` characters."""
    text = ascii(token)
    return text if len(text) <= width else text[: width - 4] + "...'"


def _read_text(path: Path, max_overlap: float) -> Packing:
    box = None
    box_line = 0
    rows: list[list[float]] = []
    linenos: list[int] = []
    ncol = None
    # utf-8-sig drops a byte-order mark; undecodable bytes become U+FFFD and are named below
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            if "\x00" in line or ("\ufffd" in line.partition("#")[0]):
                raise PackingFileError(
                    f"{path}:{lineno}: not a text packing file (binary data: "
                    f"{'a NUL byte' if chr(0) in line else 'bytes that are not UTF-8'}); "
                    "give a .xyzr text file or a .npz"
                )
            body, _, comment = line.partition("#")
            c = comment.strip()
            if c.lower().startswith("box:"):
                if box is not None:
                    raise PackingFileError(f"{path}:{lineno}: a second '# box:' line (first on line {box_line})")
                box, box_line = _parse_box(c[4:], path, lineno), lineno
            tokens = body.split()
            if not tokens:
                continue
            try:
                vals = [float(t) for t in tokens]
            except ValueError:
                bad = next(t for t in tokens if not _is_float(t))
                raise PackingFileError(f"{path}:{lineno}: {_shown(bad)} is not a number") from None
            if len(vals) not in (3, 4):
                raise PackingFileError(f"{path}:{lineno}: expected 4 columns (x y z r) or 3 (x y r), got {len(vals)}")
            if ncol is None:
                ncol = len(vals)
            elif len(vals) != ncol:
                raise PackingFileError(f"{path}:{lineno}: {len(vals)} columns, but the first grain line had {ncol}")
            if not all(np.isfinite(vals)):
                raise PackingFileError(f"{path}:{lineno}: NaN or infinite value")
            if vals[-1] <= 0:
                raise PackingFileError(f"{path}:{lineno}: radius must be > 0, got {vals[-1]}")
            rows.append(vals)
            linenos.append(lineno)
    if not rows:
        raise PackingFileError(f"{path}: no grains (empty packing file)")
    data = np.asarray(rows)
    centers, radii = data[:, :-1], data[:, -1]
    if box is None:
        return _checked(Packing.finite(centers, radii), path, max_overlap, linenos)
    if box.size != centers.shape[1]:
        raise PackingFileError(
            f"{path}:{box_line}: box has {box.size} lengths but grains have {centers.shape[1]} coordinates"
        )
    too_big = np.nonzero(2 * radii > box.min())[0]
    if too_big.size:
        k, axis = too_big[0], int(np.argmin(box))
        raise PackingFileError(
            f"{path}:{linenos[k]}: grain of radius {radii[k]:.6g} has diameter {2 * radii[k]:.6g}, larger than "
            f"the periodic box length L{'xyz'[axis]} {box[axis]:.6g} (line {box_line})"
        )
    return _checked(Packing(centers, radii, Box(box, periodic=True)), path, max_overlap, linenos)


def _checked(pack: Packing, path, max_overlap: float, linenos: list[int] | None = None) -> Packing:
    """``pack`` if no pair overlaps more than ``max_overlap``; else a PackingFileError naming the pair."""
    labels = None if linenos is None else [f"line {k}" for k in linenos]
    try:
        pack.check_overlaps(max_overlap, labels=labels, where=str(path))
    except ValueError as exc:
        raise PackingFileError(str(exc)) from None
    return pack


def _is_float(t: str) -> bool:
    try:
        float(t)
        return True
    except ValueError:
        return False


def _read_npz(path: Path, max_overlap: float) -> Packing:
    try:
        with np.load(path) as z:
            missing = {"centers", "radii"} - set(z.files)
            if missing:
                raise PackingFileError(f"{path}: missing array(s) {sorted(missing)} (need centers, radii, box)")
            centers, radii = z["centers"].astype(float), z["radii"].astype(float)
            box = z["box"].astype(float) if "box" in z.files else np.zeros(0)
    except (OSError, ValueError) as exc:
        if isinstance(exc, PackingFileError):
            raise
        raise PackingFileError(f"{path}: not a readable .npz file ({exc})") from None
    if centers.ndim != 2 or centers.shape[1] not in (2, 3) or radii.shape != (centers.shape[0],):
        raise PackingFileError(f"{path}: centers must be (n, 2|3) and radii (n,), got {centers.shape}, {radii.shape}")
    if centers.shape[0] == 0:
        raise PackingFileError(f"{path}: no grains")
    bad = np.nonzero(~np.isfinite(centers).all(axis=1) | ~np.isfinite(radii) | (radii <= 0))[0]
    if bad.size:
        raise PackingFileError(f"{path}: grain {bad[0]} has a NaN/inf coordinate or radius <= 0")
    if box.size == 0:
        return _checked(Packing.finite(centers, radii), path, max_overlap)
    try:
        pack = Packing(centers, radii, Box(box, periodic=True))
    except ValueError as exc:
        raise PackingFileError(f"{path}: {exc}") from None
    return _checked(pack, path, max_overlap)


def read_packing(path: str | os.PathLike, *, max_overlap: float = OVERLAP_TOLERANCE) -> Packing:
    """Read a packing file (text ``.xyzr``/``.xyr``/``.txt`` or binary ``.npz``).

    Parameters
    ----------
    path : path-like
    max_overlap : float
        Largest pair overlap accepted, as a fraction of the smaller radius
        (default 5 %, :data:`poregas.packing.packing.OVERLAP_TOLERANCE`). Found
        with a KD-tree, O(N log N).

    Returns
    -------
    Packing
        Periodic when the file has a ``# box:`` line (or a non-empty ``box`` array).

    Raises
    ------
    PackingFileError
        For a missing, empty, binary or malformed file, or grains overlapping
        more than ``max_overlap``; the message names the line(s).
    """
    path = Path(path)
    if not path.is_file():
        raise PackingFileError(f"{path}: no such file")
    if path.suffix == ".npz":
        return _read_npz(path, max_overlap)
    return _read_text(path, max_overlap)


def write_packing(path: str | os.PathLike, packing: Packing, comment: str | None = None) -> Path:
    """Write ``packing`` atomically, as text or (for a ``.npz`` suffix) binary.

    Text files hold a ``# box:`` line only for a periodic pack; a finite pack's box is
    its grains' bounding box and is not stored. Values are written with 17
    significant digits so a round trip is exact.
    """
    path = Path(path)
    if path.suffix == ".npz":
        buf = io.BytesIO()
        box = packing.box.lengths if packing.periodic else np.zeros(0)
        np.savez(buf, centers=packing.centers, radii=packing.radii, box=box)
        return atomic_write(path, buf.getvalue())
    lines = []
    if comment:
        lines += [f"# {c}" for c in comment.splitlines()]
    cols = "x y z r" if packing.dim == 3 else "x y r"
    lines.append(f"# {packing.n} grains; columns: {cols}")
    if packing.periodic:
        lines.append("# box: " + " ".join(repr(float(v)) for v in packing.box.lengths))
    data = np.column_stack([packing.centers, packing.radii])
    return atomic_write(path, "\n".join(lines) + "\n" + _rows_text(data))


def _rows_text(data: np.ndarray, rows_per_chunk: int = 100_000) -> str:
    """``data`` as text, one row a line, each value ``%.17g`` (the bytes of ``np.savetxt(fmt="%.17g")``).

    One printf-style format per chunk of rows instead of savetxt's per-row
    Python loop: half the time (10^6 rows of 4 values: 1.8 s against 3.5 s).
    """
    line = " ".join(["%.17g"] * data.shape[1]) + "\n"
    return "".join(
        (line * len(chunk)) % tuple(chunk.ravel().tolist())
        for chunk in (data[k : k + rows_per_chunk] for k in range(0, data.shape[0], rows_per_chunk))
    )
