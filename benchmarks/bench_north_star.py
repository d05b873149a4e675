"""The north star: a periodic sediment through pack -> network -> drainage, timed stage by stage.

    python benchmarks/bench_north_star.py [--n 1000000] [--std 0.3] [--seed 1]
    python benchmarks/bench_north_star.py --sizes 10000 100000 1000000 --plot cost_per_grain.png
    python benchmarks/bench_north_star.py --n 1000000 --pack pack15625.npz --tile 4   # input not generated

Each stage is the public API of DESIGN.md (``generate_packing``, ``extract_network``
in both tessellations, ``drain`` with rings and all observables) in one process.
Reported per stage: wall time, process CPU time (all threads) and the peak
resident memory of the process so far (VmHWM), with numba's threading layer and
thread count and the load average at the start and end. The target is under ten
minutes in all for a million grains on two cores.

``--sizes`` runs each size in a fresh process and draws the CPU seconds per
grain of every stage against N on one log-log plot, with the fitted slope of
log(cost per grain) against log(N) (0 = linear cost). ``--pack FILE --tile K``
replaces the packing stage by reading a periodic pack and repeating it K x K x K
times (a valid periodic pack, not a new random one: the row says so).

Measured 2026-12-17 after the geometry kernels and the Morton renumbering of
drain (2 threads, numba layer omp, the machine shared by about six engineers,
load average 14-22 during the 10^6 run, 8-9 for the others; a
generate_packing pack of 15,625 grains, lognormal std/mean 0.3, seed 1,
porosity 0.3329, read and tiled 2^3 and 4^3: no real 10^6-grain pack existed
by 16:15; ``north_star_runs.jsonl``, ``north_star_cost.png``):

    python benchmarks/bench_north_star.py --pack pack15625.npz --tile K --record north_star_runs.jsonl
    python benchmarks/bench_north_star.py --plot north_star_cost.png --record north_star_runs.jsonl

          N     pores  network delaunay   drain         network regular  peak    load
     15,625    96,197   3.9 s CPU (5.8 s)   0.5 (0.7)     3.2 (5.9)     0.33 GB  8.4
    125,000   769,576  27.0 (40.7)          4.4 (6.4)    23.4 (34.8)    1.00 GB  9.2-8.3
  1,000,000 6,156,608  207.6 (1,364)       49.5 (255)   191.5 (603)     5.99 GB  13.6-22-9.5

CPU per grain: slope -0.04 (Delaunay network), -0.02 (regular), +0.13 (drain);
threshold C 5.35-5.40 and Sw_irr 0.164 at every size (tiles of one pack).
Before (same kind of input, load 20-8.5): 257 s CPU (1,460 s wall) Delaunay,
45.5 s drain, 254 s regular, 6.74 GB peak. CPU times under this load are
inflated and vary by 10-20 % between runs; the side-by-side comparisons are
in DESIGN.md / benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time


def peak_memory_gb() -> float:
    """Peak resident set size of this process (Linux VmHWM), in GB."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1e6
    return float("nan")


def run(n: int, std: float, seed: int, pack_file: str | None, k: int) -> dict:
    """The pipeline at one size in this process; prints each stage and returns the rows."""
    import numba

    from poregas.drainage import drain
    from poregas.network import extract_network
    from poregas.packing import generate_packing, read_packing
    from poregas.threads import threading_layer

    # warm the numba kernels on a small case so compile time is not counted
    small = generate_packing(300, seed=0)
    for tess in ("delaunay", "regular"):
        drain(extract_network(small, tessellation=tess), sources=2, seed=0)

    rows = []
    load0 = os.getloadavg()[0]
    t_all = time.perf_counter()

    def stage(name, fn):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        rows.append(
            {
                "stage": name,
                "wall_s": time.perf_counter() - t0,
                "cpu_s": time.process_time() - c0,
                "peak_gb": peak_memory_gb(),
            }
        )
        r = rows[-1]
        print(
            f"{name:>16}: {r['wall_s']:8.1f} s wall {r['cpu_s']:8.1f} s CPU  peak {r['peak_gb']:5.2f} GB",
            flush=True,
        )
        return out

    if pack_file:
        from bench_network import tile

        pack = stage(
            "pack (read)" if k == 1 else f"pack (read, tiled {k}^3)",
            lambda: tile(read_packing(pack_file), k),
        )
    else:
        kw = {"distribution": "lognormal", "std": std} if std > 0 else {}
        pack = stage("pack", lambda: generate_packing(n, seed=seed, **kw))
    net = stage("network delaunay", lambda: extract_network(pack))
    res = stage("drain", lambda: drain(net, sources=5, seed=seed))
    summary = (net.n_pores, net.n_throats, res.threshold_curvature, res.sw_irreducible)
    net = res = None  # release the Delaunay network before the regular one
    stage("network regular", lambda: extract_network(pack, tessellation="regular"))
    total = time.perf_counter() - t_all
    out = {
        "n": pack.n,
        "porosity": pack.porosity,
        "n_pores": summary[0],
        "n_throats": summary[1],
        "threshold_c": summary[2],
        "sw_irreducible": summary[3],
        "total_wall_s": total,
        "peak_gb": peak_memory_gb(),
        "layer": threading_layer(),
        "threads": numba.get_num_threads(),
        "load_start": load0,
        "load_end": os.getloadavg()[0],
        "rows": rows,
        "tiled": k if pack_file else 1,
        "pack": pack_file or "generated",
    }
    print(
        f"\nN = {pack.n} grains, porosity {pack.porosity:.4f}, {summary[0]} pores, {summary[1]} throats"
    )
    print(f"threshold C = {summary[2]:.2f}, Sw_irr = {summary[3]:.3f}")
    print(
        f"total {total:.1f} s ({total / 60:.1f} min), peak memory {out['peak_gb']:.2f} GB; numba layer "
        f"{out['layer']}, {out['threads']} threads; load average {load0:.1f} -> {out['load_end']:.1f} "
        f"on {os.cpu_count()} cores"
    )
    return out


def plot(results: list[dict], path: str) -> None:
    """CPU seconds per grain of each stage against N (log-log), with the fitted slopes in the legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    # tiled packs and runs labelled as another code or input are kept in the record, not drawn
    results = [r for r in results if r.get("tiled", 1) == 1 and "label" not in r]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    # a pack that was read (or tiled) is no packing cost: only generated packs are drawn
    stages = list(
        dict.fromkeys(
            x["stage"]
            for r in results
            for x in r["rows"]
            if not x["stage"].startswith("pack (")
        )
    )
    for s in stages:
        have = [r for r in results if any(x["stage"] == s for x in r["rows"])]
        n = np.array([r["n"] for r in have], float)
        cost = (
            np.array(
                [next(x["cpu_s"] for x in r["rows"] if x["stage"] == s) for r in have]
            )
            / n
        )
        slope = (
            np.polyfit(np.log(n), np.log(cost), 1)[0] if len(n) > 1 else float("nan")
        )
        ax.loglog(n, cost * 1e6, "o-", label=f"{s} (slope {slope:+.2f})")
    ax.set_xlabel("grains N")
    ax.set_ylabel("CPU time per grain (µs)")
    r = results[-1]
    ax.set_title(
        f"pack → network → drain, {r['threads']} threads ({r['layer']})", fontsize=10
    )
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="grains (default 10^6)")
    ap.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        help="run each size in a fresh process, then plot",
    )
    ap.add_argument(
        "--plot", help="draw the cost per grain of the recorded runs into this file"
    )
    ap.add_argument(
        "--record",
        default="north_star_runs.jsonl",
        help="JSON lines file the runs are appended to",
    )
    ap.add_argument(
        "--std",
        type=float,
        default=0.0,
        help="std/mean of a lognormal radius (0 = equal spheres)",
    )
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--pack", help="read this periodic pack instead of generating one")
    ap.add_argument(
        "--tile",
        type=int,
        default=1,
        metavar="K",
        help="with --pack: repeat it K x K x K times",
    )
    args = ap.parse_args()
    if args.tile < 1 or (args.tile > 1 and not args.pack):
        raise SystemExit("--tile needs --pack and must be >= 1")
    if args.sizes:
        for n in args.sizes:
            cmd = [
                sys.executable,
                __file__,
                "--n",
                str(n),
                "--std",
                str(args.std),
                "--seed",
                str(args.seed),
                "--record",
                args.record,
            ]
            if subprocess.run(cmd, check=False).returncode != 0:
                print(f"N = {n} failed")
    elif not args.plot:
        out = run(args.n, args.std, args.seed, args.pack, args.tile)
        with open(args.record, "a") as fh:
            fh.write(json.dumps(out) + "\n")
    if args.plot:
        with open(args.record) as fh:
            results = sorted(
                (json.loads(line) for line in fh if line.strip()), key=lambda r: r["n"]
            )
        plot(results, args.plot)
        print(f"plot: {args.plot} ({len(results)} runs from {args.record})")


if __name__ == "__main__":
    main()
