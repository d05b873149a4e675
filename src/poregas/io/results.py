"""One file format for every result type: ``save_result`` / ``load_result`` and the registry of kinds.

A result file is an ``.npz`` archive (compressed, written atomically, read
with ``allow_pickle=False``) holding

- ``__poregas_result__``: a JSON header ``{"format": "poregas-result", "kind",
  "version", "poregas", "meta", "tables"}``; ``meta`` holds the result's
  scalars and small lists (floats exact: ``NaN`` and ``Infinity`` kept);
- ``array/<name>``: each array (never an object array);
- ``table/<name>/<column>``: the columns of each :class:`~poregas.io.table.Table`,
  whose column order and types are in ``tables``.

A result type registers once, in its own module, under a kind name and a
format version::

    @register_result(kind="dem", version=1)
    @dataclass
    class DEMResult:
        ...
        def to_record(self) -> tuple[dict, dict]:
            # JSON metadata, and name -> ndarray or Table
            return {"dt": self.dt}, {"positions": self.positions, "curve": self.table}

        @classmethod
        def from_record(cls, meta: dict, arrays: dict, version: int) -> "DEMResult":
            return cls(dt=meta["dt"], positions=arrays["positions"], curve=arrays["curve"].to_dict())

and adds its module to :data:`RESULT_MODULES`, so that ``load_result`` of a
file finds its kind without the caller importing the module first. A change of
what is stored raises ``version``; ``from_record`` receives the file's version
and reads the older ones. A file of a newer version than registered is refused.
A type whose module cannot hold the methods registers with functions:
``register_result(Cls, kind=..., to_record=f, from_record=g)``. ``legacy``
reads files written before this format (no header): it gets the open archive
and returns the result, or None when the layout is not its own.
"""

from __future__ import annotations

import importlib
import io
import json
import os
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .files import atomic_write
from .table import Table

#: Name of the header array in a result file.
HEADER_KEY = "__poregas_result__"

#: The ``format`` field of the header.
FORMAT = "poregas-result"

#: Modules that register result kinds; ``load_result`` imports them before looking a kind up.
RESULT_MODULES = (
    "poregas.network.network",
    "poregas.drainage.result",
    "poregas.levelset.result",
    "poregas.io.packing_result",
    "poregas.dem.simulation",
    "poregas.coupled.result",
    "poregas.dem.fluid_dem",
)

ToRecord = Callable[[Any], tuple[Mapping[str, Any], Mapping[str, Any]]]
FromRecord = Callable[[dict, dict, int], Any]
Legacy = Callable[[Any], Any]


class ResultFileError(ValueError):
    """A file that is not a poregas result, is of another kind than asked, or of a newer format version."""


@dataclass(frozen=True)
class ResultKind:
    """A registered result type: its kind name, class, format version and converters."""

    name: str
    cls: type
    version: int
    to_record: ToRecord
    from_record: FromRecord
    legacy: Legacy | None = None


_KINDS: dict[str, ResultKind] = {}


def register_result(cls: type | None = None, *, kind: str, version: int = 1, to_record: ToRecord | None = None,
                    from_record: FromRecord | None = None, legacy: Legacy | None = None):
    """Register a result type under ``kind`` (usable as a class decorator).

    Parameters
    ----------
    cls : type, optional
        The result class; omitted when used as ``@register_result(kind=...)``.
    kind : str
        The name stored in the file header (``"network"``, ``"drainage"``, ...).
    version : int
        Format version written (>= 1); files of a higher version are refused.
    to_record : callable, optional
        ``result -> (meta, arrays)``: JSON-able metadata and name -> ndarray or
        :class:`~poregas.io.table.Table`. Default: the class's ``to_record`` method.
    from_record : callable, optional
        ``(meta, arrays, version) -> result``. Default: the class's ``from_record`` classmethod.
    legacy : callable, optional
        ``npz -> result | None``: reads a file of the layout before this format.
        Default: the class's ``from_legacy`` classmethod, if any.

    Returns
    -------
    type or decorator
        ``cls`` (unchanged), or a decorator that registers and returns its class.
    """
    if cls is None:
        return lambda c: register_result(c, kind=kind, version=version, to_record=to_record,
                                         from_record=from_record, legacy=legacy)
    if not isinstance(kind, str) or not kind or "/" in kind:
        raise ValueError(f"register_result: kind must be a non-empty name without '/', got {kind!r}")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ValueError(f"register_result: version must be an integer >= 1, got {version!r}")
    to_record = to_record or getattr(cls, "to_record", None)
    from_record = from_record or getattr(cls, "from_record", None)
    legacy = legacy or getattr(cls, "from_legacy", None)
    if to_record is None or from_record is None:
        raise TypeError(f"register_result: {cls.__name__} needs to_record and from_record (methods or arguments)")
    old = _KINDS.get(kind)
    if old is not None and old.cls.__qualname__ != cls.__qualname__:
        raise ValueError(f"register_result: kind {kind!r} is already {old.cls.__qualname__}'s")
    for other in _KINDS.values():
        if other.cls is cls and other.name != kind:
            raise ValueError(f"register_result: {cls.__name__} is already registered as {other.name!r}")
    _KINDS[kind] = ResultKind(kind, cls, version, to_record, from_record, legacy)
    return cls


def _import_builtin() -> None:
    for name in RESULT_MODULES:
        importlib.import_module(name)


def registered_kinds() -> dict[str, type]:
    """Kind name -> class, for every registered result type (the built-in ones imported first)."""
    _import_builtin()
    return {k: v.cls for k, v in _KINDS.items()}


def _entry_of_type(obj: Any) -> ResultKind:
    for attempt in range(2):
        for klass in type(obj).__mro__:
            for entry in _KINDS.values():
                if entry.cls is klass:
                    return entry
        _import_builtin()  # Packing registers in a module of its own
    known = ", ".join(f"{e.cls.__name__} ({k})" for k, e in sorted(_KINDS.items()))
    raise TypeError(f"save_result: {type(obj).__name__} is not a registered result type (registered: {known})")


def _entry_of_kind(kind: str | type) -> ResultKind:
    _import_builtin()
    if isinstance(kind, type):
        for entry in _KINDS.values():
            if entry.cls is kind:
                return entry
        raise TypeError(f"load_result: {kind.__name__} is not a registered result type")
    if kind not in _KINDS:
        raise ValueError(f"load_result: unknown result kind {kind!r} (known: {', '.join(sorted(_KINDS))})")
    return _KINDS[kind]


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON metadata")


def _flatten(kind: str, arrays: Mapping[str, Any]) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
    """The archive members of a record's arrays and tables, and the tables' column order and types."""
    out: dict[str, np.ndarray] = {}
    tables: dict[str, dict] = {}
    for name, value in arrays.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"save_result: {kind}: array names must be non-empty str, got {name!r}")
        if isinstance(value, Table):
            tables[name] = {"columns": list(value.columns), "types": [value.types[c] for c in value.columns]}
            for col in value.columns:
                out[f"table/{name}/{col}"] = value[col]
            continue
        arr = np.asarray(value)
        if arr.dtype.kind == "O":
            raise TypeError(f"save_result: {kind}: array {name!r} holds Python objects (store a Table or typed array)")
        out[f"array/{name}"] = arr
    return out, tables


def save_result(result: Any, path: str | os.PathLike) -> Path:
    """Write a registered result to one ``.npz`` result file, atomically.

    Parameters
    ----------
    result : a registered result type
        ``PoreNetwork``, ``DrainageResult``, ``PQSResult``, ``Packing``, ... (:func:`registered_kinds`).
    path : path-like
        Destination (its folder is created if missing); conventionally ``*.npz``.

    Returns
    -------
    Path

    Cost: the arrays' size compressed in memory once (zlib), then one write.
    """
    from .. import __version__

    entry = _entry_of_type(result)
    meta, arrays = entry.to_record(result)
    members, tables = _flatten(entry.name, arrays)
    header = {"format": FORMAT, "kind": entry.name, "version": entry.version, "poregas": __version__,
              "meta": dict(meta), "tables": tables}
    try:
        text = json.dumps(header, default=_json_default)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"save_result: {entry.name}: metadata is not JSON ({exc})") from None
    buf = io.BytesIO()
    np.savez_compressed(buf, **{HEADER_KEY: np.array(text)}, **members)
    return atomic_write(path, buf.getvalue())


def _read_header(z, path: Path) -> dict:
    try:
        header = json.loads(str(z[HEADER_KEY]))
    except (ValueError, TypeError) as exc:
        raise ResultFileError(f"{path}: not a poregas result file (unreadable header: {exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT or not isinstance(header.get("kind"), str):
        raise ResultFileError(f"{path}: not a poregas result file (header is not {FORMAT!r})")
    return header


def _unflatten(z, header: dict) -> dict[str, Any]:
    arrays: dict[str, Any] = {n[6:]: z[n] for n in z.files if n.startswith("array/")}
    for name, spec in header.get("tables", {}).items():
        cols = {c: z[f"table/{name}/{c}"] for c in spec["columns"]}
        arrays[name] = Table(cols, dict(zip(spec["columns"], spec["types"])))
    return arrays


def load_result(path: str | os.PathLike, kind: str | type | None = None) -> Any:
    """Read a result file written by :func:`save_result` (or by a type's earlier ``save``).

    Parameters
    ----------
    path : path-like
    kind : str or type, optional
        The kind (``"network"``) or class (``PoreNetwork``) expected; a file of
        another kind is refused. Default: whatever the file holds.

    Returns
    -------
    The result, of the registered class of the file's kind.

    Raises
    ------
    ResultFileError
        One line naming the file: missing, not a poregas result, of another
        kind than ``kind``, or of a newer format version than this poregas reads.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from poregas.packing import Packing
    >>> pack = Packing(np.array([[1.0, 1.0], [3.0, 1.5]]), np.array([0.9, 0.8]), box=(5.0, 4.0))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = save_result(pack, f"{tmp}/pack.npz")
    ...     back = load_result(path, "packing")
    ...     try:
    ...         load_result(path, "network")
    ...     except ResultFileError as exc:
    ...         print(str(exc).split(": ", 1)[1])
    a poregas 'packing' result, not 'network'
    >>> np.array_equal(back.centers, pack.centers), back.summary()["box_x"]
    (True, 5.0)
    """
    from .. import __version__

    path = Path(path)
    want = None if kind is None else _entry_of_kind(kind)
    if not path.is_file():
        raise ResultFileError(f"{path}: no such file")
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        raise ResultFileError(f"{path}: not a poregas result file (not an .npz archive)") from None
    if not isinstance(z, np.lib.npyio.NpzFile):
        raise ResultFileError(f"{path}: not a poregas result file (a single .npy array, not an .npz archive)")
    with z:
        if HEADER_KEY not in z.files:
            return _load_legacy(z, path, want)
        header = _read_header(z, path)
        name, version = header["kind"], header.get("version")
        if want is not None and name != want.name:
            raise ResultFileError(f"{path}: a poregas {name!r} result, not {want.name!r}")
        _import_builtin()
        if name not in _KINDS:
            raise ResultFileError(f"{path}: a poregas {name!r} result, a kind this poregas {__version__} does not "
                                  f"know (known: {', '.join(sorted(_KINDS))})")
        entry = _KINDS[name]
        if not isinstance(version, int) or version > entry.version:
            raise ResultFileError(f"{path}: a {name!r} result of format version {version}; this poregas "
                                  f"{__version__} reads up to version {entry.version} (upgrade poregas)")
        return entry.from_record(dict(header.get("meta", {})), _unflatten(z, header), version)


def _load_legacy(z, path: Path, want: ResultKind | None) -> Any:
    """A file of the layout before this format: the asked kind's reader, or the first that knows it."""
    _import_builtin()
    entries = [want] if want is not None else list(_KINDS.values())
    for entry in entries:
        if entry.legacy is None:
            continue
        try:
            out = entry.legacy(z)
        except (KeyError, ValueError, TypeError) as exc:
            raise ResultFileError(f"{path}: an older {entry.name!r} file that cannot be read ({exc})") from None
        if out is not None:
            return out
    what = f"a {want.name!r} result" if want is not None else "a poregas result file"
    raise ResultFileError(f"{path}: not {what} (no {HEADER_KEY} header, nor an older layout of it)")
