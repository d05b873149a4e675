"""The number of numba threads poregas's kernels use, for workers that share a machine."""

from __future__ import annotations

from numbers import Integral


def set_num_threads(n: int) -> int:
    """Set how many numba threads the calling thread's kernels use; return the previous number.

    A sweep that runs several workers on one machine gives each ``n = cores /
    workers`` so they do not oversubscribe the cores. Results do not depend on
    it: poregas's parallel kernels (``prange``, in the level-set code) write
    each cell from its own inputs and add partial sums in a fixed order, and
    the packing, network and drainage kernels are serial, so a pack, a network,
    a drainage or a PQS run is bit-for-bit the same for any thread count.

    Numba keeps this setting per Python thread (``numba.set_num_threads``): it
    applies to the kernels called from the thread that calls this function, so
    a worker that runs tasks in several threads sets it in each task. Cost:
    negligible (imports numba on first use).

    Parameters
    ----------
    n : int
        From 1 to ``numba.config.NUMBA_NUM_THREADS``, the size of numba's
        thread pool (fixed at start-up by the ``NUMBA_NUM_THREADS``
        environment variable, default: the number of cores).

    Returns
    -------
    int
        The number of threads in use before the call (to restore it).

    Raises
    ------
    TypeError
        ``n`` is not an integer.
    ValueError
        ``n`` is outside ``1 .. numba.config.NUMBA_NUM_THREADS``.

    Examples
    --------
    >>> import poregas
    >>> before = poregas.set_num_threads(1)
    >>> poregas.set_num_threads(before)
    1
    """
    import numba

    if not isinstance(n, Integral) or isinstance(n, bool):
        raise TypeError(f"set_num_threads: n must be an integer number of threads, got {type(n).__name__} {n!r}")
    high = int(numba.config.NUMBA_NUM_THREADS)
    if not 1 <= n <= high:
        raise ValueError(
            f"set_num_threads: n must be between 1 and {high} (the size of numba's thread pool, set by the "
            f"NUMBA_NUM_THREADS environment variable at start-up), got {n}"
        )
    previous = int(numba.get_num_threads())
    numba.set_num_threads(int(n))
    return previous
