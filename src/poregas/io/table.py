"""``Table``: a curve as named, equal-length, typed columns; its CSV form.

A table is what every model records per step (a drainage curve, the PQS
rows, the DEM's time series): an ordered set of 1-D numpy arrays of one
length, each of a declared type, ``float64``, ``int64``, ``bool`` or ``str``
(never an object array that callers must convert). It reads like a mapping of
column name to array (``table["sw"]``, ``for name in table``, ``table.items()``)
and, like a pandas DataFrame, ``len(table)`` is its number of rows.

CSV: :meth:`Table.write_csv` writes the format of :func:`poregas.io.files.write_csv`
(floats ``%.10g``, everything else ``str``; booleans ``True``/``False``) and
:func:`read_csv` reads it back with typed columns.
"""

from __future__ import annotations

import csv
import numbers
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .files import write_csv as _write_csv

#: The column types a table holds, by name, with their numpy dtypes (``str`` is unicode of any width).
COLUMN_TYPES = {"float64": np.float64, "int64": np.int64, "bool": np.bool_, "str": np.str_}

_ALIASES = {
    float: "float64", int: "int64", bool: "bool", str: "str",
    np.float64: "float64", np.int64: "int64", np.bool_: "bool", np.str_: "str",
    "float": "float64", "int": "int64", "float64": "float64", "int64": "int64", "bool": "bool", "str": "str",
}

_INTEGER = re.compile(r"[+-]?[0-9]+")


def column_type(kind: Any, name: str = "column") -> str:
    """The canonical name (``"float64"``, ``"int64"``, ``"bool"``, ``"str"``) of a column type.

    Accepts those names, ``float``/``int``/``bool``/``str`` and their numpy
    scalar types or dtypes (``np.float64``, ``np.dtype("int64")``, any unicode dtype).

    Raises
    ------
    TypeError
        One line naming ``name`` and the allowed types.
    """
    if isinstance(kind, np.dtype):
        kind = "str" if kind.kind == "U" else kind.type
    try:
        out = _ALIASES.get(kind)
    except TypeError:  # unhashable
        out = None
    if out is None:
        raise TypeError(f"column {name!r}: type must be one of float64, int64, bool, str, got {kind!r}")
    return out


def _kind_of_values(values: Sequence[Any]) -> str | None:
    """The column type of a sequence of Python/numpy scalars, or None if they share none."""
    if all(isinstance(v, (bool, np.bool_)) for v in values):
        return "bool"
    if any(isinstance(v, (bool, np.bool_)) for v in values):
        return None
    if all(isinstance(v, numbers.Integral) for v in values):
        return "int64"
    if all(isinstance(v, numbers.Real) for v in values):
        return "float64"
    if all(isinstance(v, str) for v in values):
        return "str"
    return None


def _inferred_type(arr: np.ndarray, name: str) -> str:
    """The column type of an array of no declared type (objects: from their values)."""
    k = arr.dtype.kind
    if k == "b":
        return "bool"
    if k in "iu":
        return "int64"
    if k == "f":
        return "float64"
    if k == "U":
        return "str"
    if k == "O":
        if arr.size == 0:
            return "float64"
        kind = _kind_of_values(arr.tolist())
        if kind is not None:
            return kind
        kinds = sorted({type(v).__name__ for v in arr.tolist()})
        raise TypeError(f"column {name!r}: values of mixed or unsupported types ({', '.join(kinds)}); "
                        "a column holds float64, int64, bool or str")
    raise TypeError(f"column {name!r}: dtype {arr.dtype} is not a column type (float64, int64, bool, str)")


def _convert(values: Any, kind: str | None, name: str) -> np.ndarray:
    """``values`` as a 1-D array of column type ``kind`` (inferred when None); one-line errors naming ``name``."""
    arr = values if isinstance(values, np.ndarray) else np.asarray(values)
    if arr.ndim != 1:
        raise ValueError(f"column {name!r} must be 1-D, got shape {arr.shape}")
    kind = _inferred_type(arr, name) if kind is None else kind
    k = arr.dtype.kind
    if arr.size == 0 and arr.dtype.type is not COLUMN_TYPES[kind]:
        return np.zeros(0, COLUMN_TYPES[kind] if kind != "str" else "U1")
    bad = f"column {name!r}: declared {kind}, got {'values of dtype ' + str(arr.dtype) if k != 'O' else 'objects'}"
    if k == "O" and arr.size:
        have = _kind_of_values(arr.tolist())
        ok = {"float64": ("float64", "int64"), "int64": ("int64",), "bool": ("bool",), "str": ("str",)}[kind]
        if have not in ok:
            raise TypeError(bad)
        return np.array(arr.tolist(), dtype=COLUMN_TYPES[kind] if kind != "str" else str)
    if kind == "float64":
        if k not in "fiuO":
            raise TypeError(bad)
        return arr.astype(np.float64, copy=False)
    if kind == "int64":
        if k in "iuO":
            if k == "u" and arr.size and arr.max() > np.iinfo(np.int64).max:
                raise ValueError(f"column {name!r}: values beyond int64")
            return arr.astype(np.int64, copy=False)
        if k == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
            return arr.astype(np.int64)
        raise TypeError(bad + (" (not all whole numbers)" if k == "f" else ""))
    if kind == "bool":
        if k in "bO":
            return arr.astype(np.bool_, copy=False)
        if k in "iu" and np.all((arr == 0) | (arr == 1)):
            return arr.astype(np.bool_)
        raise TypeError(bad)
    if k not in "UO":
        raise TypeError(bad)
    return arr.astype(str, copy=False)


def _scalar(value: Any, kind: str, name: str) -> Any:
    """One appended value checked against its column type (returned unchanged)."""
    ok = {
        "float64": isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)),
        "int64": isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)),
        "bool": isinstance(value, (bool, np.bool_)),
        "str": isinstance(value, str),
    }[kind]
    if not ok:
        raise TypeError(f"column {name!r}: declared {kind}, got {value!r} ({type(value).__name__})")
    return value


class Table:
    """Named 1-D columns of one length, each float64, int64, bool or str.

    Parameters
    ----------
    columns : mapping of str -> array-like, optional
        The columns, in order. Arrays of the right dtype are kept without a copy.
    types : mapping of str -> type, optional
        Declared types (:func:`column_type`) for some or all columns; the others
        are inferred from their arrays (object arrays from their values). With
        no ``columns``, ``types`` declares empty columns to :meth:`append` to.

    Raises
    ------
    ValueError, TypeError
        One line naming the column: lengths differ, not 1-D, values that do not
        fit the declared type, a type named for a column that is not given.

    Examples
    --------
    >>> t = Table(types={"step": int, "sw": float, "event": str})
    >>> t.append({"step": 0, "sw": 1.0, "event": ""})
    >>> t.append({"step": 1, "sw": 0.75, "event": "haines"})
    >>> len(t), t.columns, t.types["step"]
    (2, ('step', 'sw', 'event'), 'int64')
    >>> t["sw"].tolist()
    [1.0, 0.75]
    """

    def __init__(self, columns: Mapping[str, Any] | None = None, types: Mapping[str, Any] | None = None) -> None:
        columns = {} if columns is None else columns
        types = {} if types is None else dict(types)
        if not isinstance(columns, (Mapping, Table)):
            raise TypeError(f"Table: columns must be a mapping of name -> 1-D array, got {type(columns).__name__}")
        declared = {str(k): column_type(v, str(k)) for k, v in types.items()}
        self._data: dict[str, np.ndarray] = {}
        self._types: dict[str, str] = {}
        self._pending: list[tuple] = []
        for name in columns:
            if not isinstance(name, str):
                raise TypeError(f"Table: column names must be str, got {name!r}")
            arr = _convert(columns[name], declared.get(name), name)
            self._data[name] = arr
            self._types[name] = declared.get(name) or _inferred_type(arr, name)
        if columns:
            extra = [k for k in declared if k not in self._data]
            if extra:
                raise ValueError(f"Table: types names column {extra[0]!r}, which is not among the columns "
                                 f"({', '.join(self._data)})")
        else:
            for name, kind in declared.items():
                self._data[name] = np.zeros(0, COLUMN_TYPES[kind] if kind != "str" else "U1")
                self._types[name] = kind
        lengths = {k: v.shape[0] for k, v in self._data.items()}
        if len(set(lengths.values())) > 1:
            first = next(iter(lengths))
            odd = next(k for k, n in lengths.items() if n != lengths[first])
            raise ValueError(f"Table: column {odd!r} has {lengths[odd]} rows, column {first!r} has {lengths[first]}")

    # ------------------------------------------------------------ building row by row
    def append(self, row: Mapping[str, Any]) -> None:
        """Add one row (a mapping with exactly the table's columns); O(1), the arrays are joined when next read.

        About 20 us a row of three columns (10^5 rows in 2 s, measured on a loaded 2-core machine).

        An empty table with no columns takes its columns, in the row's order, and
        their types from the first row.
        """
        if not isinstance(row, Mapping):
            raise TypeError(f"Table.append: a row is a mapping of column -> value, got {type(row).__name__}")
        if not self._types:
            for name, value in row.items():
                kind = _kind_of_values([value])
                if kind is None:
                    raise TypeError(f"column {name!r}: {value!r} ({type(value).__name__}) "
                                    "is not float, int, bool or str")
                self._types[str(name)] = kind
                self._data[str(name)] = np.zeros(0, COLUMN_TYPES[kind] if kind != "str" else "U1")
        missing = [k for k in self._types if k not in row]
        if missing:
            raise ValueError(f"Table.append: the row has no column {missing[0]!r}")
        extra = [k for k in row if k not in self._types]
        if extra:
            raise ValueError(f"Table.append: the row has column {extra[0]!r}, which the table has not "
                             f"({', '.join(self._types)})")
        self._pending.append(tuple(_scalar(row[k], t, k) for k, t in self._types.items()))

    def _flush(self) -> None:
        if not self._pending:
            return
        rows, self._pending = self._pending, []
        for j, (name, kind) in enumerate(self._types.items()):
            new = np.array([r[j] for r in rows], dtype=COLUMN_TYPES[kind] if kind != "str" else str)
            self._data[name] = np.concatenate([self._data[name], new]) if self._data[name].size else new

    def rows(self) -> list[dict[str, Any]]:
        """The rows as dicts of plain Python scalars, in order. O(rows x columns)."""
        self._flush()
        names = list(self._data)
        cols = [self._data[k].tolist() for k in names]
        return [dict(zip(names, vals)) for vals in zip(*cols)]

    # ------------------------------------------------------------ mapping-like access
    @property
    def columns(self) -> tuple[str, ...]:
        """Column names, in order."""
        return tuple(self._types)

    @property
    def types(self) -> dict[str, str]:
        """Column name -> its type (``"float64"``, ``"int64"``, ``"bool"`` or ``"str"``)."""
        return dict(self._types)

    def __len__(self) -> int:
        """Number of rows (as in pandas; ``len(table.columns)`` counts the columns)."""
        self._flush()
        return int(next(iter(self._data.values())).shape[0]) if self._data else 0

    def __getitem__(self, name: str) -> np.ndarray:
        self._flush()
        try:
            return self._data[name]
        except KeyError:
            raise KeyError(f"Table has no column {name!r} (columns: {', '.join(self._data) or 'none'})") from None

    def __setitem__(self, name: str, values: Any) -> None:
        """Add or replace a column (its declared type kept when replacing); its length must be the table's."""
        if not isinstance(name, str):
            raise TypeError(f"Table: column names must be str, got {name!r}")
        self._flush()
        arr = _convert(values, self._types.get(name), name)
        others = [k for k in self._data if k != name]
        if others and arr.shape[0] != len(self):
            raise ValueError(f"Table: column {name!r} has {arr.shape[0]} rows, the table has {len(self)}")
        self._types[name] = self._types.get(name) or _inferred_type(arr, name)
        self._data[name] = arr

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __contains__(self, name: object) -> bool:
        return name in self._types

    def keys(self):
        """Column names (as ``dict.keys``)."""
        self._flush()
        return self._data.keys()

    def values(self):
        """Column arrays, in order."""
        self._flush()
        return self._data.values()

    def items(self):
        """(name, array) pairs, in order."""
        self._flush()
        return self._data.items()

    def get(self, name: str, default: Any = None) -> Any:
        """The column ``name``, or ``default``."""
        return self[name] if name in self._types else default

    def __eq__(self, other: object) -> bool:
        """Same columns in the same order, same types, same values (NaN equal to NaN)."""
        if not isinstance(other, Table):
            return NotImplemented
        if self.types != other.types or self.columns != other.columns:
            return False
        return all(np.array_equal(self[k], other[k], equal_nan=self._types[k] == "float64") for k in self.columns)

    __hash__ = None  # mutable

    def __repr__(self) -> str:
        cols = ", ".join(f"{k} {t}" for k, t in self._types.items())
        return f"Table({len(self)} rows: {cols})"

    # ------------------------------------------------------------ conversions
    def to_dict(self) -> dict[str, np.ndarray]:
        """Column name -> array (the table's arrays, not copies), in order."""
        self._flush()
        return dict(self._data)

    @classmethod
    def from_dict(cls, columns: Mapping[str, Any], types: Mapping[str, Any] | None = None) -> Table:
        """A table of ``columns`` (as the constructor)."""
        return cls(columns, types)

    def write_csv(self, path: str | os.PathLike, float_format: str = "%.10g") -> Path:
        """Write the table as CSV with a header line, atomically (:func:`poregas.io.files.write_csv`'s format).

        Floats use ``float_format`` (default ``%.10g``; ``%.17g`` round-trips
        every bit), booleans ``True``/``False``, integers and text as ``str``.
        """
        return _write_csv(path, self, float_format)

    @classmethod
    def read_csv(cls, path: str | os.PathLike, types: Mapping[str, Any] | None = None) -> Table:
        """Read a CSV file into a table (:func:`read_csv`)."""
        return read_csv(path, types)


def _parse(texts: list[str], kind: str, name: str, path, lines: list[int]) -> np.ndarray:
    """The strings of one column as type ``kind``; a one-line error naming file, line and column."""
    def fail(i: int):
        raise ValueError(f"{path}:{lines[i]}: column {name!r}: {texts[i]!r} is not {kind}")

    if kind == "str":
        return np.array(texts, dtype=str) if texts else np.zeros(0, "U1")
    if kind == "bool":
        out = np.zeros(len(texts), bool)
        for i, v in enumerate(texts):
            low = v.strip().lower()
            if low in ("true", "1"):
                out[i] = True
            elif low not in ("false", "0"):
                fail(i)
        return out
    if kind == "int64":
        out = np.zeros(len(texts), np.int64)
        for i, v in enumerate(texts):
            if not _INTEGER.fullmatch(v.strip()):
                fail(i)
            try:
                out[i] = int(v)
            except OverflowError:
                raise ValueError(f"{path}:{lines[i]}: column {name!r}: {v!r} is beyond int64") from None
        return out
    out = _floats(texts)
    if out is None:
        for i, v in enumerate(texts):
            if _floats([v]) is None:
                fail(i)
    return out


def _floats(texts: list[str]) -> np.ndarray | None:
    """The strings as float64 (``nan``, ``inf`` included; no digit separators ``_``), or None if one is not a float."""
    if "_" in "".join(texts):
        return None
    try:
        return np.array([float(v) for v in texts], dtype=np.float64)
    except ValueError:
        return None


def _infer(texts: list[str]) -> tuple[str, np.ndarray | None]:
    """Column type of CSV strings, int64 (integer literals), float64, bool (true/false) or str (empty: float64),
    and the parsed values where inferring made them (else None)."""
    if not texts:
        return "float64", None
    if all(_INTEGER.fullmatch(v.strip()) for v in texts):
        try:
            return "int64", np.array([int(v) for v in texts], np.int64)
        except OverflowError:
            pass
    values = _floats(texts)
    if values is not None:
        return "float64", values
    if all(v.strip().lower() in ("true", "false") for v in texts):
        return "bool", None
    return "str", None


def _read_rows(path: Path) -> tuple[list[str], list[list[str]], list[int]]:
    """Header, non-blank rows and their line numbers; one-line errors for an empty or ragged file."""
    with open(path, newline="", encoding="utf-8-sig") as fh:
        reader = csv.reader(fh)
        try:
            header = next(reader)
        except StopIteration:
            raise ValueError(f"{path}: empty CSV file (no header line)") from None
        body: list[list[str]] = []
        lines: list[int] = []
        for row in reader:
            if not row:
                continue
            if len(row) != len(header):
                raise ValueError(f"{path}:{reader.line_num}: {len(row)} fields, the header has {len(header)}")
            body.append(row)
            lines.append(reader.line_num)
    return header, body, lines


def read_csv(path: str | os.PathLike, types: Mapping[str, Any] | None = None) -> Table:
    """Read a CSV file with a header line into a :class:`Table` of typed columns.

    Parameters
    ----------
    path : path-like
        UTF-8 text (a byte-order mark is accepted), one header line of column names.
    types : mapping of str -> type, optional
        Declared types for some or all columns (:func:`column_type`; a bool
        column reads ``true``/``false`` in any case, or 1/0). The others are
        inferred: int64 if every value is an integer literal, float64 if every
        value parses as a float (``nan``, ``inf`` included), bool if every value
        is ``true``/``false`` (any case), else str; a column with no rows is
        float64.

    Returns
    -------
    Table

    Raises
    ------
    ValueError
        One line naming the file and line: an empty file, a row whose field
        count is not the header's, a value that is not of its declared type, a
        repeated column name, a type declared for a column the file lacks.

    Cost: O(cells), in Python: 3-7 s a million cells (10^5 rows of 10 columns, measured on a loaded 2-core machine).
    """
    path = Path(path)
    try:
        header, body, lines = _read_rows(path)
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start}); a CSV file is UTF-8") from None
    except csv.Error as exc:
        raise ValueError(f"{path}: not a CSV file ({exc})") from None
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise ValueError(f"{path}:1: column {name!r} appears twice in the header")
        seen.add(name)
    declared = {} if types is None else {str(k): column_type(v, str(k)) for k, v in types.items()}
    unknown = [k for k in declared if k not in seen]
    if unknown:
        raise ValueError(f"{path}: types names column {unknown[0]!r}, which the file has not ({', '.join(header)})")
    cols: dict[str, np.ndarray] = {}
    kinds: dict[str, str] = {}
    for j, name in enumerate(header):
        texts = [r[j] for r in body]
        kind, values = (declared[name], None) if name in declared else _infer(texts)
        kinds[name] = kind
        cols[name] = values if values is not None else _parse(texts, kind, name, path, lines)
    return Table(cols, kinds)
