"""Progress reporting shared by every long computation: the one-off numba compilation notice.

Every poregas kernel is compiled by numba on its first call and cached on disk
(``cache=True``), so only the first run on a machine (or after an upgrade)
waits for compilation, typically a minute in all. :func:`compile_notice` tells
the user so, on the progress bar that would otherwise sit frozen, by listening
to numba's public compile events: a cache hit compiles nothing and shows
nothing.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

from numba.core import event as numba_event
from tqdm.auto import tqdm

#: what the bar (or the printed line) says while numba compiles
COMPILING = "compiling numba kernels (first run only)"


class _CompileListener(numba_event.Listener):
    """Labels ``bar`` while a compilation runs (nested compilations count once); without a bar, prints one line."""

    def __init__(self, bar) -> None:
        self.bar = bar
        self.depth = 0
        self.told = False
        self.desc = getattr(bar, "desc", "")

    def on_start(self, event: numba_event.Event) -> None:
        self.depth += 1
        if self.depth > 1:
            return
        if self.bar is None:
            if not self.told:
                tqdm.write(f"{COMPILING}; cached for later runs ...", file=sys.stderr)
        elif not self.bar.disable:
            self.desc = self.bar.desc
            self.bar.set_description_str(f"{self.desc}: {COMPILING}" if self.desc else COMPILING)
        self.told = True

    def on_end(self, event: numba_event.Event) -> None:
        self.depth -= 1
        if self.depth == 0 and self.bar is not None and not self.bar.disable:
            self.bar.set_description_str(self.desc)


@contextlib.contextmanager
def compile_notice(bar: tqdm | None = None, *, enabled: bool = True) -> Iterator[None]:
    """Say when numba compiles a kernel inside this block: on ``bar`` if given, else as one printed line.

    Parameters
    ----------
    bar : tqdm, optional
        The block's progress bar: its description reads "...: compiling numba
        kernels (first run only)" while a compilation runs. A disabled bar says
        nothing. Without a bar, the first compilation prints one line to stderr.
    enabled : bool
        False makes the block silent.

    Examples
    --------
    >>> import numba
    >>> with compile_notice(enabled=False):
    ...     numba.njit(lambda x: x + 1)(1)
    2
    """
    listener = _CompileListener(bar)
    if enabled:
        numba_event.register("numba:compile", listener)
    try:
        yield
    finally:
        if enabled:
            numba_event.unregister("numba:compile", listener)
