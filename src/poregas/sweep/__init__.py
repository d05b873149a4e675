"""Parameter sweeps and ensembles on Dask: ``poregas sweep CONFIG.toml``.

A sweep file (:mod:`poregas.sweep.config`) names a command and lists values
of its options; every combination is a run, executed as a Dask task
(:mod:`poregas.sweep.engine`: an embedded local cluster by default, any Dask
scheduler by address) with the command's own job function and writer
(:mod:`poregas.sweep.stages`) into a folder of its own. :mod:`poregas.sweep.runs`
keeps ``runs.csv`` and skips finished runs on a rerun by their content hash;
:mod:`poregas.sweep.aggregate` makes the tidy table of every run's summary and
the spread over realisations (runs that differ only in their seeds).
"""

from .aggregate import group_runs, results_table, spread_table, write_aggregate
from .config import Run, SweepConfig, SweepConfigError, read_sweep_config, sweep_config
from .engine import Engine, available_cores
from .runs import SweepResult, execute_run, run_sweep, runs_table

__all__ = [
    "Engine",
    "Run",
    "SweepConfig",
    "SweepConfigError",
    "SweepResult",
    "available_cores",
    "execute_run",
    "group_runs",
    "read_sweep_config",
    "results_table",
    "run_sweep",
    "runs_table",
    "spread_table",
    "sweep_config",
    "write_aggregate",
]
