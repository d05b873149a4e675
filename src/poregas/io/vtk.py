"""VTK XML files for ParaView, without a VTK dependency: level-set grids, grains, networks, time series.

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
``.vtu`` (UnstructuredGrid, :func:`write_vtu`)
    Points with per-point arrays and cells of fixed size (vertices, lines,
    triangles, tetrahedra) with per-cell arrays: the packings, pore networks
    and drainage frames of :mod:`poregas.io.paraview`. The same data as a
    ``.vtp`` for points and lines; meshio (and so many tools besides VTK) reads
    it, ParaView alike (its *Tube* filter wants PolyData: *Extract Surface*
    first).
``.pvd`` (Collection, :class:`~poregas.io.vtk_series.VTKSeries`)
    A time series of ``.vtp``, ``.vtu`` or ``.vti`` frames that ParaView opens
    as one dataset with a time axis. The collection is rewritten atomically
    after every frame, so a run stopped mid-way leaves a valid series of the
    frames written so far.

Two binary encodings are supported:

``"raw"`` (default)
    One ``<AppendedData encoding="raw">`` block after the XML header; each array
    is an 8-byte unsigned length followed by its bytes. Compact and fast.
``"base64"``
    Inline ``format="binary"`` arrays: base64 of the 8-byte length, then base64 of
    the bytes (encoded separately, as VTK itself writes them). Pure text; any XML
    parser reads it.

Both use ``header_type="UInt64"`` and the byte order of the machine.
Why a writer of our own and not meshio's or VTK's: VTK is a 140 MB wheel
(770 MB installed) for what is a few hundred lines of XML and ``tobytes``;
meshio writes neither ``.vtp``, ``.vti`` nor ``.pvd``. The files are checked
against independent readers (meshio for ``.vtu``, VTK 9.7 where installed).
:func:`read_vti`, :func:`read_vtp` and :func:`read_pvd`
(:mod:`poregas.io.vtk_read`) read the files back.
"""

from __future__ import annotations

import base64
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .files import atomic_write
from .vtk_read import NUMPY_TYPES, ImageData, PolyData, read_pvd, read_vti, read_vtp

__all__ = ["ImageData", "PolyData", "read_pvd", "read_vti", "read_vtp", "write_vti", "write_vtp", "write_vtu"]

_VTK_TYPES = {dtype: name for name, dtype in NUMPY_TYPES.items()}
BYTE_ORDER = "LittleEndian" if sys.byteorder == "little" else "BigEndian"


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
        f'<VTKFile type="ImageData" version="1.0" byte_order="{BYTE_ORDER}" header_type="UInt64">',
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


def _points(where: str, points: np.ndarray) -> np.ndarray:
    """``points`` as a contiguous float64 ``(n, 3)`` array (2D points get z = 0); ValueError naming ``where``."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or pts.shape[0] < 1:
        raise ValueError(f"{where}: points must have shape (n, 2) or (n, 3) with n >= 1, got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{where}: points must be finite (row {int(np.argwhere(~np.isfinite(pts))[0, 0])} is not)")
    n = pts.shape[0]
    return np.ascontiguousarray(np.column_stack([pts, np.zeros(n)]) if pts.shape[1] == 2 else pts)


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
    pts = _points(where, points)
    n = pts.shape[0]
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
        f'<VTKFile type="PolyData" version="1.0" byte_order="{BYTE_ORDER}" header_type="UInt64">',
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


#: Cell kinds of :func:`write_vtu`: name -> (VTK cell type, points per cell).
CELL_TYPES = {"vertex": (1, 1), "line": (3, 2), "triangle": (5, 3), "tetra": (10, 4)}


def _cell_blocks(where: str, cells: Mapping[str, np.ndarray], n: int) -> list[tuple[str, np.ndarray]]:
    """The cell blocks of :func:`write_vtu`, checked: integer ``(m, k)`` point indices in ``0..n-1``."""
    blocks = []
    for kind, value in cells.items():
        if kind not in CELL_TYPES:
            raise ValueError(f"{where}: cell kind {kind!r} is not one of {', '.join(CELL_TYPES)}")
        k = CELL_TYPES[kind][1]
        conn = np.asarray(value)
        if conn.size == 0:
            conn = conn.reshape(0, k).astype(np.int64)
        if conn.ndim != 2 or conn.shape[1] != k or not np.issubdtype(conn.dtype, np.integer):
            raise ValueError(f"{where}: {kind} cells must be integer point indices of shape (m, {k}), "
                             f"got {conn.dtype} {conn.shape}")
        if conn.size and (conn.min() < 0 or conn.max() >= n):
            raise ValueError(f"{where}: {kind} cells index points 0..{n - 1}, got {int(conn.min())}..{int(conn.max())}")
        blocks.append((kind, np.ascontiguousarray(conn, dtype=np.int64)))
    return blocks


def write_vtu(
    path: str | os.PathLike,
    points: np.ndarray,
    *,
    point_data: Mapping[str, np.ndarray] | None = None,
    cells: Mapping[str, np.ndarray] | None = None,
    cell_data: Mapping[str, np.ndarray] | None = None,
    encoding: str = "raw",
) -> Path:
    """Write points and cells (vertices, lines, triangles, tetrahedra) to a VTK UnstructuredGrid file.

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``*.vtu``; written atomically.
    points : ndarray, shape (n, 2) or (n, 3)
        Point coordinates, finite; 2D points get z = 0.
    point_data : mapping of str -> ndarray, optional
        Per-point arrays of shape ``(n,)`` or ``(n, k)``; the first is the
        active scalar (ParaView's default colouring). Same dtype rules as
        :func:`write_vtp` (bool stored as UInt8, 2-component vectors padded to 3).
    cells : mapping of str -> ndarray, optional
        Cell blocks in file order, each ``kind -> (m, k)`` integer point indices:
        ``"vertex"`` (k = 1), ``"line"`` (2), ``"triangle"`` (3), ``"tetra"`` (4).
        None or empty: no cells (ParaView still draws the points with the
        *Point Gaussian* representation or a *Glyph* filter).
    cell_data : mapping of str -> ndarray, optional
        Per-cell arrays, one row per cell of all blocks in their order.
    encoding : {"raw", "base64"}
        Appended raw binary (default) or inline base64 binary.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        Naming the argument (and array or cell kind) with a wrong shape, dtype or value.

    Notes
    -----
    Time and memory O(n + cells): the file is assembled in memory before the
    atomic write; per line cell it holds 2 point indices, an offset and a type
    byte (25 bytes), per point 24 bytes of coordinates.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> x = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    >>> p = write_vtu(os.path.join(tempfile.mkdtemp(), "n.vtu"), x, point_data={"volume": np.ones(3)},
    ...               cells={"line": [[0, 1], [1, 2]]}, cell_data={"c_crit": np.array([4.5, 6.0])})
    >>> p.suffix
    '.vtu'
    """
    where = "write_vtu"
    if encoding not in ("raw", "base64"):
        raise ValueError(f"{where}: encoding must be 'raw' or 'base64', got {encoding!r}")
    pts = _points(where, points)
    n = pts.shape[0]
    pdata = _tuple_arrays(f"{where}: point_data", point_data, n, "point")
    blocks = _cell_blocks(where, cells or {}, n)
    m = sum(conn.shape[0] for _, conn in blocks)
    if cell_data and not m:
        raise ValueError(f"{where}: cell_data needs cells (one row per cell)")
    cdata = _tuple_arrays(f"{where}: cell_data", cell_data, m, "cell")
    connectivity = np.concatenate([conn.ravel() for _, conn in blocks] or [np.zeros(0, np.int64)])
    sizes = np.concatenate([np.full(conn.shape[0], CELL_TYPES[kind][1], np.int64) for kind, conn in blocks]
                           or [np.zeros(0, np.int64)])
    types = np.concatenate([np.full(conn.shape[0], CELL_TYPES[kind][0], np.uint8) for kind, conn in blocks]
                           or [np.zeros(0, np.uint8)])
    out = _DataArrays(encoding)
    head = [
        '<?xml version="1.0"?>',
        f'<VTKFile type="UnstructuredGrid" version="1.0" byte_order="{BYTE_ORDER}" header_type="UInt64">',
        "  <UnstructuredGrid>",
        f'    <Piece NumberOfPoints="{n}" NumberOfCells="{m}">',
    ]
    head += _data_block(out, "PointData", pdata)
    head += _data_block(out, "CellData", cdata)
    head.append("      <Points>")
    head += out.element("        ", "Float64", "Points", 3, pts.tobytes())
    head.append("      </Points>")
    head.append("      <Cells>")
    head += out.element("        ", "Int64", "connectivity", 1, connectivity.tobytes())
    head += out.element("        ", "Int64", "offsets", 1, np.cumsum(sizes).astype(np.int64).tobytes())
    head += out.element("        ", "UInt8", "types", 1, types.tobytes())
    head.append("      </Cells>")
    head += ["    </Piece>", "  </UnstructuredGrid>"]
    return atomic_write(path, out.file_bytes(head))
