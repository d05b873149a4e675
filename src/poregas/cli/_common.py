"""Shared command-line plumbing: ``--out``, ``--config FILE.toml``, progress, errors."""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np


class UserError(Exception):
    """A problem with the user's input: printed as one clear line, exit code 2."""


def add_common(parser: argparse.ArgumentParser, default_out: str) -> None:
    """Add ``--out`` and ``--config`` to a command's parser."""
    parser.add_argument("--out", default=default_out, help=f"output folder, created if missing (default: {default_out})")
    parser.add_argument("--config", metavar="FILE.toml", help="read options from a TOML file; flags given on the command line win")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no summary")


def _subparser_for(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for tok in argv:
                if tok in action.choices:
                    return action.choices[tok]
    return None


def _read_toml(path: str) -> dict:
    """The table of a TOML file; a missing, unreadable, non-UTF-8 or invalid file is a :class:`UserError`.

    A UTF-8 byte-order mark at the start (as some Windows editors write) is accepted.
    """
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise UserError(f"--config: file not found: {path}") from None
    except OSError as exc:
        raise UserError(f"--config {path}: cannot read it: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise UserError(f"--config {path}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}); "
                        "a TOML file must be UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"--config {path}: not valid TOML: {exc}") from None


def config_to_argv(sub: argparse.ArgumentParser, path: str) -> list[str]:
    """Turn a TOML config into command-line tokens for ``sub``, refusing unknown keys.

    Keys are option names without the leading dashes, with ``-`` or ``_``
    (``mean-radius = 1.0`` or ``mean_radius = 1.0``); booleans switch flags on;
    lists give multi-valued options. Positional arguments are not configurable.
    """
    cfg = _read_toml(path)
    options = {}
    for action in sub._actions:
        for opt in action.option_strings:
            if opt.startswith("--"):
                options[opt[2:].replace("_", "-")] = action
    tokens: list[str] = []
    for key, value in cfg.items():
        name = key.replace("_", "-")
        if name in ("config", "help") or name not in options:
            known = ", ".join(sorted(k for k in options if k not in ("config", "help")))
            raise UserError(f"--config {path}: unknown key {key!r} (known: {known})")
        action = options[name]
        if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            if not isinstance(value, bool):
                raise UserError(f"--config {path}: key '{key}' must be true or false, got {value!r}")
            if value == isinstance(action, argparse._StoreTrueAction):
                tokens.append(f"--{name}")
        elif isinstance(value, list):
            tokens += [f"--{name}", *map(str, value)]
        else:
            tokens += [f"--{name}", str(value)]
    return tokens


def parse_with_config(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    """Parse ``argv``; options from ``--config`` come first so explicit flags override them."""
    args = parser.parse_args(argv)
    cfg = getattr(args, "config", None)
    if not cfg:
        return args
    sub = _subparser_for(parser, argv)
    try:
        extra = config_to_argv(sub, cfg)
    except UserError as exc:
        parser.exit(2, f"poregas: error: {exc}\n")
    cmd = argv.index(args.command)
    return parser.parse_args(argv[: cmd + 1] + extra + argv[cmd + 1 :])


def check_out(out: str | Path) -> Path:
    """Refuse an ``--out`` that is a file or lies under one, before any work is done (nothing is created)."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise UserError(f"--out {path}: is an existing file, not a folder; choose another --out")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UserError(f"--out {path}: {parent} is a file, so no folder can be made under it")
            break
    return path


def out_dir(args: argparse.Namespace) -> Path:
    """The command's ``--out`` folder, created if missing and checked to be writable.

    Raises
    ------
    UserError
        If ``--out`` is an existing file, lies under a file, or cannot be created
        or written to.
    """
    path = check_out(args.out)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=path, prefix=".poregas-write-test.", delete=True)
        probe.close()
    except OSError as exc:
        raise UserError(f"--out {path}: cannot write there ({exc.strerror or exc}); choose another --out") from None
    return path


def clear_outputs(out: Path, names: tuple[str, ...], snapshot_pattern: str = r"phi_\d{4,}\.(npz|vti)") -> list[str]:
    """Remove the files an earlier run of a command wrote in ``out``; return their names.

    Only the command's own file names go: ``names`` (paths relative to ``out``)
    and the files of ``out/snapshots`` whose names match ``snapshot_pattern``,
    so a fresh run never mixes its outputs with an older run's. Nothing else
    in ``out`` is touched. Cost: one directory listing.
    """
    gone = [name for name in names if (out / name).is_file()]
    snaps = out / "snapshots"
    if snaps.is_dir():
        gone += [f"snapshots/{f.name}" for f in sorted(snaps.iterdir())
                 if f.is_file() and re.fullmatch(snapshot_pattern, f.name)]
    for name in gone:
        (out / name).unlink()
    return gone


def say_cleared(args: argparse.Namespace, command: str, out: Path, gone: list[str]) -> None:
    """Tell the user which files of an earlier run a fresh run removed (nothing when none)."""
    if gone:
        say(args, f"a fresh run: removed {len(gone)} files of an earlier {command} run in {out} "
                  f"({', '.join(gone[:3])}{', ...' if len(gone) > 3 else ''})")


def say(args: argparse.Namespace, text: str) -> None:
    """Print a summary line unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(text, file=sys.stdout)


def _number(text: str, kind=float):
    try:
        v = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a{'n integer' if kind is int else ' number'}: {text!r}") from None
    if kind is float and not np.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return v


def seed(text: str) -> int:
    """argparse type: a random seed, an integer >= 0 (numpy's seeds are non-negative)."""
    v = _number(text, int)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (seeds are non-negative integers), got {v}")
    return v


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    v = _number(text, int)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
    return v


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    v = _number(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return v


def nonneg_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    v = _number(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text}")
    return v


def load_packing(path: str):
    """Read a packing file for a command; a missing or bad file becomes a :class:`UserError`."""
    from ..packing import read_packing

    try:
        return read_packing(path)
    except FileNotFoundError:
        raise UserError(f"packing file not found: {path}") from None
    except ValueError as exc:
        raise UserError(str(exc)) from None


