"""A sweep's TOML file: the command and the lists of values of its options, expanded into runs.

The file names the command and lists values under the command line's own
option names (``-`` or ``_``)::

    [sweep]
    command = "drain"          # pack, network, drain, pqs, "dem triaxial", "dem uniaxial"
    [sweep.grid]
    n = [400, 800]
    distribution = ["normal"]
    std = [0.1, 0.3]
    seed = [1, 2, 3]           # a key every stage has goes to each: pack seed and source seed
    [sweep.grid.drain]         # values for one stage only
    sources = [3]

The runs are the product of the lists, in file order, the last key varying
fastest; a scalar is a list of one value. An option that itself takes several
numbers (``sub_box``, ``radii``) gives one value as a flat list and a sweep of
values as a list of lists. Keys are checked against the real parser of the
command (a typo is refused naming the valid options) and every run's config is
built before any run starts, so a bad value is refused at once, naming the
file, the key and the allowed values. Relative file names (``packing``,
``table``, ``image``) are relative to the sweep file's folder.
"""

from __future__ import annotations

import hashlib
import itertools
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .stages import CHAINS, FILE_OPTIONS, chain_for, make_config, stage_options

__all__ = ["Run", "SweepConfig", "SweepConfigError", "read_sweep_config", "sweep_config"]


class SweepConfigError(ValueError):
    """A sweep file the sweep refuses; the one-line message names the file and the key."""


@dataclass(frozen=True)
class Run:
    """One run of a sweep: its grid values, the options of each stage and its identity.

    Attributes
    ----------
    index : int
        Position in the grid (row order of ``runs.csv``).
    params : dict
        The grid values of this run, by the key as written (``seed``, ``drain.sources``).
    stages : tuple of (str, dict)
        Each stage's name and options (config field names), in order.
    identity : str
        sha256 of the command, every stage's full config (defaults filled) and
        the bytes of its input files (:func:`poregas.io.checkpoint.run_identity`).
    """

    index: int
    params: dict
    stages: tuple
    identity: str

    @property
    def id(self) -> str:
        """The short identity (16 hex digits): the run's folder name under ``runs/``."""
        return self.identity[:16]


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep: its command, grid keys and runs (see the module docstring for the file)."""

    command: str
    keys: tuple[str, ...]
    runs: tuple[Run, ...] = field(repr=False)
    source: str = "<sweep>"


def _fail(where: str, text: str):
    """Raise the one-line error: ``file: text``, or ``file: [table] text`` where ``where`` names a table."""
    raise SweepConfigError(f"{where}{' ' if where.endswith(']') else ': '}{text}")


def _read_toml(path: Path) -> dict:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SweepConfigError(f"{path}: sweep file not found") from None
    except OSError as exc:
        raise SweepConfigError(f"{path}: cannot read it: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SweepConfigError(f"{path}:{line}: not UTF-8 text; a TOML file must be UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepConfigError(f"{path}: not valid TOML: {exc}") from None


def read_sweep_config(path: str | Path) -> SweepConfig:
    """Read and validate a sweep file (see the module docstring); cost: one config per run.

    Raises
    ------
    SweepConfigError
        A missing or invalid file, an unknown table, key or command, a value
        the command refuses; one line naming the file and the key.
    """
    path = Path(path)
    return sweep_config(_read_toml(path), source=str(path), base=path.parent)


def _stage_of_key(where: str, key: str, chain: tuple[str, ...], command: str) -> list[str]:
    """The stages that take option ``key`` (every stage that has it)."""
    name = key.replace("-", "_")
    users = [s for i, s in enumerate(chain) if name in stage_options(s, chained=i > 0)]
    if not users:
        known = sorted({o.replace("_", "-") for i, s in enumerate(chain) for o in stage_options(s, chained=i > 0)})
        extra = f"; tables for one stage: {', '.join(f'[sweep.grid.{s}]' for s in chain)}" if len(chain) > 1 else ""
        _fail(where, f"{key!r} is not an option of poregas {command} (options: {', '.join(known)}{extra})")
    return users


def _values(where: str, key: str, value: Any, takes_list: bool) -> list:
    """The list of values a grid key sweeps over (a scalar, or a flat list of a list option, is one value)."""
    if isinstance(value, dict):
        _fail(where, f"{key!r} must be a value or a list of values, got a table")
    if not isinstance(value, list):
        return [value]
    if takes_list and not any(isinstance(v, list) for v in value):
        return [value]
    if takes_list and not all(isinstance(v, list) for v in value):
        _fail(where, f"{key!r} takes several numbers: give one value as a list of numbers or a sweep as a list "
                     f"of lists, not a mix, got {value!r}")
    if not value:
        _fail(where, f"{key!r} lists no values")
    return value


def _file_digest(where: str, key: str, value: Any, base: Path) -> tuple[Any, str | None]:
    """A file option resolved against ``base`` and the sha256 of its bytes (None if it cannot be read now)."""
    if not isinstance(value, str) or not value:
        return value, None
    p = Path(value)
    if not p.is_absolute():
        p = base / p
    try:
        return str(p), hashlib.sha256(p.read_bytes()).hexdigest()
    except FileNotFoundError:
        _fail(where, f"{key} = {value!r}: file not found ({p})")
    except OSError as exc:
        _fail(where, f"{key} = {value!r}: cannot read {p} ({exc.strerror or exc})")


def sweep_config(table: dict, *, source: str = "<sweep>", base: str | Path = ".") -> SweepConfig:
    """Validate a parsed sweep file (a dict as :mod:`tomllib` gives) and expand its runs.

    Parameters
    ----------
    table : dict
        The whole TOML document.
    source : str
        The file's name, for messages.
    base : path
        Folder against which relative input files are resolved.

    Returns
    -------
    SweepConfig

    Raises
    ------
    SweepConfigError
        As :func:`read_sweep_config`.

    Examples
    --------
    >>> cfg = sweep_config({"sweep": {"command": "pack", "grid": {"n": [100, 200], "seed": [1, 2, 3]}}})
    >>> len(cfg.runs), cfg.runs[1].params
    (6, {'n': 100, 'seed': 2})
    >>> sweep_config({"sweep": {"command": "pack", "grid": {"nn": [100]}}})
    Traceback (most recent call last):
    ...
    poregas.sweep.config.SweepConfigError: <sweep>: [sweep.grid] 'nn' is not an option of poregas pack (options: aspect, basis, dim, distribution, fractions, friction, mean-radius, method, n, porosity, radii, seed, sorting, std, table)
    """
    from ..io.checkpoint import run_identity

    base = Path(base)
    extra = sorted(set(table) - {"sweep"})
    if extra or "sweep" not in table:
        _fail(source, f"a sweep file has one table, [sweep] (with command and [sweep.grid]); "
                      f"{'unknown: ' + ', '.join(extra) if extra else 'it is missing'}")
    sw = table["sweep"]
    unknown = sorted(set(sw) - {"command", "grid"})
    if unknown:
        _fail(f"{source}: [sweep]", f"unknown key {unknown[0]!r} (known: command, grid)")
    command = sw.get("command")
    if command not in CHAINS:
        _fail(f"{source}: [sweep]", f"command = {command!r}: must be one of {', '.join(repr(c) for c in CHAINS)}")
    grid = sw.get("grid", {})
    if not isinstance(grid, dict):
        _fail(f"{source}: [sweep.grid]", "must be a table of option = [values]")
    chain = chain_for(command, [k.replace("-", "_") for k in grid])
    axes: list[tuple[str, list[str], str, list]] = []  # (column, stages, option, values)
    for key, value in grid.items():
        if key in chain and isinstance(value, dict):
            i = chain.index(key)
            opts = stage_options(key, chained=i > 0)
            for sub, v in value.items():
                where = f"{source}: [sweep.grid.{key}]"
                name = sub.replace("-", "_")
                if name not in opts:
                    known = ", ".join(sorted(o.replace("_", "-") for o in opts))
                    _fail(where, f"{sub!r} is not an option of the {key} stage (options: {known})")
                axes.append((f"{key}.{sub}", [key], name, _values(where, sub, v, opts[name])))
            continue
        where = f"{source}: [sweep.grid]"
        users = _stage_of_key(where, key, chain, command)
        name = key.replace("-", "_")
        takes_list = stage_options(users[0], chained=chain.index(users[0]) > 0)[name]
        axes.append((key, users, name, _values(where, key, value, takes_list)))
    columns = [a[0] for a in axes]
    if len(set(columns)) != len(columns):
        _fail(f"{source}: [sweep.grid]", "names an option twice")
    digests: dict[tuple[str, Any], tuple[Any, str | None]] = {}
    runs = []
    for index, combo in enumerate(itertools.product(*(a[3] for a in axes))):
        params = dict(zip(columns, combo))
        stage_opts: dict[str, dict] = {s: {} for s in chain}
        files: dict[str, str | None] = {}
        for (column, users, name, _), value in zip(axes, combo):
            if name in FILE_OPTIONS:
                if (column, value) not in digests:
                    digests[column, value] = _file_digest(f"{source}: [sweep.grid]", column, value, base)
                value, files[column] = digests[column, value]
            for s in users:
                stage_opts[s][name] = value
        configs = {}
        for i, s in enumerate(chain):
            try:
                configs[s] = make_config(s, stage_opts[s], chained=i > 0)
            except (TypeError, ValueError) as exc:
                shown = ", ".join(f"{k} = {v!r}" for k, v in params.items())
                _fail(source, f"run {index} ({shown}): {exc}")
        identity = run_identity({"command": command, "stages": {s: _identity_fields(c) for s, c in configs.items()},
                                 "files": files})
        runs.append(Run(index, params, tuple((s, stage_opts[s]) for s in chain), identity))
    return SweepConfig(command, tuple(columns), tuple(runs), source)


def _identity_fields(config) -> dict:
    """A config's fields for the run's identity: every field but those the sweep sets (paths in its folder)
    and the input files' names (their bytes are hashed instead, so a moved sweep folder keeps its runs)."""
    import dataclasses

    out = {}
    for f in dataclasses.fields(config):
        if f.name in ("checkpoint_dir", "progress") or f.name in FILE_OPTIONS:
            continue
        v = getattr(config, f.name)
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out
