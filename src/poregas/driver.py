"""One stepping driver for every model with a loop: prepare -> step -> conclude, with progress and checkpoints.

A model (the PQS curvature loop, the DEM time loop, ...) subclasses
:class:`SteppingModel` and supplies

* ``state``: ONE dataclass holding everything a resumed run needs, made of
  numpy arrays and JSON-able scalars (numbers, strings, None, lists, dicts);
  the driver saves it after every step and restores it on resume;
* :meth:`~SteppingModel.identity`: the parameters and input arrays that
  determine the run (hashed by :func:`poregas.io.checkpoint.run_identity`);
* :meth:`~SteppingModel.prepare` (a fresh start: build ``state``),
  :meth:`~SteppingModel.restore` (rebuild what is derived from a loaded
  ``state``), :meth:`~SteppingModel.step` (one step at a schedule value,
  returning its row) and :meth:`~SteppingModel.conclude` (the result);
* optionally :meth:`~SteppingModel.snapshots` (arrays to keep after a step,
  written once into the checkpoint folder) and
  :meth:`~SteppingModel.load_snapshots`.

A schedule is any object with ``next(model, done)`` (the next value, or None
when the schedule is over; ``done`` is the number of steps taken) and
``total()`` (the number of steps when known, else None); :class:`Steps` is the
plain one (values ``0, 1, ..., n - 1``).

The driver, :func:`run`, owns the loop extent (``max_steps``), the tqdm bar
(total from the schedule when finite, the numba compile notice on it) and the
:class:`~poregas.io.checkpoint.Checkpointer`: it resumes a checkpoint of the
same run, refuses one of another run
(:class:`~poregas.io.checkpoint.CheckpointMismatch`), and saves after every
``checkpoint_every``-th step and after the last one. An interrupt propagates with
the last saved step on disk; a resumed run repeats the steps after it, so (the
models being deterministic) it ends with the same bytes as an uninterrupted one.
"""

from __future__ import annotations

import abc
import dataclasses
import os
from collections.abc import Iterator, Mapping
from typing import Any, Protocol

import numpy as np

from .io.checkpoint import Checkpointer, run_identity
from .progress import compile_notice

__all__ = ["NotConcluded", "Schedule", "SteppingModel", "Steps", "iterate", "join_state", "run", "split_state"]

#: key of the driver's own bookkeeping in the checkpoint state
_DRIVER_KEY = "driver_steps"


class NotConcluded(RuntimeError):
    """A model's result was read before its run concluded."""


class Schedule(Protocol):
    """What :func:`run` loops over."""

    def next(self, model: SteppingModel, done: int) -> Any | None:
        """The value of the next step, or None when the schedule is over."""

    def total(self) -> int | None:
        """The number of steps when known in advance, else None."""


@dataclasses.dataclass(frozen=True)
class Steps:
    """The plain schedule ``0, 1, ..., n - 1`` (e.g. DEM time steps).

    Examples
    --------
    >>> s = Steps(3)
    >>> [s.next(None, k) for k in range(4)], s.total()
    ([0, 1, 2, None], 3)
    """

    n: int

    def __post_init__(self) -> None:
        if not isinstance(self.n, (int, np.integer)) or isinstance(self.n, bool) or self.n < 0:
            raise ValueError(f"Steps: n must be an integer >= 0, got {self.n!r}")

    def next(self, model: SteppingModel | None, done: int) -> int | None:
        """``done`` while below ``n``, else None."""
        return done if done < self.n else None

    def total(self) -> int:
        """``n``."""
        return int(self.n)


def split_state(state: Any) -> tuple[dict, dict[str, np.ndarray]]:
    """A state dataclass as (JSON-able scalars, arrays): each field whose value is an ndarray goes to arrays.

    Raises
    ------
    TypeError
        If ``state`` is not a dataclass instance.
    """
    if not dataclasses.is_dataclass(state) or isinstance(state, type):
        raise TypeError(f"the model state must be a dataclass instance, got {type(state).__name__}")
    scalars, arrays = {}, {}
    for f in dataclasses.fields(state):
        value = getattr(state, f.name)
        (arrays if isinstance(value, np.ndarray) else scalars)[f.name] = value
    return scalars, arrays


def join_state(cls: type, scalars: Mapping, arrays: Mapping[str, np.ndarray]) -> Any:
    """Inverse of :func:`split_state`: an instance of the dataclass ``cls``."""
    names = {f.name for f in dataclasses.fields(cls)}
    values = {k: v for k, v in scalars.items() if k in names}
    values.update({k: v for k, v in arrays.items() if k in names})
    return cls(**values)


class SteppingModel(abc.ABC):
    """Base of the models driven by :func:`run`; subclasses fill in the hooks below.

    Attributes
    ----------
    state : dataclass instance
        Everything a resumed run needs (set by :meth:`prepare` or by the driver on resume);
        of type :attr:`state_class`.
    """

    #: names the run in its identity and on the progress bar
    name: str = "model"
    state_class: type | None = None

    @abc.abstractmethod
    def identity(self) -> tuple[dict, dict[str, np.ndarray | None]]:
        """(JSON-able parameters, input arrays) that determine the run."""

    @abc.abstractmethod
    def prepare(self) -> None:
        """Fresh start: build :attr:`state`."""

    def restore(self) -> None:
        """Rebuild what is derived from :attr:`state` after the driver loaded it from a checkpoint."""

    @abc.abstractmethod
    def step(self, value: Any) -> dict:
        """One step at schedule value ``value``; returns its row (a dict of scalars)."""

    @abc.abstractmethod
    def conclude(self) -> Any:
        """The result of the run, from :attr:`state`."""

    def snapshots(self, row: dict) -> dict[str, dict[str, np.ndarray]]:
        """Arrays to keep after the step that returned ``row``, by snapshot name (default none)."""
        return {}

    def load_snapshots(self, snaps: dict[str, dict[str, np.ndarray]]) -> None:
        """Take back the snapshots of a resumed run (called before :meth:`restore`)."""

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """What the progress bar shows after ``row`` (default nothing)."""
        return {}

    # ------------------------------------------------------------ the driver
    def checkpointer(self, folder: str | os.PathLike, *, option: str = "checkpoint_dir") -> Checkpointer:
        """The :class:`~poregas.io.checkpoint.Checkpointer` of this run in ``folder``."""
        params, arrays = self.identity()
        return Checkpointer(folder, run_identity({"run": self.name, **params}, arrays), option=option)

    def run(self, schedule: Schedule, *, max_steps: int | None = None, progress: bool = False,
            checkpoint: str | os.PathLike | Checkpointer | None = None,
            checkpoint_every: int = 1) -> SteppingModel:
        """Drive this model over ``schedule`` (see :func:`run`); returns self, the outcome in :attr:`result`."""
        run(self, schedule, max_steps=max_steps, progress=progress, checkpoint=checkpoint,
            checkpoint_every=checkpoint_every)
        return self

    def iterate(self, schedule: Schedule, *, max_steps: int | None = None,
                checkpoint: str | os.PathLike | Checkpointer | None = None,
                checkpoint_every: int = 1) -> Iterator[dict]:
        """The rows of the run one by one (see :func:`iterate`); no result is concluded."""
        return iterate(self, schedule, max_steps=max_steps, checkpoint=checkpoint,
                       checkpoint_every=checkpoint_every)

    @property
    def result(self) -> Any:
        """The concluded result.

        Raises
        ------
        NotConcluded
            If read before a run concluded.
        """
        res = self.__dict__.get("_result")
        if res is None:
            raise NotConcluded(f"{type(self).__name__}.result: the run has not concluded; call run() first")
        return res


def _restore(model: SteppingModel, ckpt: Checkpointer) -> int | None:
    """Load ``ckpt`` into ``model``; returns the steps it holds, or None (nothing to resume: folder cleared)."""
    found = ckpt.load()
    if found is None:
        ckpt.clear()  # snapshots of an unfinished fresh start
        return None
    scalars, arrays = found
    done = int(scalars.pop(_DRIVER_KEY))
    model.state = join_state(model.state_class, scalars, arrays)
    model.load_snapshots({name: ckpt.load_snapshot(name) for name in ckpt.snapshot_names})
    model.restore()
    return done


def _save(model: SteppingModel, ckpt: Checkpointer, done: int) -> None:
    scalars, arrays = split_state(model.state)
    ckpt.save({**scalars, _DRIVER_KEY: done}, arrays)


def _keep_snapshots(model: SteppingModel, ckpt: Checkpointer, row: dict) -> None:
    for name, arrays in model.snapshots(row).items():
        ckpt.add_snapshot(name, arrays)


def _checkpointer(model: SteppingModel, checkpoint) -> Checkpointer | None:
    if checkpoint is None or isinstance(checkpoint, Checkpointer):
        return checkpoint
    return model.checkpointer(checkpoint)


def _check_every(every) -> int:
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {every!r}")
    return int(every)


def _check_max_steps(max_steps) -> None:
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer))
                                  or max_steps < 1):
        raise ValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")


def _start(model: SteppingModel, ckpt: Checkpointer | None) -> int:
    """Resume ``ckpt`` or prepare afresh; returns the number of steps already done."""
    model.__dict__.pop("_result", None)
    done = None if ckpt is None else _restore(model, ckpt)
    if done is None:
        model.prepare()
        done = 0
    return done


def _steps(model: SteppingModel, schedule: Schedule, ckpt: Checkpointer | None, done: int,
           max_steps: int | None, every: int = 1) -> Iterator[dict]:
    """Step, keeping each step's snapshots and saving the state every ``every`` steps and at the end."""
    saved = done
    while max_steps is None or done < max_steps:
        value = schedule.next(model, done)
        if value is None:
            break
        row = model.step(value)
        done += 1
        if ckpt is not None:
            _keep_snapshots(model, ckpt, row)
            if done - saved >= every:
                _save(model, ckpt, done)
                saved = done
        yield row
    if ckpt is not None and done > saved:
        _save(model, ckpt, done)


def iterate(model: SteppingModel, schedule: Schedule, *, max_steps: int | None = None,
            checkpoint: str | os.PathLike | Checkpointer | None = None,
            checkpoint_every: int = 1) -> Iterator[dict]:
    """The loop of :func:`run` as a generator of rows, without progress bar or conclusion.

    For callers that watch each step and may stop early (e.g. at the first
    throat passed). Each row is yielded after its checkpoint (when due) is
    saved, so with ``checkpoint_every=1`` an abandoned loop resumes from its
    last row. Prepares (or resumes) on the first ``next``.
    """
    _check_max_steps(max_steps)
    every = _check_every(checkpoint_every)
    ckpt = _checkpointer(model, checkpoint)
    done = _start(model, ckpt)
    yield from _steps(model, schedule, ckpt, done, max_steps, every)


def run(model: SteppingModel, schedule: Schedule, *, max_steps: int | None = None, progress: bool = False,
        checkpoint: str | os.PathLike | Checkpointer | None = None, checkpoint_every: int = 1) -> Any:
    """prepare (or resume), step until the schedule ends or ``max_steps`` steps are done, conclude.

    Parameters
    ----------
    model : SteppingModel
    schedule : Schedule
        ``schedule.next(model, done)`` gives each step's value (None ends the run).
    max_steps : int, optional
        Cap on the number of steps (counting those of a resumed checkpoint).
    progress : bool
        A tqdm bar over the steps, total ``min(schedule.total(), max_steps)`` when
        known; while numba compiles it says so (:func:`poregas.progress.compile_notice`).
    checkpoint : path-like or Checkpointer, optional
        Folder (or checkpointer) of the run: a checkpoint of the same run is
        resumed, one of another run refused
        (:class:`~poregas.io.checkpoint.CheckpointMismatch`); each step's
        snapshots are written when taken.
    checkpoint_every : int
        Save the state after every ``checkpoint_every``-th step and after the
        last one (cost: writing the state's arrays once per save). An interrupt
        loses at most ``checkpoint_every - 1`` steps, which a resumed run repeats
        to the same bytes (the models are deterministic).

    Returns
    -------
    The model's result (also in ``model.result``).

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass
    ... class Count:
    ...     total: int = 0
    >>> class Sum(SteppingModel):
    ...     state_class = Count
    ...     def identity(self): return {}, {}
    ...     def prepare(self): self.state = Count()
    ...     def step(self, k):
    ...         self.state.total += k
    ...         return {"k": k}
    ...     def conclude(self): return self.state.total
    >>> run(Sum(), Steps(5))
    10
    """
    _check_max_steps(max_steps)
    every = _check_every(checkpoint_every)
    ckpt = _checkpointer(model, checkpoint)
    total = schedule.total()
    if total is not None and max_steps is not None:
        total = min(total, max_steps)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total, desc=f"{model.name} steps", unit="step")
    try:
        with compile_notice(bar, enabled=bar is not None):
            done = _start(model, ckpt)
            if bar is not None and done:
                bar.update(done)
            for row in _steps(model, schedule, ckpt, done, max_steps, every):
                if bar is not None:
                    bar.update(1)
                    post = model.progress_postfix(row)
                    if post:
                        bar.set_postfix(**post)
    finally:
        if bar is not None:
            bar.close()
    model._result = model.conclude()
    return model._result
