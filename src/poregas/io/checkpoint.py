"""Checkpoints of long computations (PQS curvature loop, DEM time loop, sweeps): resume only the run that wrote them.

A run is identified by :func:`run_identity`, a sha256 over the canonical JSON
of its parameters, the bytes, dtype and shape of its input arrays and the
poregas version. A :class:`Checkpointer` keeps, in one folder:

* ``checkpoint.npz``: the current state (JSON-able ``state`` and named
  arrays), the identity and the list of snapshot files already written,
  replaced atomically after each finished unit of work;
* ``snapshots/<name>.npz``: arrays kept along the way (e.g. ``phi`` at chosen
  steps), each written once when taken and never rewritten, so the cost of a
  checkpoint does not grow with the number of snapshots.

A checkpoint with another identity is refused with :class:`CheckpointMismatch`,
whose message names the folder to delete and the option that picks another one.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .files import atomic_write

__all__ = ["CheckpointMismatch", "Checkpointer", "canonical_json", "run_identity"]

_STATE_KEY = "__checkpoint__"
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


class CheckpointMismatch(ValueError):
    """The checkpoint folder holds the checkpoint of another run.

    Attributes
    ----------
    folder : Path
        The checkpoint folder.
    option : str
        The option that chooses the folder, named in the message (``checkpoint_dir``
        in the Python API; a command passes e.g. ``--out DIR``).
    """

    def __init__(self, folder: Path, option: str = "checkpoint_dir") -> None:
        self.folder = Path(folder)
        self.option = option
        super().__init__(self.message(option))

    def message(self, option: str) -> str:
        """The one-line explanation naming ``option`` as the way to choose another folder."""
        return (f"the checkpoint in {self.folder} belongs to another run (different input, parameters or poregas "
                f"version); use another {option} or delete {self.folder}")


def _canonical(obj):
    """``obj`` as plain JSON types, floats exact (non-finite ones as strings)."""
    if isinstance(obj, Mapping):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        raise TypeError("run_identity: pass arrays in `arrays`, not in `params`")
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)  # 'nan', 'inf', '-inf'
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"run_identity: parameter value {obj!r} of type {type(obj).__name__} is not JSON-able")


def canonical_json(obj) -> str:
    """Canonical JSON text of ``obj``: sorted keys, no spaces, floats by their exact ``repr``.

    Examples
    --------
    >>> canonical_json({"b": 1.5, "a": (1, None)})
    '{"a":[1,null],"b":1.5}'
    """
    return json.dumps(_canonical(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def _poregas_version() -> str:
    from .. import __version__

    return __version__


def run_identity(params: Mapping, arrays: Mapping[str, np.ndarray | None] | None = None, *,
                 version: str | None = None) -> str:
    """The sha256 (hex) that identifies a run: parameters, input arrays and poregas version.

    Parameters
    ----------
    params : mapping
        JSON-able parameters (numbers, strings, None, lists, nested mappings).
    arrays : mapping of str -> ndarray or None, optional
        Input arrays; each contributes its name, dtype (with byte order), shape
        and raw bytes in C order. ``None`` entries are recorded as absent.
    version : str, optional
        Package version; default ``poregas.__version__``.

    Returns
    -------
    str
        64 hex digits. Cost: one pass over the arrays' bytes (sha256, about 1 GB/s).

    Examples
    --------
    >>> a = np.arange(4.0)
    >>> run_identity({"dx": 0.1}, {"psi": a}) == run_identity({"dx": 0.1}, {"psi": a[::-1].copy()})
    False
    """
    arrays = dict(arrays or {})
    meta = {}
    for name in sorted(arrays):
        a = arrays[name]
        meta[name] = None if a is None else {"dtype": np.asarray(a).dtype.str, "shape": list(np.shape(a))}
    head = {"params": params, "arrays": meta, "version": _poregas_version() if version is None else str(version)}
    h = hashlib.sha256(canonical_json(head).encode("utf-8"))
    for name in sorted(arrays):
        if arrays[name] is not None:
            h.update(name.encode("utf-8") + b"\0")
            h.update(np.ascontiguousarray(arrays[name]).tobytes())
    return h.hexdigest()


class Checkpointer:
    """Save and resume the state of one run in ``folder``, keyed by its identity.

    Parameters
    ----------
    folder : path-like
        The run's checkpoint folder (created on the first save).
    identity : str
        :func:`run_identity` of the run.
    option : str
        The option that chooses ``folder``, named when a checkpoint is refused.

    Examples
    --------
    >>> import tempfile
    >>> ck = Checkpointer(tempfile.mkdtemp(), run_identity({"n": 3}))
    >>> ck.load() is None
    True
    >>> ck.add_snapshot("step_0001", {"x": np.zeros(2)})
    >>> path = ck.save({"step": 1}, {"x": np.ones(2)})
    >>> state, arrays = ck.load()
    >>> state, arrays["x"].tolist(), ck.snapshot_names
    ({'step': 1}, [1.0, 1.0], ['step_0001'])
    """

    def __init__(self, folder: str | os.PathLike, identity: str, *, option: str = "checkpoint_dir") -> None:
        self.folder = Path(folder)
        self.identity = str(identity)
        self.option = option
        self.snapshot_names: list[str] = []

    @property
    def path(self) -> Path:
        """The checkpoint file, ``folder/checkpoint.npz``."""
        return self.folder / "checkpoint.npz"

    @property
    def snapshot_dir(self) -> Path:
        """Where snapshots are written, ``folder/snapshots``."""
        return self.folder / "snapshots"

    def exists(self) -> bool:
        """Is there a checkpoint file (of any run) in the folder?"""
        return self.path.is_file()

    def _read_header(self, z) -> dict:
        try:
            head = json.loads(str(z[_STATE_KEY]))
        except (KeyError, ValueError):
            raise CheckpointMismatch(self.folder, self.option) from None
        if not isinstance(head, dict) or head.get("identity") != self.identity:
            raise CheckpointMismatch(self.folder, self.option)
        return head

    def _open(self):
        try:
            return np.load(self.path, allow_pickle=False)
        except (OSError, ValueError):
            raise CheckpointMismatch(self.folder, self.option) from None

    def matches(self) -> bool:
        """True if the folder holds this run's checkpoint, False if it holds none (reads only the header).

        Raises
        ------
        CheckpointMismatch
            If it holds the checkpoint of another run.
        """
        if not self.exists():
            return False
        with self._open() as z:
            self._read_header(z)
        return True

    def load(self) -> tuple[dict, dict[str, np.ndarray]] | None:
        """``(state, arrays)`` of this run's checkpoint, or None if the folder holds none.

        Also restores :attr:`snapshot_names`. Cost: reading the arrays once.

        Raises
        ------
        CheckpointMismatch
            If the checkpoint belongs to another run (or is not a checkpoint).
        ValueError
            If a snapshot file the checkpoint lists is missing.
        """
        if not self.exists():
            return None
        with self._open() as z:
            head = self._read_header(z)
            arrays = {k: z[k].copy() for k in z.files if k != _STATE_KEY}
        names = list(head["snapshots"])
        missing = [n for n in names if not self.snapshot_path(n).is_file()]
        if missing:
            raise ValueError(f"the checkpoint in {self.folder} lists snapshot {self.snapshot_path(missing[0])}, "
                             f"which is missing; delete {self.folder} to start afresh")
        self.snapshot_names = names
        return head["state"], arrays

    def save(self, state: Mapping, arrays: Mapping[str, np.ndarray]) -> Path:
        """Replace the checkpoint with ``state`` (JSON-able, floats kept exactly) and ``arrays``.

        The snapshots already added are listed, not copied. Cost: writing the
        arrays once (uncompressed), atomically.
        """
        if _STATE_KEY in arrays:
            raise ValueError(f"Checkpointer.save: array name {_STATE_KEY!r} is reserved")
        head = {"identity": self.identity, "state": state, "snapshots": list(self.snapshot_names)}
        buf = io.BytesIO()
        np.savez(buf, **{_STATE_KEY: np.array(json.dumps(head))}, **arrays)
        return atomic_write(self.path, buf.getvalue())

    def snapshot_path(self, name: str) -> Path:
        """The file of snapshot ``name``."""
        return self.snapshot_dir / f"{name}.npz"

    def add_snapshot(self, name: str, arrays: Mapping[str, np.ndarray]) -> None:
        """Write snapshot ``name`` (its own file, atomically) and list it in the next :meth:`save`."""
        if not _NAME.match(name):
            raise ValueError(f"Checkpointer: snapshot name {name!r} must be letters, digits, '_', '-' or '.'")
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        atomic_write(self.snapshot_path(name), buf.getvalue())
        if name not in self.snapshot_names:
            self.snapshot_names.append(name)

    def load_snapshot(self, name: str) -> dict[str, np.ndarray]:
        """The arrays of snapshot ``name``."""
        with np.load(self.snapshot_path(name), allow_pickle=False) as z:
            return {k: z[k].copy() for k in z.files}

    def clear(self) -> None:
        """Remove the checkpoint file and every snapshot file in the folder (a fresh start).

        Only files this class writes (``checkpoint.npz``, ``snapshots/*.npz``) are removed.
        """
        self.path.unlink(missing_ok=True)
        if self.snapshot_dir.is_dir():
            for f in self.snapshot_dir.glob("*.npz"):
                f.unlink()
        self.snapshot_names = []
