"""The north star: a periodic sediment through pack -> network -> drainage, timed stage by stage.

    python benchmarks/bench_north_star.py [--n 1000000] [--std 0.3] [--seed 1]

Each stage is the public API of DESIGN.md (``generate_packing``, ``extract_network``,
``drain``) on one process. Reported per stage: wall time, process CPU time and the
peak resident memory of the process so far (VmHWM). The target is under ten
minutes in all for a million grains on two cores.
"""

from __future__ import annotations

import argparse
import time


def peak_memory_gb() -> float:
    """Peak resident set size of this process (Linux VmHWM), in GB."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1e6
    return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="grains (default 10^6)")
    ap.add_argument("--std", type=float, default=0.0, help="std/mean of a lognormal radius (0 = equal spheres)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    from poregas.drainage import drain
    from poregas.network import extract_network
    from poregas.packing import generate_packing

    # warm the numba kernels on a small case so compile time is not counted
    small = generate_packing(300, seed=0)
    drain(extract_network(small), sources=2, seed=0)

    rows = []
    t_all = time.perf_counter()

    def stage(name, fn):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        rows.append((name, time.perf_counter() - t0, time.process_time() - c0, peak_memory_gb()))
        print(f"{name:>8}: {rows[-1][1]:8.1f} s wall {rows[-1][2]:8.1f} s CPU  peak {rows[-1][3]:5.2f} GB", flush=True)
        return out

    kw = {"distribution": "lognormal", "std": args.std} if args.std > 0 else {}
    pack = stage("pack", lambda: generate_packing(args.n, seed=args.seed, progress=True, **kw))
    net = stage("network", lambda: extract_network(pack, progress=True))
    res = stage("drain", lambda: drain(net, sources=5, seed=args.seed))
    total = time.perf_counter() - t_all
    print(f"\nN = {pack.n} grains, porosity {pack.porosity:.4f}, {net.n_pores} pores, {net.n_throats} throats")
    print(f"threshold C = {res.threshold_curvature:.2f}, Sw_irr = {res.sw_irreducible:.3f}")
    print(f"total {total:.1f} s ({total / 60:.1f} min), peak memory {peak_memory_gb():.2f} GB")


if __name__ == "__main__":
    main()
