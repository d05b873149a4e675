"""Speed of poregas's parallel kernels under each numba threading layer, quiet and beside CPU hogs.

numba runs every ``prange`` kernel on a threading layer it picks from what is
installed: TBB first whenever a TBB runtime is present (``apt-get install
yade`` brings libtbb12; ``pip install tbb`` and conda do the same), then
OpenMP, then its own workqueue. This script measures, side by side in one run
(so the machine's load is shared by every figure), each representative job
in a fresh subprocess under ``NUMBA_THREADING_LAYER=omp``, ``workqueue`` and
``tbb``, with no layer named (``poregas``: what ``import poregas`` picks, see
``poregas.threads``), and OpenMP with libgomp's own spin waiting
(``omp-spin``, ``GOMP_SPINCOUNT=300000``; ``import poregas`` makes OpenMP
threads sleep at a barrier instead, ``OMP_WAIT_POLICY=PASSIVE``, unless the
user set either variable) or a short spin (``omp-spin10k``):

- ``micro``: one prange kernel (a Jacobi smoothing sweep, the shape of the
  level-set Euler step) called ``n_iter`` times from a jitted loop, per
  parallel region, for band sizes 10^3 .. 10^6: isolates the cost of one
  parallel region (the per-call price of the layer) from the work in it.
- ``pqs``: ``pqs_job(geometry="fracture2d", cycle="drainage")``, the first
  ``--pqs-steps`` curvature steps (the whole drainage is 23 steps; ``--pqs-geometry``
  names another built-in geometry).
- ``packing``: ``generate_packing(n=3000, seed=1)``.
- ``network``: ``extract_network`` of that pack (pack made before the clock).
- ``drainage``: ``drain(net, sources=5, seed=0)`` five times.
- ``dem``: ``DEMSimulation`` of the 3,000 grains squeezed 0.2 %, ``--dem-steps`` steps.

``--hogs 0 1 2`` also runs the jobs beside that many busy-loop processes
(``while True: pass``), started before and stopped after each measurement.
Every measurement repeats ``--repeat`` times, the layers interleaved round by
round; the table gives the median wall time, CPU time, the ratio to the best
layer of the same job and hog count, and the layer numba reports
(``numba.threading_layer()``). The load average (``uptime``) is printed with
the table: figures on a shared machine are only comparable inside one run.

    python benchmarks/threading_layers.py                       # everything
    python benchmarks/threading_layers.py --jobs micro --threads 1 2
    python benchmarks/threading_layers.py --jobs pqs --hogs 0 1 2 --pqs-steps 23
    python benchmarks/threading_layers.py --jobs pqs dem --hash  # sha256 of the outputs per layer/threads

Measured 2026-12-17 on the project's 2-core machine while other engineers ran
their jobs: load average 15-33 throughout, so wall times of one run vary up to
5x (``packing`` runs no parallel kernel at 2,000 grains, numba reports no
layer, and the same serial code took 3.0-15.9 s wall, 1.7-1.9 s CPU). Figures
come from one run each unless "median of 3"; read CPU time beside wall time.

Per parallel region of the micro kernel, 2 threads (load 19):

    layer                          1e3 cells  1e4      1e5      1e6    (us per region)
    poregas (omp, passive wait)       26.7    208.7    965.5   9413
    omp, libgomp's spin (300,000)  29521     2440    17375    44421
    omp, GOMP_SPINCOUNT=10000       3055     2822     4078    13462
    workqueue                        380      548     2029    15578
    tbb                              139      655     3653    19835
    beside 2 hogs: poregas 24.6 / 102 / 1122 / 37894; omp spin 3128 / 21275 / 19812 / 68322;
    tbb did not finish in 7 minutes (poregas: 35 s for the whole script)

Jobs, 2 threads (load 33 -> 14):

    job (size)                         poregas   omp spin   workqueue   tbb
    pqs slit2d, 3 steps (median of 3)   3.8 s     51.1 s       -        > 1800 s (timeout; omp 7.5 s, 1.0 s CPU)
    pqs fracture2d, 2 steps            270 s      181 s      244 s      > 900 s (timeout)
    network, 2,000 grains               5.3 s      5.1 s      6.0 s     5.8 s
    drainage, 5 x drain                 3.3 s      3.3 s      2.1 s     2.9 s
    dem, 2,000 grains, 1,000 steps      8.0 s    140.3 s      5.0 s     4.4 s  (CPU 1.2, 19.9, 1.6, 1.4 s)

When the load fell (``--jobs pqs --pqs-steps 2``, fracture2d, 2 threads):
at load 11, poregas 4.4 s against libgomp's spin 27.9 s (median of 2; CPU
1.4 s against 9.5 s); at load 6.5, beside 0 / 1 / 2 hogs, poregas 1.84 /
3.31 / 3.44 s (1.8x and 1.9x its quiet time), workqueue 4.16 / 9.05 / 12.06 s,
tbb > 150 s (timeout) quiet and beside one hog.

The same bytes everywhere (``--hash``, slit2d 3 PQS steps and 300 DEM steps of
1,000 grains): PQS sha256 7071640efc27bd95... under omp, workqueue and tbb with
1 thread and omp and workqueue with 2 (tbb with 2 threads did not finish in
1,800 s); DEM ba9a30d9d0e21de2... under all six.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

LAYERS = ("poregas", "omp", "workqueue", "tbb", "omp-spin", "omp-spin10k")
#: layer variants: OpenMP with libgomp's own spin waiting (300,000 turns, what poregas replaces with passive
#: waiting when the user sets neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT) and with a short spin
_VARIANTS = {"omp-spin": ("omp", {"GOMP_SPINCOUNT": "300000"}), "omp-spin10k": ("omp", {"GOMP_SPINCOUNT": "10000"})}
JOBS = ("micro", "pqs", "packing", "network", "drainage", "dem")

_PRELUDE = r"""
import hashlib, json, sys, time
import numpy as np
import poregas, numba

def layer():
    try:
        return numba.threading_layer()
    except ValueError:
        return None

def digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]

def report(seconds, cpu, **extra):
    print(json.dumps({"seconds": seconds, "cpu": cpu, "layer": layer(), "threads": numba.get_num_threads(),
                      "chosen": poregas.threading_layer_choice().reason, **extra}))

arg = json.loads(sys.argv[1])
"""

_WORKERS = {
    "micro": r"""
from numba import njit, prange

@njit(parallel=True)
def _sweep(src, dst):
    n = src.size
    for qq in prange(n):
        q = np.int64(qq)
        lo = q - 1 if q > 0 else q
        hi = q + 1 if q < n - 1 else q
        dst[q] = 0.25 * src[lo] + 0.5 * src[q] + 0.25 * src[hi]

@njit
def _many(src, dst, n_iter):
    for _ in range(n_iter):
        _sweep(src, dst)
        _sweep(dst, src)

per_region = {}
c0 = time.process_time()
t_all = time.perf_counter()
for m in (1000, 10000, 100000, 1000000):
    src = np.random.default_rng(0).random(m)
    dst = np.empty_like(src)
    _many(src, dst, 1)
    n_iter = max(5, int(2e7 // (m + 20000)))
    t0 = time.perf_counter()
    _many(src, dst, n_iter)
    per_region[m] = (time.perf_counter() - t0) / (2 * n_iter) * 1e6
report(time.perf_counter() - t_all, time.process_time() - c0, us_per_region=per_region)
""",
    "pqs": r"""
from poregas.levelset import PQSConfig, pqs_job
t0, c0 = time.perf_counter(), time.process_time()
res = pqs_job(PQSConfig(geometry=arg["pqs_geometry"], cycle="drainage", max_steps=arg["pqs_steps"])).result
sec, cpu = time.perf_counter() - t0, time.process_time() - c0
report(sec, cpu, sha=digest(res.phi, *[res.curve[k] for k in sorted(res.curve)]), steps=len(res.curve["sw"]))
""",
    "packing": r"""
from poregas.packing import generate_packing
generate_packing(n=200, seed=2)  # load the kernels
t0, c0 = time.perf_counter(), time.process_time()
pack = generate_packing(n=arg["n"], seed=1)
report(time.perf_counter() - t0, time.process_time() - c0, sha=digest(pack.centers, pack.radii))
""",
    "network": r"""
from poregas.network import extract_network
from poregas.packing import generate_packing
extract_network(generate_packing(n=200, seed=2))
pack = generate_packing(n=arg["n"], seed=1)
t0, c0 = time.perf_counter(), time.process_time()
net = extract_network(pack)
report(time.perf_counter() - t0, time.process_time() - c0, pores=int(net.n_pores))
""",
    "drainage": r"""
from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing
net = extract_network(generate_packing(n=arg["n"], seed=1))
drain(net, sources=5, seed=0)
t0, c0 = time.perf_counter(), time.process_time()
for _ in range(5):
    res = drain(net, sources=5, seed=0)
report(time.perf_counter() - t0, time.process_time() - c0, threshold=float(res.threshold_curvature))
""",
    "dem": r"""
from poregas.dem import DEMSimulation, Material
from poregas.packing import Box, generate_packing
pack = generate_packing(n=arg["n"], seed=1)
R, squeeze = 1e-3, 0.998
x = pack.centers * R * squeeze
box = Box(pack.box.lengths * R * squeeze, True)
vel = np.random.default_rng(0).normal(size=x.shape) * 1e-3
sim = DEMSimulation((x, pack.radii * R, box), Material(friction=0.5, local_damping=0.2), velocities=vel)
sim.prepare()
sim.advance(20)
t0, c0 = time.perf_counter(), time.process_time()
sim.advance(arg["dem_steps"])
sec, cpu = time.perf_counter() - t0, time.process_time() - c0
s = sim.state
report(sec, cpu, sha=digest(*[np.asarray(getattr(s, k)) for k in ("x", "v", "w", "f") if hasattr(s, k)]))
""",
}


def _env(layer: str, threads: int) -> dict:
    unset = ("NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT")
    env = {k: v for k, v in os.environ.items() if k not in unset}
    env["NUMBA_NUM_THREADS"] = str(threads)
    layer, extra = _VARIANTS.get(layer, (layer, {}))
    if layer != "poregas":
        env["NUMBA_THREADING_LAYER"] = layer
    env.update(extra)
    return env


def _hogs(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        p.kill()
    for p in procs:
        p.wait()


def measure(job: str, layer: str, threads: int, hogs: int, arg: dict, timeout: float) -> dict:
    """Run ``job`` in a fresh interpreter under ``layer`` with ``threads`` threads beside ``hogs`` busy loops."""
    procs = _hogs(hogs)
    try:
        time.sleep(0.2 if hogs else 0.0)
        run = subprocess.run([sys.executable, "-c", _PRELUDE + _WORKERS[job], json.dumps(arg)],
                             env=_env(layer, threads), check=False, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"seconds": float("inf"), "cpu": float("nan"), "layer": layer, "error": f"timeout {timeout:.0f} s"}
    finally:
        _stop(procs)
    if run.returncode != 0:
        return {"seconds": float("nan"), "cpu": float("nan"), "layer": layer, "error": run.stderr.strip()[-300:]}
    return json.loads(run.stdout.strip().splitlines()[-1])


def _median(rows: list[dict], key: str) -> float:
    vals = [r[key] for r in rows if isinstance(r.get(key), (int, float))]
    return statistics.median(vals) if vals else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", nargs="+", choices=JOBS, default=list(JOBS))
    ap.add_argument("--layers", nargs="+", choices=LAYERS, default=list(LAYERS[:4]))
    ap.add_argument("--threads", nargs="+", type=int, default=[2])
    ap.add_argument("--hogs", nargs="+", type=int, default=[0], help="busy-loop processes beside the PQS job")
    ap.add_argument("--hog-jobs", nargs="+", choices=JOBS, default=["pqs", "micro"])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--n", type=int, default=3000, help="grains for packing, network, drainage, dem")
    ap.add_argument("--pqs-steps", type=int, default=4)
    ap.add_argument("--pqs-geometry", default="fracture2d", help="a built-in PQS geometry (slit2d: a small one)")
    ap.add_argument("--dem-steps", type=int, default=2000)
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--hash", action="store_true", help="print the output sha256 of each run")
    args = ap.parse_args()
    arg = {"n": args.n, "pqs_steps": args.pqs_steps, "dem_steps": args.dem_steps, "pqs_geometry": args.pqs_geometry}

    print(f"start: load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} cores "
          f"(affinity {len(os.sched_getaffinity(0))}); {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}",
          flush=True)
    cases = [(job, threads, hogs) for job in args.jobs for threads in args.threads
             for hogs in (args.hogs if job in args.hog_jobs else [0])]
    results: dict[tuple, list[dict]] = {}
    for _ in range(args.repeat):
        for job, threads, hogs in cases:
            for layer in args.layers:  # the layers interleaved: the same load for each
                row = measure(job, layer, threads, hogs, arg, args.timeout)
                results.setdefault((job, threads, hogs, layer), []).append(row)
                extra = f" us/region {row['us_per_region']}" if "us_per_region" in row else ""
                extra += f" sha {row['sha']}" if args.hash and "sha" in row else ""
                print(f"  {job:9s} threads {threads} hogs {hogs} {layer:9s} -> {row.get('layer')}: "
                      f"{row['seconds']:8.2f} s wall {row['cpu']:8.2f} s cpu{extra}"
                      f"{'  ERROR ' + row['error'] if 'error' in row else ''}", flush=True)

    print(f"\nend: load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}; medians of {args.repeat}; "
          "ratio = wall / best layer's wall (same job, threads, hogs); quiet = wall / the same layer without hogs")
    print(f"{'job':9s} {'thr':>3s} {'hogs':>4s} {'layer':9s} {'numba':9s} {'wall s':>8s} {'cpu s':>8s} "
          f"{'ratio':>6s} {'quiet':>6s}  per region (us) at 1e3 1e4 1e5 1e6")
    for job, threads, hogs in cases:
        best = min(_median(results[(job, threads, hogs, la)], "seconds") for la in args.layers)
        for layer in args.layers:
            rows = results[(job, threads, hogs, layer)]
            wall = _median(rows, "seconds")
            quiet_rows = results.get((job, threads, 0, layer))
            quiet = wall / _median(quiet_rows, "seconds") if quiet_rows else float("nan")
            micro = ""
            if rows and "us_per_region" in rows[0]:
                keys = sorted(rows[0]["us_per_region"], key=int)
                micro = " ".join(f"{statistics.median(r['us_per_region'][k] for r in rows):8.1f}" for k in keys)
            print(f"{job:9s} {threads:3d} {hogs:4d} {layer:9s} {rows[0].get('layer')!s:9s} {wall:8.2f} "
                  f"{_median(rows, 'cpu'):8.2f} {wall / best:6.2f} {quiet:6.2f}  {micro}")


if __name__ == "__main__":
    main()
