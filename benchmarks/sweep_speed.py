"""Speed of ``poregas sweep`` on the embedded Dask cluster against the same runs one after another.

A drain sweep of ``--runs`` small runs (default 24: three sortings x eight seeds of ``--n`` grains,
each run packs, networks and drains with the command's own job functions and writes its files) is run

1. one by one in this process (:func:`poregas.sweep.execute_run` in a loop, after one warm-up run so
   numba's kernels are loaded here as they are in a worker), and
2. as a sweep on a local cluster of ``--workers`` worker processes (:func:`poregas.sweep.run_sweep`),
   timing the cluster's start-up (spawned workers import poregas) apart from the runs.

It prints both wall times, the speed-up (serial / sweep, with and without the start-up), and the
engine's overhead per task, measured on its own: ``--tasks`` empty tasks through ``Engine.map`` on the
running cluster (wall time / tasks). Checks that the sweep's summaries equal the serial ones.

    NUMBA_THREADING_LAYER=omp NUMBA_NUM_THREADS=1 python benchmarks/sweep_speed.py --workers 2 --out /tmp/sweep_speed
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import time
from pathlib import Path


def _nothing(x: int) -> int:
    return x


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=24, help="runs of the sweep (a multiple of 3; default 24)")
    p.add_argument("--n", type=int, default=400, help="grains a run (default 400)")
    p.add_argument("--workers", type=int, default=2, help="worker processes of the local cluster (default 2)")
    p.add_argument("--tasks", type=int, default=200, help="empty tasks for the overhead per task (default 200)")
    p.add_argument("--out", default="/tmp/poregas-sweep-speed", help="scratch folder (emptied first)")
    args = p.parse_args()

    from poregas.sweep import Engine, execute_run, run_sweep, sweep_config

    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    seeds = list(range(1, args.runs // 3 + 1))
    config = sweep_config({"sweep": {"command": "drain", "grid": {
        "n": args.n, "distribution": "normal", "std": [0.1, 0.2, 0.3], "seed": seeds,
        "drain": {"sources": 3, "dc": 0}}}})
    print(f"{len(config.runs)} drain runs of {args.n} grains; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}")

    def task(run, folder):
        return {"run": run, "command": "drain", "folder": str(folder), "plots": True}

    execute_run(task(config.runs[0], out / "warm-up"))  # numba's kernels loaded here, as in a worker
    t0 = time.perf_counter()
    serial = [execute_run(task(r, out / "serial" / r.id)) for r in config.runs]
    t_serial = time.perf_counter() - t0
    print(f"one by one in this process: {t_serial:.1f} s ({t_serial / len(serial):.2f} s a run); load average "
          f"after it {os.getloadavg()[0]:.1f}")

    t0 = time.perf_counter()
    with Engine(workers=args.workers) as engine:
        t_start = time.perf_counter() - t0
        t1 = time.perf_counter()
        result = run_sweep(config, out / "sweep", engine=engine)
        t_sweep = time.perf_counter() - t1
        t2 = time.perf_counter()
        n_done = sum(1 for _ in engine.map(_nothing, range(args.tasks), name="empty"))
        t_empty = time.perf_counter() - t2
    total = time.perf_counter() - t0
    def numbers(record):  # the summaries without wall times
        return json.dumps({s: {k: v for k, v in d.items() if "seconds" not in k}
                           for s, d in record["summaries"].items()}, sort_keys=True)

    same = all(numbers(a) == numbers(b) for a, b in zip(serial, result.records))
    print(f"sweep on {args.workers} workers: cluster start {t_start:.1f} s, runs {t_sweep:.1f} s, total "
          f"{total:.1f} s; load average after it {os.getloadavg()[0]:.1f}")
    print(f"speed-up: {t_serial / t_sweep:.2f} x on the runs, {t_serial / (t_start + t_sweep):.2f} x with the "
          f"cluster's start")
    print(f"engine overhead: {1e3 * t_empty / n_done:.1f} ms a task ({n_done} empty tasks in {t_empty:.2f} s)")
    print(f"summaries of the sweep equal the serial ones: {same}")


if __name__ == "__main__":
    main()
