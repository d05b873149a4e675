"""Segmented (binary) images from micro-CT: ``.npy``, TIFF stacks and raw files, read as grain masks."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def read_binary_image(path: str | os.PathLike, *, shape=None, dtype: str | None = None) -> np.ndarray:
    """Read a segmented image: ``.npy``, a TIFF stack, or raw bytes with ``shape``/``dtype``.

    Parameters
    ----------
    path : path-like
        ``.npy``; ``.tif``/``.tiff`` (a 2D image or a stack of slices, read with
        tifffile, stack index first becomes the last axis z); anything else is raw.
    shape : sequence of int, optional
        Required for raw files, in (x, y[, z]) order with x fastest on disk.
    dtype : str, optional
        Raw files: numpy dtype name (default ``uint8``).

    Returns
    -------
    ndarray of bool
        True in grain. Images must hold exactly two values; the larger one is grain.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"image file not found: {p}")
    suffix = p.suffix.lower()
    if suffix == ".npy":
        img = np.load(p, allow_pickle=False)
    elif suffix in (".tif", ".tiff"):
        import tifffile

        img = np.asarray(tifffile.imread(p))
        img = np.moveaxis(img, 0, -1).swapaxes(0, 1) if img.ndim == 3 else img.T  # (z, y, x) -> (x, y, z)
    else:
        if shape is None:
            raise ValueError(f"{p}: raw image needs --shape (x y [z])")
        shape = tuple(int(s) for s in shape)
        dt = np.dtype(dtype or "uint8")
        raw = np.fromfile(p, dtype=dt)
        if raw.size != int(np.prod(shape)):
            raise ValueError(f"{p}: {raw.size} values of {dt} do not fill shape {shape} ({int(np.prod(shape))})")
        img = raw.reshape(shape, order="F")
    if img.ndim not in (2, 3):
        raise ValueError(f"{p}: image must be 2D or 3D, got shape {img.shape}")
    values = np.unique(img)
    if values.size > 2:
        raise ValueError(f"{p}: image is not binary ({values.size} distinct values, e.g. {values[:4].tolist()})")
    if values.size < 2:
        raise ValueError(f"{p}: image holds a single value {values.tolist()}: it has no pore or no grain")
    return img == values[1]
