"""Benchmark: poregas.generate_packing against spheropack 0.2 (event-driven Lubachevsky–Stillinger).

Same N and the same radii for both codes. spheropack runs with ``density="max"``
and its ``Jammed`` criterion (quasi-static compression to jamming), bounded by a
``Timeout``; a run stopped by the timeout is reported as such.

Run::

    python benchmarks/bench_packing.py              # 5,000 mono, 5,000 lognormal 0.3, 7,000 polydisperse
    python benchmarks/bench_packing.py --big        # also 100,000 equal spheres (poregas only)
    python benchmarks/bench_packing.py --no-spheropack --big
    python benchmarks/bench_packing.py --only 1000000 [--std 0.3]   # one large pack: wall, CPU, peak RSS
    python benchmarks/bench_packing.py --memory 10000 [--std 0.5]    # peak memory per grain (the refusal's basis)
    python benchmarks/bench_packing.py --porosity                    # packs at prescribed porosities, 2,000 grains
    python benchmarks/bench_packing.py --scaling 10000 100000 1000000 [--std 0.5] [--threads 1 2] [--save DIR [--tag T]]
        # cost per grain against N, CPU and wall, one and two threads (speed-up), packs saved as .npz

Wall-clock and CPU (process) time are both printed: on a shared machine the CPU
time is the fairer figure. numba compilation (cached afterwards) is excluded by a
warm-up on a small pack.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from poregas.packing.distributions import make_distribution
from poregas.packing.generate import generate_packing
from poregas.packing.packing import Packing


def _row(case: str, code: str, pack: Packing, seconds: float, cpu: float, status: str) -> dict:
    return {
        "case": case,
        "code": code,
        "n": pack.n,
        "seconds": seconds,
        "cpu": cpu,
        "phi": 1 - pack.porosity,
        "mean": pack.mean_radius,
        "std": pack.std_radius,
        "porosity": pack.porosity,
        "s0": pack.trask_sorting,
        "overlap": pack.max_overlap,
        "status": status,
    }


def run_poregas(case: str, radii: np.ndarray, seed: int) -> dict:
    t, c = time.perf_counter(), time.process_time()
    pack = generate_packing(radii=radii, seed=seed)
    return _row(case, "poregas", pack, time.perf_counter() - t, time.process_time() - c, "jammed")


def run_spheropack(case: str, radii: np.ndarray, seed: int, timeout: float) -> dict:
    import spheropack as sp

    t, c = time.perf_counter(), time.process_time()
    res = sp.pack(
        radii=radii,
        container=sp.PeriodicBox(1.0),
        density="max",
        stop=[sp.stop.Jammed(), sp.stop.Timeout(timeout)],
        seed=seed,
    )
    seconds, cpu = time.perf_counter() - t, time.process_time() - c
    lengths = np.asarray(res.container.lengths, float)
    from poregas.packing.box import Box

    pack = Packing(np.asarray(res.positions, float), np.asarray(res.radii, float), Box(lengths, periodic=True))
    return _row(case, "spheropack", pack, seconds, cpu, str(res.status))


def peak_rss_gb() -> float:
    """Peak resident set size of this process (Linux VmHWM), GB."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1e6
    return float("nan")


def run_only(n: int, std: float, seed: int) -> None:
    import numba

    generate_packing(300, seed=0)  # numba warm-up
    kw = {"distribution": "lognormal", "std": std} if std > 0 else {}
    t, c = time.perf_counter(), time.process_time()
    pack = generate_packing(n, seed=seed, progress=True, **kw)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    print(
        f"N = {n} ({'lognormal std/mean ' + str(std) if std > 0 else 'equal spheres'}), "
        f"{numba.get_num_threads()} threads: {wall:.1f} s wall, {cpu:.1f} s CPU, phi {1 - pack.porosity:.4f}, "
        f"max overlap {pack.max_overlap:.1e}, peak RSS {peak_rss_gb():.2f} GB",
        flush=True,
    )


def _scaling_row(n: int, std: float, seed: int, force_tol: float | None, save: str | None, tag: str = "") -> dict:
    """One pack in this process: wall and CPU seconds, peak RSS, porosity, largest overlap (and the pack saved)."""
    import os

    import numba

    from poregas.packing import write_packing

    kw = {"distribution": "normal", "std": std} if std > 0 else {}
    if force_tol is not None:
        kw["force_tol"] = force_tol
    generate_packing(300, seed=0, **kw)  # numba warm-up (serial kernels)
    generate_packing(20_000, seed=0, **kw)  # and the threaded ones
    load = os.getloadavg()[0]
    t, c = time.perf_counter(), time.process_time()
    pack = generate_packing(n, seed=seed, **kw)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    if save:
        os.makedirs(save, exist_ok=True)
        name = f"pack_{n}_{'normal' + str(std) if std > 0 else 'equal'}_seed{seed}{tag}.npz"
        write_packing(os.path.join(save, name), pack)
    return {
        "n": n,
        "std": std,
        "wall": wall,
        "cpu": cpu,
        "rss": peak_rss_gb(),
        "porosity": pack.porosity,
        "overlap": pack.max_overlap,
        "threads": numba.get_num_threads(),
        "layer": numba.threading_layer(),
        "load": [load, os.getloadavg()[0]],
    }


def run_scaling(
    sizes: list[int],
    std: float,
    seed: int,
    force_tol: float | None,
    threads: list[int],
    save: str | None,
    tag: str = "",
) -> None:
    """Each size and thread count in a fresh process (peak RSS is per process); cost per grain and its log-log slope
    for each thread count; with several thread counts the speed-up (wall of the first / wall of each)."""
    import json
    import os
    import subprocess
    import sys

    rows = {t: [] for t in threads}
    for n in sizes:
        for nt in threads:
            code = (
                f"import json, sys; sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r}); "
                f"import bench_packing as b; "
                f"print(json.dumps(b._scaling_row({n}, {std}, {seed}, {force_tol}, {save!r}, {tag!r})))"
            )
            env = dict(os.environ, NUMBA_NUM_THREADS=str(nt))
            run = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, env=env)
            if run.returncode != 0:
                raise SystemExit(f"N = {n}, {nt} threads failed:\n{run.stderr}")
            r = json.loads(run.stdout.strip().splitlines()[-1])
            rows[nt].append(r)
            speed = f"  speed-up {rows[threads[0]][-1]['wall'] / r['wall']:.2f}x" if nt != threads[0] else ""
            print(
                f"N {n:8d} {'normal std/mean ' + str(std) if std > 0 else 'equal spheres'}: {r['threads']} threads "
                f"({r['layer']}): {r['cpu']:8.1f} s CPU {r['wall']:8.1f} s wall  {r['cpu'] / n * 1e6:6.1f} us CPU "
                f"per grain  peak RSS {r['rss']:.2f} GB  porosity {r['porosity']:.4f}  max overlap "
                f"{r['overlap']:.1e} R  load {r['load'][0]:.1f} -> {r['load'][1]:.1f}{speed}",
                flush=True,
            )
            print("    " + _verdict(r), flush=True)
    for nt in threads:
        if len(rows[nt]) > 1:
            n = np.log([r["n"] for r in rows[nt]])
            slope = np.polyfit(n, np.log([r["cpu"] / r["n"] for r in rows[nt]]), 1)[0]
            print(f"{nt} threads: log-log slope of CPU per grain against N: {slope:.2f} (0 = linear cost)")


#: Issue 16's targets of a 10^6 pack: porosity (equal spheres / std/mean 0.5), largest overlap, wall, memory.
_TARGETS = {"porosity": {0.0: 0.37, 0.5: 0.34}, "overlap": 1e-3, "wall": 300.0, "rss": 4.0}


def _verdict(r: dict) -> str:
    """Each of issue 16's targets for this row: the figure, the bound and met / NOT met."""
    bound = _TARGETS["porosity"].get(r["std"])
    checks = [
        ("porosity", r["porosity"], bound),
        ("max overlap / R", r["overlap"], _TARGETS["overlap"]),
        ("wall s", r["wall"], _TARGETS["wall"]),
        ("peak RSS GB", r["rss"], _TARGETS["rss"]),
    ]
    return "targets: " + "; ".join(
        f"{name} {value:.4g} <= {limit:g} {'met' if value <= limit else 'NOT met'}"
        for name, value, limit in checks
        if limit is not None
    )


def run_memory(n: int, std: float, seed: int) -> None:
    """Peak memory per grain above the warmed-up interpreter (run one size per process)."""
    kw = {"distribution": "normal", "std": std} if std > 0 else {}
    generate_packing(300, seed=0, **kw)  # numba warm-up
    base = peak_rss_gb()
    pack = generate_packing(n, seed=seed, **kw)
    per_grain = (peak_rss_gb() - base) * 1e9 / n
    print(
        f"N = {pack.n} ({'normal std/mean ' + str(std) if std > 0 else 'equal spheres'}): peak RSS "
        f"{per_grain:.0f} B per grain above the interpreter ({base:.2f} GB)",
        flush=True,
    )


def _pairs_per_grain(pack: Packing, gap: float) -> float:
    pairs, _ = pack.pairs_within(gap * pack.mean_radius)
    return 2.0 * len(pairs) / pack.n


def run_porosity(n: int, seeds: tuple[int, ...]) -> None:
    """Time, porosity reached, largest overlap and contacts per grain at prescribed porosities."""
    generate_packing(300, seed=0)
    generate_packing(300, seed=0, porosity=0.4)  # numba warm-up
    print(
        f"{'case':22s} {'seed':>4s} {'target':>7s} {'cpu s':>6s} {'porosity - target':>18s} {'overlap/R':>9s} "
        f"{'z(1e-6 R)':>9s} {'z(0.01 R)':>9s}"
    )
    for case, kw in (("equal spheres", {}), ("normal std/mean 0.5", {"distribution": "normal", "std": 0.5})):
        for seed in seeds:
            for target in (None, 0.36, 0.38, 0.40, 0.45):
                c = time.process_time()
                pack = generate_packing(n, seed=seed, porosity=target, **kw)
                cpu = time.process_time() - c
                err = float("nan") if target is None else pack.porosity - target
                print(
                    f"{case:22s} {seed:4d} {'jammed' if target is None else target:>7} {cpu:6.2f} {err:18.1e} "
                    f"{pack.max_overlap:9.1e} {_pairs_per_grain(pack, 1e-6):9.2f} {_pairs_per_grain(pack, 0.01):9.2f}",
                    flush=True,
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--big", action="store_true", help="also pack 100,000 equal spheres (poregas)")
    ap.add_argument("--no-spheropack", action="store_true", help="skip the spheropack runs")
    ap.add_argument(
        "--timeout",
        type=float,
        default=300.0,
        help="spheropack time limit of the equal-sphere run, s (it jams 5,000 in ~140 s wall here)",
    )
    ap.add_argument(
        "--timeout-poly", type=float, default=120.0, help="spheropack time limit of each polydisperse run, s"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", type=int, default=0, help="pack only this many grains (poregas), print peak memory")
    ap.add_argument(
        "--std",
        type=float,
        default=0.0,
        help="with --only: lognormal std/mean; with --memory: normal std/mean (0 = equal spheres)",
    )
    ap.add_argument("--memory", type=int, default=0, help="measure the peak memory per grain of one pack of this size")
    ap.add_argument("--porosity", action="store_true", help="packs of 2,000 grains at prescribed porosities")
    ap.add_argument(
        "--scaling",
        type=int,
        nargs="+",
        default=None,
        metavar="N",
        help="pack each N in its own process (--std: normal std/mean): seconds, peak RSS, porosity, "
        "max overlap, CPU per grain and its log-log slope",
    )
    ap.add_argument(
        "--force-tol",
        type=float,
        default=None,
        help="with --scaling: generate_packing's force_tol (default: its default)",
    )
    ap.add_argument(
        "--threads",
        type=int,
        nargs="+",
        default=[1],
        metavar="T",
        help="with --scaling: numba thread counts, each size run at each (default 1)",
    )
    ap.add_argument(
        "--save",
        default=None,
        metavar="DIR",
        help="with --scaling: write each pack to DIR/pack_<N>_<grains>_seed<S><TAG>.npz",
    )
    ap.add_argument("--tag", default="", help="with --save: a suffix of the file names (keeps earlier packs)")
    args = ap.parse_args()
    if args.scaling:
        run_scaling(args.scaling, args.std, args.seed, args.force_tol, args.threads, args.save, args.tag)
        return
    if args.memory:
        run_memory(args.memory, args.std, args.seed)
        return
    if args.porosity:
        run_porosity(2000, (1, 2))
        return
    if args.only:
        run_only(args.only, args.std, args.seed)
        return

    generate_packing(300, seed=0)  # numba warm-up (compilation or cache load)
    generate_packing(300, dim=2, seed=0)

    rng = np.random.default_rng(args.seed)
    cases = [
        ("mono 5000", np.ones(5000)),
        ("lognormal std/mean 0.3, 5000", make_distribution("lognormal", std=0.3).sample(5000, rng)),
        ("normal std/mean 0.5, 7000", make_distribution("normal", std=0.5).sample(7000, rng)),
        (
            "paper pack 56 (normal 1.71 +- 1.05), 7000",
            make_distribution("normal", mean_radius=1.71, std=1.05).sample(7000, rng),
        ),
    ]
    if args.big:
        cases.append(("mono 100000", np.ones(100_000)))
    rows = []
    for case, radii in cases:
        rows.append(run_poregas(case, radii, args.seed))
        print(_fmt(rows[-1]), flush=True)
        if not args.no_spheropack and radii.size <= 10_000:
            limit = args.timeout if np.all(radii == radii[0]) else args.timeout_poly
            rows.append(run_spheropack(case, radii, args.seed, limit))
            print(_fmt(rows[-1]), flush=True)
    print()
    print(_HEADER)
    for row in rows:
        print(_fmt(row))


_HEADER = (
    f"{'case':44s} {'code':10s} {'N':>7s} {'wall s':>8s} {'cpu s':>8s} {'phi':>7s} {'R_avg':>6s} {'std':>6s} "
    f"{'poros.':>7s} {'S0':>5s} {'overlap/R':>9s}  status"
)


def _fmt(r: dict) -> str:
    return (
        f"{r['case']:44s} {r['code']:10s} {r['n']:7d} {r['seconds']:8.2f} {r['cpu']:8.2f} {r['phi']:7.4f} {r['mean']:6.3f} "
        f"{r['std']:6.3f} {r['porosity']:7.4f} {r['s0']:5.3f} {r['overlap']:9.2e}  {r['status']}"
    )


if __name__ == "__main__":
    main()
