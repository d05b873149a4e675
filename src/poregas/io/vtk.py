"""VTK XML files for ParaView, without a VTK dependency: level-set grids, grains and contacts, time series.

``.vti`` (ImageData, :func:`write_vti`)
    Fields on a uniform grid (the grain level set ψ, the fluid level set φ, phase
    labels) as point data whose points are the cell centres of the grid, so
    ParaView's *Contour* filter at 0 draws the interfaces directly.
``.vtp`` (PolyData, :func:`write_vtp`)
    Grains as points with per-grain arrays (radius, velocity, force, ...) and
    contacts as lines between grain centres with per-contact arrays (normal
    force, ...). ParaView draws the grains with the *Point Gaussian*
    representation (scale array ``radius``) or a *Glyph* filter (sphere, scale
    array ``radius``, scale factor 2), the contacts with the *Surface* one.
``.pvd`` (Collection, :class:`VTKSeries`)
    A time series of ``.vtp`` frames that ParaView opens as one dataset with a
    time axis. The collection is rewritten atomically after every frame, so a
    run stopped mid-way leaves a valid series of the frames written so far.

Two binary encodings are supported:

``"raw"`` (default)
    One ``<AppendedData encoding="raw">`` block after the XML header; each array
    is an 8-byte unsigned length followed by its bytes. Compact and fast.
``"base64"``
    Inline ``format="binary"`` arrays: base64 of the 8-byte length, then base64 of
    the bytes (encoded separately, as VTK itself writes them). Pure text; any XML
    parser reads it.

Both use ``header_type="UInt64"`` and the byte order of the machine.
:func:`read_vti`, :func:`read_vtp` and :func:`read_pvd` read the files back
(they are the reference used by the tests).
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


class _DataArrays:
    """The ``DataArray`` elements of one VTK XML file, in either binary encoding.

    Parameters
    ----------
    encoding : {"raw", "base64"}
    """

    def __init__(self, encoding: str) -> None:
        self.encoding = encoding
        self.blocks: list[bytes] = []
        self.offset = 0

    def element(self, indent: str, vtype: str, name: str, ncomp: int, data: bytes) -> list[str]:
        """XML lines of one array holding ``data`` (its bytes in VTK order)."""
        header = np.uint64(len(data)).tobytes()
        if self.encoding == "raw":
            line = f'{indent}<DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="appended" offset="{self.offset}"/>'
            self.blocks.append(header + data)
            self.offset += len(header) + len(data)
            return [line]
        text = (base64.b64encode(header) + base64.b64encode(data)).decode("ascii")
        return [f'{indent}<DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="binary">', text, f"{indent}</DataArray>"]

    def file_bytes(self, head: list[str]) -> bytes:
        """The whole file: the XML lines ``head`` (up to the data set's closing tag) and the data."""
        if self.encoding == "raw":
            content = ("\n".join(head) + '\n  <AppendedData encoding="raw">\n   _').encode("ascii")
            return content + b"".join(self.blocks) + b"\n  </AppendedData>\n</VTKFile>\n"
        return ("\n".join(head) + "\n</VTKFile>\n").encode("ascii")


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
    out = _DataArrays(encoding)
    for name, arr in arrays.items():
        ncomp = arr.shape[-1] if arr.shape != grid_shape else 1
        # VTK runs x fastest: Fortran order over the grid axes, components innermost
        if ncomp == 1:
            data = np.asfortranarray(arr).tobytes(order="F")
        else:
            data = np.ascontiguousarray(np.moveaxis(arr, -1, 0).T).tobytes()
        head += out.element("        ", _VTK_TYPES[arr.dtype], name, ncomp, data)
    head += ["      </PointData>", "      <CellData/>", "    </Piece>", "  </ImageData>"]
    return atomic_write(path, out.file_bytes(head))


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
        self.htype = np.dtype(_NUMPY_TYPES[self.root.get("header_type", "UInt32")]).newbyteorder(self.order)

    def values(self, da: ET.Element, n: int) -> np.ndarray:
        """The flat values of ``da``, checked to be ``n`` tuples, in native byte order."""
        dtype = np.dtype(_NUMPY_TYPES[da.get("type")]).newbyteorder(self.order)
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


def _check_name(where: str, name: object) -> str:
    if not isinstance(name, str) or not name or any(c in name for c in "<>&\"'"):
        raise ValueError(f"{where}: bad array name {name!r} (a non-empty string without <>&\"')")
    return name


def _tuple_array(where: str, name: str, value: np.ndarray, n: int, rows: str) -> np.ndarray:
    """``value`` as a VTK-storable ``(n,)`` or ``(n, k)`` array; 2 components are padded to 3."""
    arr = np.asarray(value)
    if arr.dtype == bool:
        arr = arr.astype(np.uint8)
    if arr.dtype not in _VTK_TYPES:
        raise ValueError(f"{where}: {name!r} has unsupported dtype {arr.dtype}")
    if arr.ndim not in (1, 2) or arr.shape[0] != n or (arr.ndim == 2 and arr.shape[1] < 1):
        raise ValueError(f"{where}: {name!r} has shape {arr.shape}, expected ({n},) or ({n}, k), one row per {rows}")
    if arr.ndim == 2 and arr.shape[1] == 2:
        arr = np.column_stack([arr, np.zeros(n, arr.dtype)])
    return np.ascontiguousarray(arr)


def _tuple_arrays(where: str, data: Mapping[str, np.ndarray] | None, n: int, rows: str) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name, value in (data or {}).items():
        out[_check_name(where, name)] = _tuple_array(where, name, value, n, rows)
    return out


def _data_block(out: _DataArrays, tag: str, arrays: Mapping[str, np.ndarray]) -> list[str]:
    if not arrays:
        return [f"      <{tag}/>"]
    lines = [f'      <{tag} Scalars="{next(iter(arrays))}">']
    for name, arr in arrays.items():
        ncomp = 1 if arr.ndim == 1 else arr.shape[1]
        lines += out.element("        ", _VTK_TYPES[arr.dtype], name, ncomp, arr.tobytes())
    return lines + [f"      </{tag}>"]


def write_vtp(
    path: str | os.PathLike,
    points: np.ndarray,
    *,
    radius: np.ndarray | None = None,
    point_data: Mapping[str, np.ndarray] | None = None,
    lines: np.ndarray | None = None,
    cell_data: Mapping[str, np.ndarray] | None = None,
    encoding: str = "raw",
) -> Path:
    """Write grains as points and contacts as lines to a VTK PolyData file.

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``*.vtp``; written atomically.
    points : ndarray, shape (n, 2) or (n, 3)
        Grain centres, finite; 2D points get z = 0 (VTK points are 3D).
    radius : ndarray, shape (n,), optional
        Grain radii, finite and > 0; stored as the point array ``radius``
        (written first, so it is the active scalar).
    point_data : mapping of str -> ndarray, optional
        Per-grain arrays of shape ``(n,)`` (scalar) or ``(n, k)`` (k components:
        velocity, force, ...). Arrays with 2 components (2D vectors) are padded
        with a zero z component, as VTK vectors are 3D. Supported dtypes:
        float32/64, signed/unsigned integers of 8-64 bits, bool (stored as UInt8).
    lines : ndarray of int, shape (m, 2), optional
        Point indices of each contact (periodic contacts across the cell are the
        caller's to omit or to split). ``m = 0`` writes an empty line set.
    cell_data : mapping of str -> ndarray, optional
        Per-contact arrays of shape ``(m,)`` or ``(m, k)`` (normal force, ...),
        same rules as ``point_data``; needs ``lines``.
    encoding : {"raw", "base64"}
        Appended raw binary (default) or inline base64 binary.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        Naming the argument (and array) with a wrong shape, dtype or value.

    Notes
    -----
    Time and memory O(n + m): the file is assembled in memory (about the total
    size of the arrays, 4/3 of it for base64) before the atomic write. The file
    holds no vertex cells, so every cell is a contact line and ``cell_data``
    maps one to one onto ``lines``.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    >>> p = write_vtp(os.path.join(tempfile.mkdtemp(), "g.vtp"), x, radius=np.array([0.5, 0.5]),
    ...               lines=np.array([[0, 1]]), cell_data={"normal_force": np.array([2.5])})
    >>> d = read_vtp(p)
    >>> d.lines.tolist(), d.cell_data["normal_force"].tolist()
    ([[0, 1]], [2.5])
    """
    where = "write_vtp"
    if encoding not in ("raw", "base64"):
        raise ValueError(f"{where}: encoding must be 'raw' or 'base64', got {encoding!r}")
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or pts.shape[0] < 1:
        raise ValueError(f"{where}: points must have shape (n, 2) or (n, 3) with n >= 1, got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{where}: points must be finite (row {int(np.argwhere(~np.isfinite(pts))[0, 0])} is not)")
    n = pts.shape[0]
    pts = np.ascontiguousarray(np.column_stack([pts, np.zeros(n)]) if pts.shape[1] == 2 else pts)
    pdata: dict[str, np.ndarray] = {}
    if radius is not None:
        r = np.asarray(radius, dtype=float)
        if r.shape != (n,):
            raise ValueError(f"{where}: radius has shape {r.shape}, expected ({n},), one per point")
        if not np.all(np.isfinite(r) & (r > 0)):
            raise ValueError(f"{where}: radius must be finite and > 0, got {float(r[~(np.isfinite(r) & (r > 0))][0])}")
        if point_data and "radius" in point_data:
            raise ValueError(f"{where}: 'radius' given both as radius= and in point_data")
        pdata["radius"] = np.ascontiguousarray(r)
    pdata.update(_tuple_arrays(f"{where}: point_data", point_data, n, "point"))
    conn = None
    cdata: dict[str, np.ndarray] = {}
    if lines is not None:
        ln = np.asarray(lines)
        if ln.size == 0:
            ln = ln.reshape(0, 2)
        if ln.ndim != 2 or ln.shape[1] != 2 or not (np.issubdtype(ln.dtype, np.integer)):
            raise ValueError(f"{where}: lines must be integer point indices of shape (m, 2), got {ln.dtype} {ln.shape}")
        if ln.size and (ln.min() < 0 or ln.max() >= n):
            raise ValueError(f"{where}: lines index points 0..{n - 1}, got {int(ln.min())}..{int(ln.max())}")
        conn = np.ascontiguousarray(ln, dtype=np.int64)
        cdata = _tuple_arrays(f"{where}: cell_data", cell_data, conn.shape[0], "line")
    elif cell_data:
        raise ValueError(f"{where}: cell_data needs lines (one row per contact line)")
    m = 0 if conn is None else conn.shape[0]
    out = _DataArrays(encoding)
    head = [
        '<?xml version="1.0"?>',
        f'<VTKFile type="PolyData" version="1.0" byte_order="{_BYTE_ORDER}" header_type="UInt64">',
        "  <PolyData>",
        f'    <Piece NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="{m}" NumberOfStrips="0" NumberOfPolys="0">',
    ]
    head += _data_block(out, "PointData", pdata)
    head += _data_block(out, "CellData", cdata)
    head.append("      <Points>")
    head += out.element("        ", "Float64", "Points", 3, pts.tobytes())
    head.append("      </Points>")
    if conn is not None:
        head.append("      <Lines>")
        head += out.element("        ", "Int64", "connectivity", 1, conn.tobytes())
        head += out.element("        ", "Int64", "offsets", 1, np.arange(2, 2 * m + 1, 2, dtype=np.int64).tobytes())
        head.append("      </Lines>")
    head += ["    </Piece>", "  </PolyData>"]
    return atomic_write(path, out.file_bytes(head))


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


class VTKSeries:
    """A time series of ``.vtp`` frames with the ``.pvd`` collection ParaView opens.

    Frames are ``folder/name_00000.vtp``, ``name_00001.vtp``, ...; after each frame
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
    resume : bool
        Continue the series an interrupted run left (``name.pvd`` is read if it
        exists): the first frame written drops the listed frames at or after its
        time (a run resumed from a checkpoint replays them) and takes the next
        number. Otherwise a new series starts and replaces ``name.pvd`` at its
        first frame; files of an older series beyond its frame count stay on disk,
        unlisted.

    Notes
    -----
    Each frame costs what :func:`write_vtp` costs plus rewriting the collection,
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

    def __init__(self, folder: str | os.PathLike, name: str, *, encoding: str = "raw", resume: bool = False) -> None:
        if not isinstance(name, str) or not name or not all(c.isalnum() or c in "_-." for c in name) or name[0] == ".":
            raise ValueError(f"VTKSeries: name must be letters, digits, '_', '-' or '.', not starting with '.', got {name!r}")
        if encoding not in ("raw", "base64"):
            raise ValueError(f"VTKSeries: encoding must be 'raw' or 'base64', got {encoding!r}")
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

    def write(self, time: float, points: np.ndarray, **frame: np.ndarray | Mapping[str, np.ndarray] | None) -> Path:
        """Write the next frame at ``time`` and rewrite the collection.

        Parameters
        ----------
        time : float
            Simulation time of the frame, finite and after the previous frame's.
        points : ndarray, shape (n, 2) or (n, 3)
        **frame
            ``radius``, ``point_data``, ``lines``, ``cell_data`` as in :func:`write_vtp`.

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
        file = f"{self.name}_{len(frames):05d}.vtp"
        written = write_vtp(self.folder / file, points, encoding=self.encoding, **frame)
        frames.append((t, file))
        self._write_pvd(frames)
        self._frames = frames
        self._truncate = False
        return written

    def _write_pvd(self, frames: list[tuple[float, str]]) -> None:
        lines = [
            '<?xml version="1.0"?>',
            f'<VTKFile type="Collection" version="0.1" byte_order="{_BYTE_ORDER}">',
            "  <Collection>",
        ]
        lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file="{f}"/>' for t, f in frames]
        lines += ["  </Collection>", "</VTKFile>", ""]
        atomic_write(self.pvd_path, "\n".join(lines))
