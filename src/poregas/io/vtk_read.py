"""Readers of the VTK XML files :mod:`poregas.io.vtk` writes: ``.vti``, ``.vtp`` and ``.pvd``.

They read uncompressed files in any of VTK's XML encodings (appended raw,
inline base64 binary, ascii), in either byte order, with a UInt32 or UInt64
header. They are the project's reference for its own files (the tests also
read the files with independent readers: meshio, VTK where installed).
"""

from __future__ import annotations

import base64
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ImageData", "PolyData", "read_pvd", "read_vti", "read_vtp"]

#: VTK's name of each array type -> the numpy dtype (native byte order).
NUMPY_TYPES = {
    "Float32": np.dtype(np.float32),
    "Float64": np.dtype(np.float64),
    "Int8": np.dtype(np.int8),
    "UInt8": np.dtype(np.uint8),
    "Int16": np.dtype(np.int16),
    "UInt16": np.dtype(np.uint16),
    "Int32": np.dtype(np.int32),
    "UInt32": np.dtype(np.uint32),
    "Int64": np.dtype(np.int64),
    "UInt64": np.dtype(np.uint64),
}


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


class _FileArrays:
    """Decodes the ``DataArray`` elements of one parsed VTK XML file (raw, base64 or ascii)."""

    def __init__(self, path: str | os.PathLike, kind: str) -> None:
        raw = Path(path).read_bytes()
        marker = b'<AppendedData encoding="raw">'
        self.appended = b""
        xml_text = raw
        if marker in raw:
            pos = raw.index(marker)
            start = raw.index(b"_", pos + len(marker)) + 1
            end = raw.rindex(b"</AppendedData>")
            self.appended = raw[start:end]
            xml_text = raw[:pos] + b"</VTKFile>"
        self.path = path
        try:
            self.root = ET.fromstring(xml_text)
        except ET.ParseError as exc:
            raise ValueError(f"{path}: not a VTK XML file ({exc})") from None
        if self.root.get("type") != kind:
            raise ValueError(f"{path}: not a VTK {kind} file")
        if self.root.get("compressor"):
            raise ValueError(f"{path}: compressed VTK files are not supported")
        self.order = "<" if self.root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
        self.htype = np.dtype(NUMPY_TYPES[self.root.get("header_type", "UInt32")]).newbyteorder(self.order)

    def values(self, da: ET.Element, n: int) -> np.ndarray:
        """The flat values of ``da``, checked to be ``n`` tuples, in native byte order."""
        dtype = np.dtype(NUMPY_TYPES[da.get("type")]).newbyteorder(self.order)
        ncomp = int(da.get("NumberOfComponents", "1"))
        fmt = da.get("format")
        if fmt == "appended":
            off = int(da.get("offset"))
            nbytes = int(np.frombuffer(self.appended, self.htype, 1, off)[0])
            data = np.frombuffer(self.appended, dtype, nbytes // dtype.itemsize, off + self.htype.itemsize)
        elif fmt == "binary":
            text = "".join((da.text or "").split())
            hlen = 4 * ((self.htype.itemsize + 2) // 3)  # base64 length of the header alone
            nbytes = int(np.frombuffer(base64.b64decode(text[:hlen]), self.htype)[0])
            data = np.frombuffer(base64.b64decode(text[hlen:]), dtype)[: nbytes // dtype.itemsize]
        elif fmt == "ascii":
            data = np.array((da.text or "").split(), dtype=dtype)
        else:
            raise ValueError(f"{self.path}: DataArray {da.get('Name')!r} has unknown format {fmt!r}")
        if data.size != n * ncomp:
            raise ValueError(f"{self.path}: DataArray {da.get('Name')!r} has {data.size} values, expected {n * ncomp}")
        return data.astype(dtype.newbyteorder("="))

    def tuples(self, da: ET.Element, n: int) -> np.ndarray:
        """``da`` as ``(n,)`` (one component) or ``(n, ncomp)``."""
        data = self.values(da, n)
        ncomp = int(da.get("NumberOfComponents", "1"))
        return data if ncomp == 1 else data.reshape(n, ncomp)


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
    f = _FileArrays(path, "ImageData")
    image = f.root.find("ImageData")
    ext = [int(v) for v in image.get("WholeExtent").split()]
    n3 = [ext[2 * a + 1] - ext[2 * a] + 1 for a in range(3)]
    shape = tuple(n3) if n3[2] > 1 else tuple(n3[:2])
    spacing = np.array([float(v) for v in image.get("Spacing").split()])
    origin = np.array([float(v) for v in image.get("Origin").split()])
    out: dict[str, np.ndarray] = {}
    for da in image.iter("DataArray"):
        ncomp = int(da.get("NumberOfComponents", "1"))
        data = f.values(da, int(np.prod(shape)))
        if ncomp == 1:
            arr = data.reshape(shape, order="F")
        else:
            arr = np.moveaxis(data.reshape((ncomp,) + shape, order="F"), 0, -1)
        out[da.get("Name")] = arr
    return ImageData(fields=out, spacing=spacing, origin=origin, shape=shape)


@dataclass
class PolyData:
    """Grains and contacts read back from a ``.vtp`` file.

    Attributes
    ----------
    points : ndarray, shape (n, 3)
        Point coordinates (a 2D file has z = 0).
    point_data : dict of str -> ndarray
        Per-point arrays, shape ``(n,)`` or ``(n, ncomp)`` (``radius`` among them
        when it was written).
    lines : ndarray of int64, shape (m, 2)
        Point indices of each line (contact).
    cell_data : dict of str -> ndarray
        Per-line arrays, shape ``(m,)`` or ``(m, ncomp)``.
    """

    points: np.ndarray
    point_data: dict[str, np.ndarray]
    lines: np.ndarray
    cell_data: dict[str, np.ndarray]


def read_vtp(path: str | os.PathLike) -> PolyData:
    """Read a ``.vtp`` file written by :func:`write_vtp` (uncompressed, raw, base64 or ascii).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    PolyData
        Points, point arrays, lines (two points per line) and line arrays.

    Raises
    ------
    ValueError
        For a file that is not PolyData, holds cells other than two-point lines,
        or whose arrays do not match the point and line counts.
    """
    f = _FileArrays(path, "PolyData")
    piece = f.root.find("PolyData/Piece")
    n = int(piece.get("NumberOfPoints"))
    m = int(piece.get("NumberOfLines", "0"))
    for kind in ("Verts", "Strips", "Polys"):
        if int(piece.get(f"NumberOf{kind}", "0")):
            raise ValueError(f"{path}: holds {kind} cells; only points and two-point lines are read")
    points = f.tuples(piece.find("Points/DataArray"), n).reshape(n, 3)
    point_data = {da.get("Name"): f.tuples(da, n) for da in piece.findall("PointData/DataArray")}
    cell_data = {da.get("Name"): f.tuples(da, m) for da in piece.findall("CellData/DataArray")}
    lines = np.zeros((0, 2), dtype=np.int64)
    block = piece.find("Lines")
    if block is not None:
        arrays = {da.get("Name"): da for da in block.findall("DataArray")}
        offsets = f.values(arrays["offsets"], m).astype(np.int64)
        if not np.array_equal(offsets, np.arange(2, 2 * m + 1, 2)):
            raise ValueError(f"{path}: lines must have two points each")
        lines = f.values(arrays["connectivity"], 2 * m).astype(np.int64).reshape(m, 2)
    return PolyData(points=points, point_data=point_data, lines=lines, cell_data=cell_data)


def read_pvd(path: str | os.PathLike) -> list[tuple[float, Path]]:
    """The frames of a ``.pvd`` collection: ``(time, file)`` in file order, files resolved beside it.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    list of (float, Path)

    Raises
    ------
    ValueError
        For a file that is not a VTK Collection or a ``DataSet`` without a
        ``timestep`` or ``file``.
    """
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path}: not a VTK XML file ({exc})") from None
    if root.get("type") != "Collection":
        raise ValueError(f"{path}: not a VTK Collection (.pvd) file")
    frames = []
    for ds in root.iter("DataSet"):
        if ds.get("timestep") is None or ds.get("file") is None:
            raise ValueError(f"{path}: a DataSet lacks timestep or file")
        frames.append((float(ds.get("timestep")), path.parent / ds.get("file")))
    return frames
