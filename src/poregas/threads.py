"""numba's threading layer and thread count for poregas's parallel kernels: chosen so that no environment is slow.

numba runs every ``prange`` kernel on a *threading layer* it picks, at the first
parallel call, from what happens to be installed: TBB first whenever a TBB
runtime is present (``apt-get install yade`` brings libtbb12; ``pip install
tbb`` and conda environments do the same), then OpenMP, then its own
workqueue. TBB is the wrong pick for poregas: numba's TBB layer builds a new
``tbb::task_arena`` (and a scheduler observer) for every parallel region, and
poregas's level-set kernels run many short regions (two per Euler step of the
band), so a PQS run is up to 17x slower on TBB than on OpenMP
(``benchmarks/threading_layers.py`` measures it, per region and per job).

So ``import poregas`` calls :func:`choose_threading_layer`, which puts OpenMP
first in numba's order (``omp tbb workqueue``: TBB stays the fallback, being
thread-safe where workqueue is not) but only where that cannot override a
choice: not when the user set ``NUMBA_THREADING_LAYER`` or
``NUMBA_THREADING_LAYER_PRIORITY`` in the environment, nor when a program set
``numba.config.THREADING_LAYER`` / ``THREADING_LAYER_PRIORITY`` before
importing poregas, nor once numba's layer has started (it cannot change
then). It does not touch the environment (child processes that do not import
poregas keep numba's default) nor the thread count.
:func:`threading_layer_choice` says what was decided and why;
:func:`threading_layer` names the layer in use.

OpenMP's threads, by default, spin for a while at the end of each parallel
region before they sleep. On a shared machine (more runnable threads than
cores) a thread that spins while its partner waits for a core holds that
core for whole time slices, and a short region then costs milliseconds
instead of microseconds (measured: 30 ms against 30 us per region of 1,000
cells, two threads, load average 19 on 2 cores). So ``import poregas`` also
calls :func:`choose_openmp_wait`, which loads numba's OpenMP runtime with
``OMP_WAIT_POLICY=PASSIVE`` (threads sleep at once) unless the user set
``OMP_WAIT_POLICY`` or ``GOMP_SPINCOUNT``, numba's layer is named as tbb or
workqueue, or an OpenMP runtime is loaded already; the variable is set only
while the runtime loads, then the environment is restored.

:func:`available_cores` counts the cores the process may actually run on (its
CPU affinity and, on Linux, its cgroup's CPU quota);
:func:`default_num_threads` is the thread count poregas's command line uses
unless ``poregas --threads N`` says otherwise. Results never depend on the
layer or the thread count: every parallel kernel writes each output row from
its own inputs and adds partial sums in a fixed order.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from numbers import Integral
from pathlib import Path

#: numba's threading layers in the order poregas prefers them (OpenMP first; TBB, thread-safe, before workqueue)
PREFERRED_LAYERS: tuple[str, ...] = ("omp", "tbb", "workqueue")

#: numba's own default order (``NUMBA_THREADING_LAYER_PRIORITY`` unset)
NUMBA_DEFAULT_LAYERS: tuple[str, ...] = ("tbb", "omp", "workqueue")

_ENV_LAYER = "NUMBA_THREADING_LAYER"
_ENV_PRIORITY = "NUMBA_THREADING_LAYER_PRIORITY"


@dataclass(frozen=True)
class LayerChoice:
    """What :func:`choose_threading_layer` decided about numba's threading layer.

    Attributes
    ----------
    changed : bool
        True if poregas set numba's layer order (``PREFERRED_LAYERS``); False if it left numba's as it was.
    priority : tuple of str
        numba's layer order after the decision (``numba.config.THREADING_LAYER_PRIORITY``).
    requested : str
        ``numba.config.THREADING_LAYER`` (``"default"`` unless a layer or a safety class was named).
    reason : str
        One line saying what decided it (for logs and ``poregas --version``-style reports).
    """

    changed: bool
    priority: tuple[str, ...]
    requested: str
    reason: str


def _layer_started() -> bool:
    """True once numba has loaded its threading layer (from then on it cannot change)."""
    from numba.np.ufunc import parallel

    return bool(parallel._is_initialized)


def _decide(environ: Mapping[str, str], requested: str, current: tuple[str, ...], started: bool) -> LayerChoice:
    """The decision for numba's layer order given the environment, numba's two settings and whether it started."""

    def keep(reason: str) -> LayerChoice:
        return LayerChoice(False, current, requested, reason)

    if environ.get(_ENV_LAYER, "").strip():
        return keep(f"{_ENV_LAYER}={environ[_ENV_LAYER].strip()} set in the environment; poregas keeps it")
    if environ.get(_ENV_PRIORITY, "").strip():
        return keep(f"{_ENV_PRIORITY}={environ[_ENV_PRIORITY].strip()!r} set in the environment; poregas keeps it")
    if requested.lower() != "default":
        return keep(f"numba.config.THREADING_LAYER = {requested!r} set by the program; poregas keeps it")
    if current != PREFERRED_LAYERS and current != NUMBA_DEFAULT_LAYERS:
        return keep(f"numba.config.THREADING_LAYER_PRIORITY = {' '.join(current)!r} set by the program; "
                    "poregas keeps it")
    if current == NUMBA_DEFAULT_LAYERS and started:
        return keep("numba's threading layer had started before poregas was imported; poregas keeps it")
    return LayerChoice(True, PREFERRED_LAYERS, requested,
                       f"poregas set numba's threading-layer order to '{' '.join(PREFERRED_LAYERS)}' (numba's own "
                       "puts tbb first, which runs poregas's short parallel regions many times slower); set "
                       f"{_ENV_LAYER} to choose another")


def choose_threading_layer(environ: Mapping[str, str] | None = None) -> LayerChoice:
    """Put OpenMP first in numba's threading-layer order unless a choice was made already; return the decision.

    Called by ``import poregas``. Leaves numba as it is when ``environ``
    (default: the process environment) names ``NUMBA_THREADING_LAYER`` or
    ``NUMBA_THREADING_LAYER_PRIORITY``, when ``numba.config.THREADING_LAYER``
    or ``THREADING_LAYER_PRIORITY`` differ from numba's defaults (a program
    set them), or when numba's layer has started; otherwise sets
    ``numba.config.THREADING_LAYER_PRIORITY`` to :data:`PREFERRED_LAYERS`
    (numba reads it at its first parallel call). Calling it again changes
    nothing more. Cost: imports numba.

    Parameters
    ----------
    environ : mapping, optional
        Where to look for the two variables (the process environment by default).

    Returns
    -------
    LayerChoice
        What was decided and why (what :func:`threading_layer_choice` says afterwards).
    """
    import numba

    config = numba.config
    choice = _decide(os.environ if environ is None else environ, str(config.THREADING_LAYER),
                     tuple(config.THREADING_LAYER_PRIORITY), _layer_started())
    if choice.changed and tuple(config.THREADING_LAYER_PRIORITY) != PREFERRED_LAYERS:
        config.THREADING_LAYER_PRIORITY = list(PREFERRED_LAYERS)
    return choice


def threading_layer_choice() -> LayerChoice:
    """What decides numba's threading layer in this process: poregas's order or a choice it kept, and why.

    Reads the process environment and numba's settings as they are now (an
    order equal to :data:`PREFERRED_LAYERS` counts as poregas's). Cost:
    negligible.
    """
    import numba

    config = numba.config
    return _decide(os.environ, str(config.THREADING_LAYER), tuple(config.THREADING_LAYER_PRIORITY), _layer_started())


#: libgomp's waiting, set by poregas for numba's OpenMP layer where the user set none: a thread that reaches
#: a barrier sleeps at once instead of spinning (``OMP_WAIT_POLICY=PASSIVE``). Spinning (libgomp's default,
#: 300,000 turns) makes a thread that waits for a descheduled partner hold its core for whole time slices when
#: the machine is shared, so every short parallel region then costs milliseconds.
OPENMP_WAIT: dict[str, str] = {"OMP_WAIT_POLICY": "PASSIVE"}

#: the variables by which a user sets libgomp's waiting (any one of them set: poregas sets none)
OPENMP_WAIT_VARIABLES: tuple[str, ...] = ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")

_OPENMP_WAIT_DONE: list[str] = []  # the one-off record of what choose_openmp_wait did in this process


def _gomp_loaded() -> bool:
    """True if an OpenMP runtime (libgomp) is already mapped into this process (Linux; False where unknown)."""
    try:
        maps = Path("/proc/self/maps").read_text()
    except OSError:
        return False
    return "libgomp" in maps


def choose_openmp_wait(environ: Mapping[str, str] | None = None) -> str:
    """Load numba's OpenMP layer with passive waiting (:data:`OPENMP_WAIT`) unless a choice was made; say what was done.

    libgomp reads its waiting policy once, when it is loaded. Where the user
    set none of :data:`OPENMP_WAIT_VARIABLES`, where numba's layer may be
    OpenMP (not when ``NUMBA_THREADING_LAYER`` names tbb or workqueue) and
    where no OpenMP runtime is loaded yet, this sets :data:`OPENMP_WAIT` in
    the environment, imports numba's OpenMP layer (which loads libgomp; it does
    not start numba's threads) and restores the environment at once: neither
    child processes nor later code see the variable (other OpenMP code loaded
    later into the same process shares that runtime, so its threads sleep at
    barriers too). Called by ``import poregas``; a second call changes
    nothing. Cost: loading libgomp (a few ms).

    Parameters
    ----------
    environ : mapping, optional
        Where to look for the user's variables (the process environment by default).

    Returns
    -------
    str
        One line for logs: the waiting poregas set, or why it set none.
    """
    import numba

    if _OPENMP_WAIT_DONE:
        return _OPENMP_WAIT_DONE[0]
    environ = os.environ if environ is None else environ
    mine = [k for k in OPENMP_WAIT_VARIABLES if environ.get(k, "").strip()]
    requested = str(numba.config.THREADING_LAYER).lower()
    if mine:
        said = f"OpenMP waiting as the environment sets it ({', '.join(f'{k}={environ[k]}' for k in mine)})"
    elif requested in ("tbb", "workqueue", "safe", "forksafe"):
        said = f"OpenMP waiting left alone (numba's threading layer is {requested!r})"
    elif _gomp_loaded():
        said = "OpenMP waiting left alone (an OpenMP runtime was loaded before poregas)"
    else:
        saved = {k: os.environ.get(k) for k in OPENMP_WAIT}
        os.environ.update(OPENMP_WAIT)
        try:
            from numba.np.ufunc import omppool  # noqa: F401  (loads libgomp, which reads its variables now)
        except ImportError:
            said = "OpenMP waiting left alone (no OpenMP runtime loads)"
        else:
            said = ("poregas loaded OpenMP with " + " ".join(f"{k}={v}" for k, v in OPENMP_WAIT.items())
                    + " (threads sleep at a barrier instead of spinning; set OMP_WAIT_POLICY to choose)")
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    _OPENMP_WAIT_DONE[:] = [said]
    return said


def threading_layer() -> str | None:
    """The threading layer numba runs poregas's parallel kernels on (``"omp"``, ``"tbb"``, ``"workqueue"``).

    None while no parallel kernel has run in this process (numba loads its
    layer at the first parallel call; :func:`threading_layer_choice` says
    which order it will try). Cost: negligible.
    """
    import numba

    try:
        return str(numba.threading_layer())
    except ValueError:
        return None


def _cgroup_cpu_limit(root: Path = Path("/sys/fs/cgroup"),
                      proc_cgroup: Path = Path("/proc/self/cgroup")) -> float | None:
    """The CPU quota of this process's cgroup in cores (``quota / period``); None if there is none or it is unreadable.

    Reads cgroup v2 ``cpu.max`` and cgroup v1 ``cpu.cfs_quota_us`` /
    ``cpu.cfs_period_us`` of the process's own cgroup (``/proc/self/cgroup``)
    and of the mount root (inside a container the two coincide); the smallest
    quota found wins.
    """
    try:
        lines = proc_cgroup.read_text().splitlines()
    except OSError:
        lines = []
    v2_dirs, v1_dirs = [root], [root / "cpu", root / "cpu,cpuacct"]
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, path = parts
        rel = path.lstrip("/")
        if controllers == "":
            v2_dirs.insert(0, root / rel)
        elif "cpu" in controllers.split(","):
            v1_dirs[:0] = [root / controllers / rel, root / "cpu" / rel]
    limits = []
    for d in v2_dirs:
        try:
            quota, period = (d / "cpu.max").read_text().split()[:2]
        except (OSError, ValueError):
            continue
        if quota != "max" and float(period) > 0:
            limits.append(float(quota) / float(period))
    for d in v1_dirs:
        try:
            quota = float((d / "cpu.cfs_quota_us").read_text())
            period = float((d / "cpu.cfs_period_us").read_text())
        except (OSError, ValueError):
            continue
        if quota > 0 and period > 0:
            limits.append(quota / period)
    return min(limits) if limits else None


def available_cores() -> int:
    """The number of cores this process may run on: its CPU affinity, capped by its cgroup's CPU quota.

    ``len(os.sched_getaffinity(0))`` (``os.cpu_count()`` where affinity is
    unknown), lowered to ``ceil(quota / period)`` of the process's cgroup when
    that sets a CPU quota (a container given 1.5 CPUs on a 16-core host has
    2). At least 1. Cost: reads a few small files.
    """
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    limit = _cgroup_cpu_limit()
    if limit is not None:
        cores = min(cores, math.ceil(limit - 1e-9))
    return max(1, cores)


def default_num_threads() -> int:
    """The thread count poregas's command line uses by default: :func:`available_cores`, within numba's pool.

    numba's pool (``numba.config.NUMBA_NUM_THREADS``, set by the
    ``NUMBA_NUM_THREADS`` environment variable, else the affinity's size)
    bounds it: ``min(pool, available_cores())``.
    """
    import numba

    return max(1, min(int(numba.config.NUMBA_NUM_THREADS), available_cores()))


def set_num_threads(n: int) -> int:
    """Set how many numba threads the calling thread's kernels use; return the previous number.

    A sweep that runs several workers on one machine gives each ``n = cores /
    workers`` so they do not oversubscribe the cores. Results do not depend on
    it: poregas's parallel kernels (``prange``) write each output row from its
    own inputs and add partial sums in a fixed order, so a pack, a network, a
    drainage, a PQS or a DEM run is bit-for-bit the same for any thread count.

    Numba keeps this setting per Python thread (``numba.set_num_threads``): it
    applies to the kernels called from the thread that calls this function, so
    a worker that runs tasks in several threads sets it in each task. Cost:
    negligible, but the first call starts numba's threading layer (the one
    :func:`threading_layer_choice` describes), after which it cannot change.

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
