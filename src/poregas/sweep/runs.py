"""Running a sweep: one folder a run, ``runs.csv`` rewritten as runs finish, finished runs skipped on a rerun.

:func:`run_sweep` gives each run of a :class:`~poregas.sweep.config.SweepConfig`
the folder ``OUT/runs/<id>`` (``id``: the first 16 hex digits of the run's
content hash, :attr:`~poregas.sweep.config.Run.identity`) and sends the runs
that are not finished to the :class:`~poregas.sweep.engine.Engine` as Dask
tasks. A task (:func:`execute_run`) runs the command's stages with their own
job functions and ``write`` into its folder and ends by writing ``run.json``
(its record: parameters, status, seconds, error, the summary of each stage);
an exception becomes ``status = "failed"`` with its one-line error in
``run.json`` and the traceback in ``error.txt``, and the other runs go on.

On a rerun a folder whose ``run.json`` says ``done`` for the same identity is
``skipped`` (its record is reused), and failed or unfinished runs run again (a
``pqs`` or ``dem`` run resumes from the checkpoint in its folder).
``runs.csv`` holds one row per finished run, in grid order, and is rewritten
atomically after every run, so killing the sweep loses no finished run.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..io.files import atomic_write, write_csv, write_json
from .config import Run, SweepConfig
from .engine import Engine
from .stages import run_stage

__all__ = ["RECORD_FILE", "RUNS_COLUMNS", "STATUSES", "SweepResult", "execute_run", "run_sweep", "runs_table"]

#: The record a finished run leaves in its folder.
RECORD_FILE = "run.json"
#: ``status`` of a row of ``runs.csv``.
STATUSES = ("done", "skipped", "failed")
#: The first columns of ``runs.csv``; the grid's keys follow, then ``<stage>/<summary key>`` of each stage.
RUNS_COLUMNS = ("run", "id", "status", "seconds", "error", "folder")


@dataclass
class SweepResult:
    """A finished (or interrupted) sweep: its config, its folder and one record per finished run.

    Attributes
    ----------
    config : SweepConfig
    out : Path
        The sweep's folder (``runs.csv``, ``runs/<id>/``).
    records : list of dict or None
        Per run in grid order: its record (``run.json`` with ``status`` done,
        skipped or failed), None for a run that did not finish.
    """

    config: SweepConfig
    out: Path
    records: list = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        """Runs per status (``done``, ``skipped``, ``failed``; ``pending`` for runs that did not finish)."""
        out = dict.fromkeys((*STATUSES, "pending"), 0)
        for r in self.records:
            out["pending" if r is None else r["status"]] += 1
        return out


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def execute_run(task: dict) -> dict:
    """Run one sweep run into its folder (a Dask task); return its record, also written as ``run.json``.

    Parameters
    ----------
    task : dict
        ``run`` (:class:`~poregas.sweep.config.Run`), ``command``, ``folder``
        (created if missing) and ``plots`` (the commands' PNG figures).

    Returns
    -------
    dict
        ``id`` (the full identity), ``index``, ``command``, ``params``,
        ``stages`` (each stage's options), ``status`` (``done`` or
        ``failed``), ``seconds``, ``error`` (one line, None when done),
        ``summaries`` (stage -> the command's summary) and ``poregas`` (version).
        An exception of a stage is caught: the run is ``failed``, its traceback
        in ``error.txt``; the summaries of the stages before it are kept.
    """
    from .. import __version__

    run: Run = task["run"]
    folder = Path(task["folder"])
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summaries: dict[str, dict] = {}
    status, error = "done", None
    try:
        for i, (stage, options) in enumerate(run.stages):
            summaries[stage] = run_stage(stage, options, folder, chained=i > 0, plots=task.get("plots", True))
        (folder / "error.txt").unlink(missing_ok=True)
    except Exception as exc:  # noqa: BLE001  (any failure of one run is its row, not the sweep's end)
        status, error = "failed", _one_line(exc)
        atomic_write(folder / "error.txt", traceback.format_exc())
    record = {"id": run.identity, "index": run.index, "command": task["command"], "params": run.params,
              "stages": {s: o for s, o in run.stages}, "status": status, "seconds": time.perf_counter() - t0,
              "error": error, "summaries": summaries, "poregas": __version__}
    write_json(folder / RECORD_FILE, record)
    return json.loads((folder / RECORD_FILE).read_text())  # as a rerun will read it (JSON floats, NaN as null)


def _finished(run: Run, folder: Path) -> dict | None:
    """The record of a run done earlier in ``folder`` for the same identity, else None."""
    try:
        record = json.loads((folder / RECORD_FILE).read_text())
    except (OSError, ValueError):
        return None
    if isinstance(record, dict) and record.get("status") == "done" and record.get("id") == run.identity:
        return record
    return None


def _cell(v: Any) -> str:
    """A runs.csv cell: '' for None, numbers at full precision (12 digits), lists space-separated, tables as JSON."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.12g}"
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, sort_keys=True, separators=(",", ":"))
    return str(v)


def runs_table(config: SweepConfig, records: list) -> dict[str, list]:
    """The columns of ``runs.csv``: :data:`RUNS_COLUMNS`, the grid keys, then ``<stage>/<key>`` summaries.

    One row per finished run (records that are not None), in grid order; the
    summary columns are the union over the rows in the order first met, blank
    where a run has no such key (a failed run has none of a stage it did not
    finish).
    """
    rows = [r for r in records if r is not None]
    summary_cols: dict[str, None] = {}
    for r in rows:
        for stage, summary in r.get("summaries", {}).items():
            for k in summary:
                summary_cols.setdefault(f"{stage}/{k}", None)
    cols: dict[str, list] = {c: [] for c in (*RUNS_COLUMNS, *config.keys, *summary_cols)}
    for r in rows:
        values = {"run": r["index"], "id": r["id"][:16], "status": r["status"], "seconds": r["seconds"],
                  "error": r["error"], "folder": f"runs/{r['id'][:16]}", **r["params"]}
        for stage, summary in r.get("summaries", {}).items():
            values |= {f"{stage}/{k}": v for k, v in summary.items()}
        for c in cols:
            cols[c].append(values.get(c))
    return cols


def _column_cells(values: list) -> list[str]:
    """A column's cells; a value missing from some runs is ``nan`` in a column of numbers, blank otherwise."""
    present = [v for v in values if v is not None]
    numbers = bool(present) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present)
    return ["nan" if v is None and numbers else _cell(v) for v in values]


def _write_runs_csv(out: Path, config: SweepConfig, records: list) -> None:
    cols = runs_table(config, records)
    write_csv(out / "runs.csv", {k: _column_cells(vs) for k, vs in cols.items()})


def run_sweep(config: SweepConfig, out: str | Path, *, engine: Engine | None = None, scheduler: str | None = None,
              workers: int | None = None, plots: bool = True, progress: bool = False) -> SweepResult:
    """Run every run of ``config`` not finished in ``out`` on Dask; write ``runs.csv`` as runs finish.

    Parameters
    ----------
    config : SweepConfig
    out : path
        The sweep's folder (created if missing): ``runs.csv`` and ``runs/<id>/``.
    engine : Engine, optional
        The engine: one already entered (shared by several sweeps) is used as
        it is, one not entered is started for this sweep only if a run is left
        to do; None: ``Engine(scheduler, workers)``, likewise.
    scheduler, workers : optional
        See :class:`~poregas.sweep.engine.Engine`.
    plots : bool
        Let each command write its PNG figures (``network``, ``drain``).
    progress : bool
        A progress bar over every run of the sweep (skipped runs count as done).

    Returns
    -------
    SweepResult

    Notes
    -----
    Cost: the runs' own work spread over the workers, plus a few milliseconds
    per task and the engine's start-up (``benchmarks/sweep_speed.py``);
    ``runs.csv`` is rewritten after each run (O(runs) each time).
    """
    from tqdm.auto import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    records: list = [None] * len(config.runs)
    pending = []
    for run in config.runs:
        done = _finished(run, out / "runs" / run.id)
        if done is None:
            pending.append(run)
        else:
            # its numbers from then, its place and names from this file (a key spelt sub-box or sub_box is one run)
            records[run.index] = done | {"status": "skipped", "index": run.index, "params": run.params}
    _write_runs_csv(out, config, records)
    result = SweepResult(config, out, records)
    bar = tqdm(total=len(config.runs), initial=len(config.runs) - len(pending), desc="sweep", unit="run",
               disable=not progress)
    tasks = [{"run": r, "command": config.command, "folder": str(out / "runs" / r.id), "plots": plots}
             for r in pending]
    try:
        if tasks:
            engine = Engine(scheduler, workers) if engine is None else engine
            if engine.client is None:  # not started: start it for these runs only
                with engine:
                    _collect(engine, tasks, pending, records, out, config, bar)
            else:
                _collect(engine, tasks, pending, records, out, config, bar)
    finally:
        bar.close()
    return result


def _collect(engine: Engine, tasks: list, pending: list, records: list, out: Path, config: SweepConfig, bar) -> None:
    """Gather the tasks' records as they finish, rewriting runs.csv after each."""
    for j, record, error in engine.map(execute_run, tasks, name="poregas-sweep"):
        if error is not None:  # the task did not return: its worker died (memory, a signal)
            record = _lost_record(tasks[j], error)
        records[pending[j].index] = record
        _write_runs_csv(out, config, records)
        bar.update(1)
        counts = {s: sum(r is not None and r["status"] == s for r in records) for s in STATUSES}
        bar.set_postfix(counts)


def _lost_record(task: dict, error: BaseException) -> dict:
    """The record of a run whose worker died: failed, with the engine's error, written into its folder."""
    from .. import __version__

    run, folder = task["run"], Path(task["folder"])
    record = {"id": run.identity, "index": run.index, "command": task["command"], "params": run.params,
              "stages": {s: o for s, o in run.stages}, "status": "failed", "seconds": float("nan"),
              "error": _one_line(error), "summaries": {}, "poregas": __version__}
    atomic_write(folder / "error.txt", "".join(traceback.format_exception(error)))
    write_json(folder / RECORD_FILE, record)
    return json.loads((folder / RECORD_FILE).read_text())
