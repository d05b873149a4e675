"""What the machine offers a run: its physical memory, read once where a request is checked."""

from __future__ import annotations

import os


def machine_memory() -> int | None:
    """Physical memory in bytes (``SC_PAGE_SIZE * SC_PHYS_PAGES``), or None where the OS does not say."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return None
