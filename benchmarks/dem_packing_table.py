"""Porosity, coordination and drainage threshold of DEM-compacted packs against friction.

For equal spheres at several friction coefficients, and for one row of each of
Table 1's five distributions (poregas.packing.TABLE1: S0 1.02, 1.25, 1.42, 1.64,
1.53) at mu = 0 and 0.5, beside the frictionless FIRE jammed pack of the same
grains and seed: ``generate_packing(method="dem", friction=mu)``, then the
periodic network and quasi-static drainage (``drain(net, sources=3)``) for the
threshold curvature C = kappa R_avg. One numba thread by default.

    NUMBA_NUM_THREADS=1 NUMBA_THREADING_LAYER=omp python benchmarks/dem_packing_table.py [--n 500] [--seeds 1 2] [--mu 0]

Prints a Markdown table (one row per pack and seed, then the means): the packing's
wall seconds and CPU seconds (``time.process_time``, all threads of this process),
with the load average at the start of the run (the machine may be shared).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from poregas.dem.compaction import coordination_number
from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import TABLE1, generate_packing
from poregas.threads import threading_layer

EQUAL_MU = (0.0, 0.2, 0.5, 1.0)
TABLE_MU = (0.0, 0.5)


def _cases(equal: bool = True, min_sorting: float = 0.0, packs=None):
    if equal:
        yield "equal spheres", None, None, EQUAL_MU
    seen = set()
    for row in TABLE1:
        s0 = round(row.sorting, 1)
        if s0 in seen or row.sorting < min_sorting or (packs is not None and row.packing not in packs):
            continue
        seen.add(s0)
        yield f"Table 1 pack {row.packing} (S0 {row.sorting})", row.distribution(), row.mean_radius, TABLE_MU


def _measure(n, dist, mean_radius, seed, method, mu):
    kw = {"distribution": dist} if dist is not None else {}
    if mean_radius is not None:
        kw["mean_radius"] = mean_radius
    t0, c0 = time.perf_counter(), time.process_time()
    if method == "dem":
        pack = generate_packing(n, seed=seed, method="dem", friction=mu, **kw)
    else:
        pack = generate_packing(n, seed=seed, **kw)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    res = drain(extract_network(pack), sources=3, seed=seed)
    z = coordination_number(pack) if method == "dem" else float("nan")
    return pack.porosity, z, res.threshold_curvature, seconds, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--skip-equal", action="store_true", help="only Table 1's distributions")
    ap.add_argument("--min-sorting", type=float, default=0.0, help="only Table 1 rows of at least this S0")
    ap.add_argument("--packs", type=int, nargs="+", default=None,
                    help="only these Table 1 packs (numbers as in poregas.packing.TABLE1, e.g. 52 56)")
    ap.add_argument("--mu", type=float, nargs="+", default=None,
                    help="only these friction coefficients of the DEM rows (default: all; the jam row is kept)")
    args = ap.parse_args()
    import numba

    print(f"n = {args.n}, seeds {args.seeds}, numba {numba.get_num_threads()} thread(s), "
          f"load average {os.getloadavg()[0]:.1f}")
    print("| pack | method | mu | porosity | coordination | drainage threshold C | seconds (packing) | CPU seconds |")
    print("|---|---|---|---|---|---|---|---|")
    for name, dist, mean_radius, mus in _cases(not args.skip_equal, args.min_sorting, args.packs):
        mus = [m for m in mus if args.mu is None or m in args.mu]
        for method, mu in [("jam", None)] + [("dem", m) for m in mus]:
            vals = []
            for seed in args.seeds:
                try:
                    vals.append(_measure(args.n, dist, mean_radius, seed, method, mu))
                except ValueError as exc:
                    print(f"| {name} | {method} | {mu} | failed: {exc} |||||")
                    continue
            if not vals:
                continue
            a = np.array(vals)
            mean, spread = a.mean(axis=0), a.std(axis=0)
            print(f"| {name} | {method} | {'-' if mu is None else mu} | {mean[0]:.4f} ± {spread[0]:.4f} | "
                  f"{mean[1]:.2f} | {mean[2]:.2f} ± {spread[2]:.2f} | {mean[3]:.0f} | {mean[4]:.0f} |", flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.1f}; numba threading layer {threading_layer()}")


if __name__ == "__main__":
    main()
