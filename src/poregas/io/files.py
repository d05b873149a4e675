"""Atomic result files: a crash mid-write never leaves a half-written output."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np


def _umask() -> int:
    """The process's file-creation mask, read without changing it where the OS allows."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)  # no way to read it without setting it elsewhere
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename).

    The file gets the mode a plain ``open(path, "w")`` would give it (0666 less the
    umask), so collaborators can read results wherever the umask lets them.

    Parameters
    ----------
    path : path-like
        Destination; its folder is created if missing.
    data : str or bytes
        Content. Text is written as UTF-8.

    Returns
    -------
    Path
        The destination path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _jsonable(obj, digits: int | None):
    from .table import Table  # table.py imports this module

    if isinstance(obj, Table):
        obj = obj.to_dict()
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v, digits) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), digits)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        if not np.isfinite(obj):
            return None  # JSON has no NaN/inf: write null
        if digits is not None:
            return float(f"{obj:.{digits}g}")
    return obj


def write_json(path: str | os.PathLike, obj: Mapping, digits: int | None = 12) -> Path:
    """Write a mapping as indented JSON, atomically.

    Numpy values become plain Python (a :class:`~poregas.io.table.Table` a mapping
    of column lists) and NaN/inf become null. Floats are rounded to
    ``digits`` significant digits (default 12), so that round-off such as
    ``6.050000000000001`` reads ``6.05``; pass ``digits=None`` to keep every bit
    (state that must round-trip exactly).
    """
    return atomic_write(path, json.dumps(_jsonable(obj, digits), indent=2) + "\n")


def write_csv(path: str | os.PathLike, columns: Mapping[str, np.ndarray], float_format: str = "%.10g") -> Path:
    """Write equal-length columns as CSV with a header line, atomically.

    Parameters
    ----------
    path : path-like
    columns : mapping of name -> 1-D array, or a :class:`~poregas.io.table.Table`
        Written in mapping order.
    float_format : str
        printf-style format for floating-point values.
    """
    names = list(columns)
    cols = [np.asarray(columns[k]) for k in names]
    n = {c.shape[0] for c in cols}
    if len(n) > 1:
        raise ValueError(f"write_csv: columns differ in length: { {k: c.shape[0] for k, c in zip(names, cols)} }")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    fmt = [
        (lambda v: float_format % v) if np.issubdtype(c.dtype, np.floating) else str
        for c in cols
    ]
    for row in zip(*cols):
        w.writerow([f(v) for f, v in zip(fmt, row)])
    return atomic_write(path, buf.getvalue())


def read_csv(path: str | os.PathLike, types: Mapping | None = None):
    """Read a CSV file into a :class:`poregas.io.table.Table` of typed columns (:func:`poregas.io.table.read_csv`)."""
    from .table import read_csv as typed_read_csv

    return typed_read_csv(path, types)
