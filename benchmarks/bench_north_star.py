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

Measured 2026-12-17, 2 threads, numba layer omp, the machine shared by about
six engineers (load 17-18 through the runs: wall times measure the load, CPU
times are inflated by it); equal spheres, generated (seed 1) at 10^4 and 10^5,
the real random 10^6 pack of another engineer read at 10^6
(``north_star_runs.jsonl``, ``north_star_cost.png``; tiled and old-code runs
stay in the record, labelled, and are not drawn):

    python benchmarks/bench_north_star.py --sizes 10000 100000 --record north_star_runs.jsonl
    python benchmarks/bench_north_star.py --pack /tmp/pack1e6/pack_1000000_equal_seed0.npz --record north_star_runs.jsonl
    python benchmarks/bench_north_star.py --plot north_star_cost.png --record north_star_runs.jsonl

          N     pores  pack         network delaunay  drain       network regular  peak     total wall
     10,000    61,018  5.2 (53)     2.1 s CPU (21 s)  0.2 (1.8)   1.7 (14)         0.29 GB  1.5 min
    100,000   611,049  101.3 (570)  20.2 (159)        4.2 (51)    20.7 (287)       1.03 GB  17.8 min
  1,000,000 6,110,864  read         238.6 (1,211)     61.9 (618)  214.6 (1,274)    6.24 GB  52.4 min

CPU per grain: slope +0.29 (pack), +0.02 (Delaunay network), +0.05 (regular),
+0.22 (drain); threshold C 6.05-6.10, Sw_irr 0.174-0.175. The code before
(cc8fef2) on the same 10^6 pack, load 5-18: network 177.7 s CPU (825 s
wall), drain 45.7 (232), regular 183.8 (1,129), 6.28 GB, 36.6 min. The 10^6
networks now come from 2 slabs (the same cells in another order, so the 5
random source pores differ: threshold 6.05 against 6.15).
"""

from __future__ import annotations

import argparse
import contextlib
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
    split: dict[str, float] = {}
    with drain_split(split):
        res = stage("drain", lambda: drain(net, sources=5, seed=seed))
    rows[-1]["split_wall_s"] = split
    print("    drain split (wall s): " + ", ".join(f"{k.strip('_')} {v:.1f}" for k, v in split.items()), flush=True)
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
    print(f"\nN = {pack.n} grains, porosity {pack.porosity:.4f}, {summary[0]} pores, {summary[1]} throats")
    print(f"threshold C = {summary[2]:.2f}, Sw_irr = {summary[3]:.3f}")
    print(
        f"total {total:.1f} s ({total / 60:.1f} min), peak memory {out['peak_gb']:.2f} GB; numba layer "
        f"{out['layer']}, {out['threads']} threads; load average {load0:.1f} -> {out['load_end']:.1f} "
        f"on {os.cpu_count()} cores"
    )
    return out


def newest_per_size(results: list[dict]) -> list[dict]:
    """The last recorded untiled, unlabelled run of each N, by increasing N.

    Tiled packs and runs labelled as another code or input stay in the record
    and are not drawn; of several runs of one size the newest (latest in the
    file) is drawn.
    """
    newest = {r["n"]: r for r in results if r.get("tiled", 1) == 1 and "label" not in r}
    return [newest[n] for n in sorted(newest)]


#: the parts of ``drain`` timed by :func:`drain_split` (module, function)
DRAIN_PARTS = (
    ("quasistatic", "_check_network"),
    ("quasistatic", "_renumbering"),
    ("_kernels", "throat_ranks"),
    ("quasistatic", "_graph"),
    ("_kernels", "invasion_order"),
    ("_kernels", "trapping_pass"),
    ("_kernels", "connected_until"),
    ("quasistatic", "drainage_curve"),
    ("quasistatic", "_wrap_step"),
    ("quasistatic", "_irreducible"),
)


@contextlib.contextmanager
def drain_split(seconds: dict):
    """Time the parts of ``drain`` (wall seconds into ``seconds``) by wrapping them for the duration.

    The renumbering runs beside the throat ranks, and the curve beside the gas
    wrap and the irreducible saturation, in two threads: their wall times overlap.
    """
    import poregas.drainage._kernels as kern
    import poregas.drainage.quasistatic as quasi

    mods = {"quasistatic": quasi, "_kernels": kern}
    saved = []
    for mod_name, name in DRAIN_PARTS:
        mod = mods[mod_name]
        fn = getattr(mod, name, None)
        if fn is None:
            continue

        def timed(*a, _fn=fn, _name=name, **k):
            t0 = time.perf_counter()
            try:
                return _fn(*a, **k)
            finally:
                seconds[_name] = seconds.get(_name, 0.0) + time.perf_counter() - t0

        saved.append((mod, name, fn))
        setattr(mod, name, timed)
    try:
        yield seconds
    finally:
        for mod, name, fn in saved:
            setattr(mod, name, fn)


def plot(results: list[dict], path: str) -> None:
    """CPU seconds per grain of each stage against N (log-log), with the fitted slopes in the legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    results = newest_per_size(results)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    # a pack that was read (or tiled) is no packing cost: only generated packs are drawn
    stages = list(dict.fromkeys(x["stage"] for r in results for x in r["rows"] if not x["stage"].startswith("pack (")))
    for s in stages:
        have = [r for r in results if any(x["stage"] == s for x in r["rows"])]
        n = np.array([r["n"] for r in have], float)
        cost = np.array([next(x["cpu_s"] for x in r["rows"] if x["stage"] == s) for r in have]) / n
        slope = np.polyfit(np.log(n), np.log(cost), 1)[0] if len(n) > 1 else float("nan")
        ax.loglog(n, cost * 1e6, "o-", label=f"{s} (slope {slope:+.2f})")
    ax.set_xlabel("grains N")
    ax.set_ylabel("CPU time per grain (µs)")
    r = results[-1]
    loads = ", ".join(f"{x['load_start']:.1f}" for x in results)
    ax.set_title(
        f"pack → network → drain, {r['threads']} threads ({r['layer']})\nnewest run of each N; load at its start {loads}",
        fontsize=9,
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
    ap.add_argument("--plot", help="draw the cost per grain of the recorded runs into this file")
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
            results = sorted((json.loads(line) for line in fh if line.strip()), key=lambda r: r["n"])
        plot(results, args.plot)
        print(f"plot: {args.plot} ({len(results)} runs from {args.record})")


if __name__ == "__main__":
    main()
