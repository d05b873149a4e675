"""Entry point of the ``poregas`` command: discovers the command modules of ``poregas.cli``."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from .. import __version__, threads
from . import _common


def _version() -> str:
    """``poregas --version``: the version, numba's threading layer and OpenMP waiting decisions, the default threads."""
    import numba

    choice = threads.threading_layer_choice()
    return (f"poregas {__version__} (numba {numba.__version__}; threading layer order "
            f"{' '.join(choice.priority)}: {choice.reason}; {threads.choose_openmp_wait()}; "
            f"{threads.default_num_threads()} threads by default, "
            f"{threads.available_cores()} cores available)")


def apply_threads(n: int | None) -> int:
    """Set numba's thread count for this command: ``--threads N`` or :func:`poregas.default_num_threads`.

    This starts numba's threading layer; if that is TBB (kept because the user
    chose it), one warning line on stderr says that poregas runs several times
    slower on it and how to choose OpenMP. Returns the thread count.

    Raises
    ------
    UserError
        ``n`` is more than numba's pool (``NUMBA_NUM_THREADS``).
    """
    import numba

    high = int(numba.config.NUMBA_NUM_THREADS)
    if n is not None and not 1 <= n <= high:
        raise _common.UserError(f"--threads must be between 1 and {high} (numba's thread pool, set by the "
                                f"NUMBA_NUM_THREADS environment variable), got {n}")
    n = threads.default_num_threads() if n is None else n
    threads.set_num_threads(n)
    if threads.threading_layer() == "tbb":
        print(f"poregas: warning: numba runs on its TBB threading layer "
              f"({threads.threading_layer_choice().reason}), on which poregas's parallel kernels run several "
              "times slower; NUMBA_THREADING_LAYER=omp chooses OpenMP", file=sys.stderr)
    return n


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-command per module of ``poregas.cli``."""
    parser = argparse.ArgumentParser(
        prog="poregas",
        description="Grain-scale models of gas invasion into water-saturated sediments.",
    )
    parser.add_argument("--version", action="version", version=_version())
    parser.add_argument("--threads", type=_common.positive_int, default=None, metavar="N",
                        help="numba threads for every command (default: the cores available to the process, "
                             f"{threads.default_num_threads()} here); results do not depend on it")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    import poregas.cli as pkg

    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_") or info.name == "main":
            continue
        module = importlib.import_module(f"poregas.cli.{info.name}")
        if hasattr(module, "register"):
            module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``poregas`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = _common.parse_with_config(parser, argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        if getattr(args, "out", None) is not None:
            _common.check_out(args.out)
        apply_threads(args.threads)
        return int(args.func(args) or 0)
    except _common.UserError as exc:
        print(f"poregas {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if getattr(args, "resumable", False):
            tail = "rerun the same command to resume"
        else:
            tail = "no half-written output was left (files are written whole or not at all); rerun the command to start again"
        print(f"poregas {args.command}: interrupted; {tail}", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"poregas {args.command}: error: out of memory; try a smaller problem "
              "(fewer grains, a coarser grid) or a machine with more memory", file=sys.stderr)
        return 1
    except OSError as exc:
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"poregas {args.command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
