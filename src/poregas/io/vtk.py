"""VTK XML ImageData (``.vti``) files for level-set fields, without a VTK dependency.

Fields on a uniform grid (the grain level set ψ, the fluid level set φ, phase
labels) are written as point data of a VTK ``ImageData`` whose points are the
cell centres of the grid, so ParaView's *Contour* filter at 0 draws the
interfaces directly. Two binary encodings are supported:

``"raw"`` (default)
    One ``<AppendedData encoding="raw">`` block after the XML header; each array
    is an 8-byte unsigned length followed by its bytes. Compact and fast.
``"base64"``
    Inline ``format="binary"`` arrays: base64 of the 8-byte length, then base64 of
    the bytes (encoded separately, as VTK itself writes them). Pure text; any XML
    parser reads it.

Both use ``header_type="UInt64"`` and the byte order of the machine.
:func:`read_vti` reads either back (it is the reference used by the tests).
"""

from __future__ import annotations

import base64
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .files import atomic_write

_VTK_TYPES = {
    np.dtype(np.float32): "Float32",
    np.dtype(np.float64): "Float64",
    np.dtype(np.int8): "Int8",
    np.dtype(np.uint8): "UInt8",
    np.dtype(np.int16): "Int16",
    np.dtype(np.uint16): "UInt16",
    np.dtype(np.int32): "Int32",
    np.dtype(np.uint32): "UInt32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.uint64): "UInt64",
}
_NUMPY_TYPES = {v: k for k, v in _VTK_TYPES.items()}
_BYTE_ORDER = "LittleEndian" if sys.byteorder == "little" else "BigEndian"


@dataclass
class ImageData:
    """Fields read back from a ``.vti`` file.

    Attributes
    ----------
    fields : dict of str -> ndarray
        Point-data arrays, shape ``(nx, ny[, nz])`` (index order x, y, z), or
        ``(nx, ny[, nz], ncomp)`` for vector fields.
    spacing : ndarray, shape (3,)
    origin : ndarray, shape (3,)
        Position of point (0, 0, 0) (the first cell centre).
    shape : tuple of int
        Number of points per axis (a 2D file has ``nz = 1`` and is returned 2D).
    """

    fields: dict[str, np.ndarray]
    spacing: np.ndarray
    origin: np.ndarray
    shape: tuple[int, ...]


def _as_3(values: Sequence[float] | float, dim: int, name: str, fill: float) -> list[float]:
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.repeat(arr, dim)
    if arr.size != dim:
        raise ValueError(f"write_vti: {name} needs {dim} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"write_vti: {name} must be finite, got {arr.tolist()}")
    return [float(v) for v in arr] + [fill] * (3 - dim)


def write_vti(
    path: str | os.PathLike,
    fields: Mapping[str, np.ndarray],
    *,
    spacing: Sequence[float] | float,
    origin: Sequence[float] | float = 0.0,
    encoding: str = "raw",
) -> Path:
    """Write scalar (or vector) fields on a uniform 2D/3D grid as VTK ImageData.

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``*.vti``; written atomically.
    fields : mapping of str -> ndarray
        Arrays of one common grid shape ``(nx, ny)`` or ``(nx, ny, nz)`` indexed
        ``[i, j, k]`` along x, y, z; a trailing axis of length 2 or 3 makes a vector
        field (the first field must be a scalar: it fixes the grid shape). Boolean arrays are stored as UInt8. Supported dtypes: float32/64 and
        signed/unsigned integers of 8-64 bits.
    spacing : float or sequence of float
        Grid spacing per axis (one value for a cubic grid), > 0.
    origin : float or sequence of float
        Coordinates of the first point (use the centre of the first cell).
    encoding : {"raw", "base64"}
        Appended raw binary (default) or inline base64 binary.

    Returns
    -------
    Path
        The file written.

    Notes
    -----
    Memory: the file content is assembled in memory (about the total size of the
    arrays, 4/3 of it for base64) before the atomic write.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> phi = np.arange(24, dtype=float).reshape(2, 3, 4)
    >>> p = write_vti(os.path.join(tempfile.mkdtemp(), "phi.vti"), {"phi": phi}, spacing=0.5)
    >>> bool(np.array_equal(read_vti(p).fields["phi"], phi))
    True
    """
    if encoding not in ("raw", "base64"):
        raise ValueError(f"write_vti: encoding must be 'raw' or 'base64', got {encoding!r}")
    if not fields:
        raise ValueError("write_vti: no fields given")
    arrays: dict[str, np.ndarray] = {}
    grid_shape: tuple[int, ...] | None = None
    for name, value in fields.items():
        if not isinstance(name, str) or not name or any(c in name for c in "<>&\"'"):
            raise ValueError(f"write_vti: bad field name {name!r}")
        arr = np.asarray(value)
        if arr.dtype == bool:
            arr = arr.astype(np.uint8)
        if arr.dtype not in _VTK_TYPES:
            raise ValueError(f"write_vti: field {name!r} has unsupported dtype {arr.dtype}")
        arrays[name] = arr
    for name, arr in arrays.items():
        base = arr.shape
        if arr.ndim >= 3 and arr.shape[-1] in (2, 3) and grid_shape is not None and arr.shape[:-1] == grid_shape:
            base = arr.shape[:-1]
        if grid_shape is None:
            if arr.ndim not in (2, 3):
                raise ValueError(f"write_vti: field {name!r} must be 2D or 3D, got shape {arr.shape}")
            grid_shape = tuple(arr.shape)
        elif base != grid_shape:
            raise ValueError(f"write_vti: field {name!r} has shape {arr.shape}, expected {grid_shape}")
    assert grid_shape is not None
    dim = len(grid_shape)
    if any(n < 1 for n in grid_shape):
        raise ValueError(f"write_vti: empty grid {grid_shape}")
    sp = _as_3(spacing, dim, "spacing", 1.0)
    if any(s <= 0 for s in sp):
        raise ValueError(f"write_vti: spacing must be > 0, got {sp[:dim]}")
    org = _as_3(origin, dim, "origin", 0.0)
    n3 = list(grid_shape) + [1] * (3 - dim)
    extent = " ".join(f"0 {n - 1}" for n in n3)

    head = [
        '<?xml version="1.0"?>',
        f'<VTKFile type="ImageData" version="1.0" byte_order="{_BYTE_ORDER}" header_type="UInt64">',
        f'  <ImageData WholeExtent="{extent}" Origin="{" ".join(map(repr, org))}" Spacing="{" ".join(map(repr, sp))}">',
        f'    <Piece Extent="{extent}">',
        f'      <PointData Scalars="{next(iter(arrays))}">',
    ]
    blocks: list[bytes] = []
    offset = 0
    for name, arr in arrays.items():
        ncomp = arr.shape[-1] if arr.shape != grid_shape else 1
        # VTK runs x fastest: Fortran order over the grid axes, components innermost
        if ncomp == 1:
            data = np.asfortranarray(arr).tobytes(order="F")
        else:
            data = np.ascontiguousarray(np.moveaxis(arr, -1, 0).T).tobytes()
        header = np.uint64(len(data)).tobytes()
        vtype = _VTK_TYPES[arr.dtype]
        if encoding == "raw":
            head.append(
                f'        <DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="appended" offset="{offset}"/>'
            )
            blocks.append(header + data)
            offset += len(header) + len(data)
        else:
            text = (base64.b64encode(header) + base64.b64encode(data)).decode("ascii")
            head.append(f'        <DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="binary">')
            head.append(text)
            head.append("        </DataArray>")
    head += ["      </PointData>", "      <CellData/>", "    </Piece>", "  </ImageData>"]
    if encoding == "raw":
        content = ("\n".join(head) + '\n  <AppendedData encoding="raw">\n   _').encode("ascii")
        content += b"".join(blocks) + b"\n  </AppendedData>\n</VTKFile>\n"
    else:
        content = ("\n".join(head) + "\n</VTKFile>\n").encode("ascii")
    return atomic_write(path, content)


def read_vti(path: str | os.PathLike) -> ImageData:
    """Read a ``.vti`` file written by :func:`write_vti` (uncompressed, raw or base64).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    ImageData
        The point-data fields reshaped to the grid, with spacing and origin.
    """
    raw = Path(path).read_bytes()
    marker = b'<AppendedData encoding="raw">'
    appended = b""
    if marker in raw:
        pos = raw.index(marker)
        start = raw.index(b"_", pos + len(marker)) + 1
        end = raw.rindex(b"</AppendedData>")
        appended = raw[start:end]
        xml_text = raw[:pos] + b"</VTKFile>"
    else:
        xml_text = raw
    root = ET.fromstring(xml_text)
    if root.get("type") != "ImageData":
        raise ValueError(f"{path}: not a VTK ImageData file")
    if root.get("compressor"):
        raise ValueError(f"{path}: compressed VTK files are not supported")
    order = "<" if root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
    htype = np.dtype(_NUMPY_TYPES[root.get("header_type", "UInt32")]).newbyteorder(order)
    image = root.find("ImageData")
    ext = [int(v) for v in image.get("WholeExtent").split()]
    n3 = [ext[2 * a + 1] - ext[2 * a] + 1 for a in range(3)]
    shape = tuple(n3) if n3[2] > 1 else tuple(n3[:2])
    spacing = np.array([float(v) for v in image.get("Spacing").split()])
    origin = np.array([float(v) for v in image.get("Origin").split()])
    out: dict[str, np.ndarray] = {}
    for da in image.iter("DataArray"):
        dtype = np.dtype(_NUMPY_TYPES[da.get("type")]).newbyteorder(order)
        ncomp = int(da.get("NumberOfComponents", "1"))
        fmt = da.get("format")
        if fmt == "appended":
            off = int(da.get("offset"))
            nbytes = int(np.frombuffer(appended, htype, 1, off)[0])
            data = np.frombuffer(appended, dtype, nbytes // dtype.itemsize, off + htype.itemsize)
        elif fmt == "binary":
            text = "".join((da.text or "").split())
            hlen = 4 * ((htype.itemsize + 2) // 3)  # base64 length of the header alone
            nbytes = int(np.frombuffer(base64.b64decode(text[:hlen]), htype)[0])
            data = np.frombuffer(base64.b64decode(text[hlen:]), dtype)[: nbytes // dtype.itemsize]
        elif fmt == "ascii":
            data = np.array((da.text or "").split(), dtype=dtype)
        else:
            raise ValueError(f"{path}: DataArray {da.get('Name')!r} has unknown format {fmt!r}")
        npts = int(np.prod(shape))
        if data.size != npts * ncomp:
            raise ValueError(f"{path}: DataArray {da.get('Name')!r} has {data.size} values, expected {npts * ncomp}")
        data = data.astype(dtype.newbyteorder("="))
        if ncomp == 1:
            arr = data.reshape(shape, order="F")
        else:
            arr = np.moveaxis(data.reshape((ncomp,) + shape, order="F"), 0, -1)
        out[da.get("Name")] = arr
    return ImageData(fields=out, spacing=spacing, origin=origin, shape=shape)
