"""DEM speed: particle-steps per second of the dry DEM on dense packs, serial and parallel kernels, 1 and 2 threads.

Dense 3D packs of spheres and 2D packs of disks from ``generate_packing``
(jammed, then squeezed by 0.2 % so every grain has contacts), friction 0.5,
rotation on, local damping 0.2, random velocities. Each measurement runs in a
fresh process with ``NUMBA_NUM_THREADS`` set, after a warm-up record (compile
and first neighbour list excluded); the figure is grains * steps / stepping time,
of wall time and of the process's CPU time (on a loaded shared machine the CPU
figure is the code's speed; with 2 threads CPU time adds both threads').

    python benchmarks/dem_speed.py                 # 10,000 spheres and disks, 1 and 2 threads
    python benchmarks/dem_speed.py --n 100000 --dims 3 --threads 1 --forms serial --steps 200
    python benchmarks/dem_speed.py --yade          # also YADE on the same packing (benchmarks/yade_dem.py)

``--yade`` calls ``yade_speed(packing_file, n_steps)`` from ``benchmarks/yade_dem.py``
(particle-steps per second of YADE's FrictMat + Law2_ScGeom_FrictPhys_CundallStrack on
the same file, one thread).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

_WORKER = r"""
import json, resource, sys, time
import numba
import numpy as np
from poregas.dem import DEMSimulation, Material, spatial_order
from poregas.packing import Box, read_packing

path, steps, form, order = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
pack = read_packing(path)
R = 1e-3
squeeze = 0.998
x = pack.centers * R * squeeze
if order == "cells":  # grains numbered cell by cell: neighbours close in memory
    perm = spatial_order(pack.centers, pack.radii, pack.box)
    x, pack = x[perm], type(pack)(pack.centers[perm], pack.radii[perm], pack.box)
box = Box(pack.box.lengths * R * squeeze, True)
rng = np.random.default_rng(0)
mat = Material(friction=0.5, local_damping=0.2)
sim = DEMSimulation((x, pack.radii * R, box), mat, velocities=rng.normal(size=x.shape) * 1e-3,
                    parallel=(form == "parallel"))
sim.prepare()
sim.advance(20)  # warm-up: compile / load the kernels, first rebuilds
t0, c0 = time.perf_counter(), time.process_time()
row = sim.advance(steps)
sec, cpu = time.perf_counter() - t0, time.process_time() - c0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
try:
    layer = numba.threading_layer()
except ValueError:
    layer = None
print(json.dumps({"n": sim.n, "dim": sim.dim, "steps": steps, "seconds": sec, "threads": numba.get_num_threads(),
                  "form": form, "particle_steps_per_second": sim.n * steps / sec, "cpu_seconds": cpu,
                  "per_cpu_second": sim.n * steps / cpu, "pairs": int(len(sim.state.pint)),
                  "contacts": row["n_contacts"], "coordination": row["coordination"], "max_rss_mb": rss,
                  "threading_layer": layer}))
"""


def _packing_file(n: int, dim: int, folder: Path) -> Path:
    from poregas.packing import generate_packing, write_packing

    path = folder / f"dense_{dim}d_{n}.xyzr"
    if not path.exists():
        write_packing(path, generate_packing(n=n, dim=dim, seed=1))
    return path


def _measure(path: Path, steps: int, threads: int, form: str, order: str) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "NUMBA_THREADING_LAYER": "omp"}
    out = subprocess.run([sys.executable, "-c", _WORKER, str(path), str(steps), form, order], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--dims", type=int, nargs="+", default=[3, 2])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--forms", nargs="+", default=["serial", "parallel"], choices=["serial", "parallel"])
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--order", default="file", choices=["file", "cells"],
                    help="grain numbering: as generated (random in space) or cell by cell")
    ap.add_argument("--folder", default=None, help="where the packing files are kept (default: a temp folder)")
    ap.add_argument("--yade", action="store_true", help="also time YADE on the same packing (benchmarks/yade_dem.py)")
    args = ap.parse_args(argv)
    folder = Path(args.folder or tempfile.mkdtemp(prefix="dem_speed_"))
    folder.mkdir(parents=True, exist_ok=True)
    print("M particle-steps per second of wall time (and per CPU second: the machine is shared)")
    print(f"{'dim':>3} {'n':>7} {'form':>8} {'thr':>3} {'layer':>6} {'wall':>7} {'cpu':>7} {'pairs':>8} {'Z':>5} "
          f"{'RSS MB':>7}")
    for dim in args.dims:
        path = _packing_file(args.n, dim, folder)
        for form in args.forms:
            for threads in args.threads:
                if form == "serial" and threads > 1 and 1 in args.threads:
                    continue  # the serial form does not use threads
                m = _measure(path, args.steps, threads, form, args.order)
                print(f"{dim:>3} {m['n']:>7} {form:>8} {threads:>3} {str(m['threading_layer']):>6} "
                      f"{m['particle_steps_per_second'] / 1e6:7.3f} {m['per_cpu_second'] / 1e6:7.3f} {m['pairs']:>8} "
                      f"{m['coordination']:5.2f} "
                      f"{m['max_rss_mb']:7.0f}", flush=True)
        if args.yade and dim == 3:
            sys.path.insert(0, str(Path(__file__).parent))
            from yade_dem import yade_speed  # owned by the YADE comparison

            print(f"YADE {dim}D {args.n}: {yade_speed(str(path), args.steps, scale=1e-3, compress=0.002, velocity_std=1e-3, seed=0, local_damping=0.2) / 1e6:.3f} M particle-steps/s (1 thread)")


if __name__ == "__main__":
    main()
