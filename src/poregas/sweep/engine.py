"""The one engine that runs many independent jobs: Dask, on an embedded local cluster or a running scheduler.

:class:`Engine` is a context manager around a :class:`distributed.Client`:
with no ``scheduler`` it starts a :class:`distributed.LocalCluster` of
``workers`` processes (default: every core this process may use), one task at a
time per worker; with ``scheduler="tcp://host:8786"`` it connects to a running
Dask scheduler and uses whatever workers it has. :meth:`Engine.map` sends
``fn(item)`` for every item as a Dask task and yields ``(index, value, error)``
as tasks finish, so a failed task does not stop the others. Each task first
sets its numba thread count (:func:`poregas.set_num_threads`) to the cores of
its machine divided by the tasks that run there at once, so the workers do not
oversubscribe the cores; results do not depend on it.

``fn`` and the items must pickle (module-level functions, plain data); a
worker on another machine must see the same files (a shared folder for the
sweep's ``--out`` and its input files).
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Callable, Iterable, Iterator
from numbers import Integral
from typing import Any

__all__ = ["WORKER_CONFIG", "Engine", "available_cores"]

#: Dask settings of the local cluster's workers: no statistical profiler (it samples every thread's stack each
#: 10 ms, which cost a drain run 40 % more CPU in a worker than in-process) and no GIL monitor.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.system-monitor.gil.enabled": False}


def available_cores() -> int:
    """The number of cores this process may run on (its CPU affinity; ``os.cpu_count()`` where there is none)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def _host(address: str) -> str:
    """The host part of a Dask address (``tcp://10.0.0.1:40123`` -> ``10.0.0.1``)."""
    return address.split("://", 1)[-1].rsplit(":", 1)[0]


def _call(fn: Callable, item: Any, threads: int | dict) -> Any:
    """A task: set this worker's numba threads, then ``fn(item)`` (module level, so it pickles by name)."""
    import numba

    from ..threads import set_num_threads

    if isinstance(threads, dict):  # a scheduler's workers: the cores of this host shared by its task slots
        from distributed import get_worker

        slots = threads.get(_host(get_worker().address), 1)
        threads = max(1, available_cores() // max(1, slots))
    set_num_threads(max(1, min(int(threads), int(numba.config.NUMBA_NUM_THREADS))))
    return fn(item)


class Engine:
    """A Dask client for independent tasks: a local cluster of ``workers`` processes, or a running ``scheduler``.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); None: start
        an embedded :class:`distributed.LocalCluster`.
    workers : int, optional
        Worker processes of the local cluster, >= 1 (default: every core this
        process may use); refused with ``scheduler``.
    processes : bool
        Local cluster only: workers are processes (the default and what the
        command uses) or threads of this process (``False``: no spawn cost; the
        tasks, their pickling and the scheduling are the same).

    Raises
    ------
    TypeError, ValueError
        A bad ``workers``, ``workers`` with ``scheduler``, or a scheduler that
        cannot be reached (the message names ``--scheduler``).

    Notes
    -----
    Cost: starting a local cluster takes about 1-3 s (spawned processes import
    poregas); each task then costs a few milliseconds of scheduling on top of
    its own work (``benchmarks/sweep_speed.py``). Memory: one Python process
    per worker (about 150 MB each with poregas and numba loaded).
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None, *, processes: bool = True):
        if workers is not None:
            if not isinstance(workers, Integral) or isinstance(workers, bool):
                raise TypeError(f"--workers: must be an integer, got {type(workers).__name__} {workers!r}")
            if workers < 1:
                raise ValueError(f"--workers: must be >= 1, got {workers}")
            if scheduler is not None:
                raise ValueError("--workers applies to the embedded local cluster only; a --scheduler has its own "
                                 "workers: drop --workers")
        if scheduler is not None and (not isinstance(scheduler, str) or not scheduler):
            raise TypeError(f"--scheduler: must be an address such as tcp://host:8786, got {scheduler!r}")
        self.scheduler = scheduler
        self.workers = None if workers is None else int(workers)
        self.processes = bool(processes)
        self._cluster = None
        self.client = None
        self._threads: int | dict = 1

    def __enter__(self) -> Engine:
        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is None:
            cores = available_cores()
            n = self.workers or cores
            with warnings.catch_warnings(), dask.config.set(WORKER_CONFIG):  # the workers take it at spawn
                # another cluster on this machine may hold the default HTTP port
                warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=self.processes,
                                             dashboard_address=None, silence_logs=logging.CRITICAL)
            self.client = Client(self._cluster)
            self._threads = max(1, cores // n)
        else:
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ValueError(f"--scheduler {self.scheduler}: cannot connect to a Dask scheduler there ({exc})") \
                    from None
            slots: dict[str, int] = {}
            for addr, w in self.client.scheduler_info()["workers"].items():
                slots[_host(addr)] = slots.get(_host(addr), 0) + int(w.get("nthreads", 1))
            self._threads = slots
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()
        self.client = self._cluster = None

    @property
    def n_workers(self) -> int:
        """The workers the engine runs tasks on now."""
        return len(self.client.scheduler_info()["workers"])

    def map(self, fn: Callable, items: Iterable, *, name: str = "poregas") -> Iterator[tuple[int, Any, BaseException | None]]:
        """Run ``fn(item)`` for every item as Dask tasks; yield ``(index, value, error)`` as each finishes.

        ``error`` is the task's exception (re-raised from the worker with its
        type, or :class:`distributed.KilledWorker` for a worker that died) and
        ``value`` None then. Leaving the loop early (an interrupt) cancels the
        tasks not yet finished.
        """
        from dask.base import tokenize
        from distributed import as_completed

        if self.client is None:
            raise RuntimeError("Engine.map: use the engine as a context manager (with Engine() as engine: ...)")
        items = list(items)
        token = tokenize(name, os.getpid(), id(items))
        futures = [self.client.submit(_call, fn, item, self._threads, key=f"{name}-{i}-{token}", pure=False)
                   for i, item in enumerate(items)]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                i = index[fut.key]
                try:
                    value, error = fut.result(), None
                except Exception as exc:  # noqa: BLE001  (the task's own error, or its worker's death)
                    value, error = None, exc
                fut.release()
                yield i, value, error
        finally:
            for fut in futures:
                if not fut.done():
                    fut.cancel()
