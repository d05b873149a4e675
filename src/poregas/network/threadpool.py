"""Python threads for the network's Qhull runs and sorts: both cores busy, the same bits for any thread count.

Qhull and numpy's sorts release the GIL, so threads run them concurrently.
Two patterns, both giving results that do not depend on the number of threads:

* :func:`map_threads` runs independent tasks (the slabs of a tessellation) and
  returns their results in task order;
* :func:`stable_lexsort` is ``np.lexsort`` (stable) computed in bands of the
  primary key, concurrently, with the same permutation.

The worker count is numba's thread count (``poregas --threads``), so one
setting governs all of poregas's parallelism. The per-cell and per-face
geometry is not threaded here: it is parallel numba kernels
(:mod:`poregas.network._kernels`), whose rows are independent.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

#: Below ``2 * ROW_BLOCK`` rows :func:`stable_lexsort` sorts in one call.
ROW_BLOCK = 1 << 17


def workers() -> int:
    """Threads to use: numba's thread count (at least 1)."""
    import numba

    return max(1, int(numba.get_num_threads()))


def map_threads(fn: Callable, items: Sequence) -> list:
    """``[fn(x) for x in items]`` in up to :func:`workers` threads; results in the order of ``items``."""
    n = min(len(items), workers())
    if n <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=n) as pool:
        return list(pool.map(fn, items))


def stable_lexsort(keys: Sequence[np.ndarray]) -> np.ndarray:
    """``np.lexsort(keys)`` (last key primary, stable), in bands of the primary key sorted in threads.

    Rows are split at quantiles of the primary key into one band per worker;
    each band (its row indices ascending) is lexsorted on its own and the bands
    concatenated in key order. A stable sort keeps equal keys in index order, so
    the permutation is exactly ``np.lexsort(keys)``'s. Costs one pass to band the
    rows and the sorts, which run concurrently.
    """
    primary = keys[-1]
    n = len(primary)
    k = workers()
    if k == 1 or n < 2 * ROW_BLOCK:
        return np.lexsort(tuple(keys))
    cuts = np.unique(
        np.quantile(
            primary[:: max(1, n // 100_000)], np.arange(1, k) / k, method="lower"
        )
    )
    band = np.searchsorted(cuts, primary, side="right")
    rows = [np.flatnonzero(band == b) for b in range(len(cuts) + 1)]
    del band

    def sort_band(r: np.ndarray) -> np.ndarray:
        return r[np.lexsort(tuple(key[r] for key in keys))]

    return np.concatenate(map_threads(sort_band, rows))
