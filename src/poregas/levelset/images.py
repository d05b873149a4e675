"""Segmented (binary) images from micro-CT: ``.npy``, TIFF stacks and raw files, read as grain masks."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: dtypes of raw image files (native byte order).
RAW_DTYPES = ("uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64")


def read_binary_image(path: str | os.PathLike, *, shape=None, dtype: str | None = None,
                      grain_value: float | None = None) -> np.ndarray:
    """Read a segmented image: ``.npy``, a TIFF stack, or raw bytes with ``shape``/``dtype``.

    Parameters
    ----------
    path : path-like
        ``.npy``; ``.tif``/``.tiff`` (a 2D image or a stack of slices, read with
        tifffile, stack index first becomes the last axis z); anything else is raw.
    shape : sequence of int, optional
        Required for raw files, in (x, y[, z]) order with x fastest on disk.
    dtype : str, optional
        Raw files: one of :data:`RAW_DTYPES` (default ``uint8``).
    grain_value : number, optional
        The voxel value that is grain. Default: the larger of the two values
        (PoreSpy's boolean images are the opposite, True = pore: pass
        ``grain_value=0`` for them).

    Returns
    -------
    ndarray of bool
        True in grain. Images must hold exactly two values.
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
        if (dtype or "uint8") not in RAW_DTYPES:
            raise ValueError(f"dtype {dtype!r} is not one of {', '.join(RAW_DTYPES)}")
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
    if grain_value is None:
        return img == values[1]
    if not np.any(values == grain_value):
        raise ValueError(f"{p}: grain value {grain_value:g} is not in the image (its values: "
                         f"{', '.join(f'{v:g}' for v in values.tolist())})")
    return img == grain_value


def pore_face_warning(grain: np.ndarray, inlet: str | None, outlet: str | None) -> str | None:
    """A warning when the pore space of ``grain`` (True = grain) misses the inlet or the outlet face, else None.

    An inverted image (pore read as grain) usually shows this way: no pore voxel
    on the inlet face means nothing can enter (Sw stays 1), none on the outlet
    face means no breakthrough.
    """
    faces = {"x": 0, "y": 1, "z": 2}
    missing = []
    for face in (inlet, outlet):
        if face is None or faces[face[0]] >= grain.ndim:
            continue
        idx = [slice(None)] * grain.ndim
        idx[faces[face[0]]] = 0 if face[1] == "-" else -1
        if grain[tuple(idx)].all():
            missing.append(face)
    if not missing:
        return None
    return (f"the pore space touches no voxel of the {' and '.join(missing)} face{'s' * (len(missing) > 1)}: "
            "nothing can enter or break through there; if the image is inverted, give --grain-value")
