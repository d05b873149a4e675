"""Speed and memory of ``extract_network`` (periodic Delaunay and regular networks).

Targets (issue 2): a network of 7,000 spheres in under 5 s; 100,000 spheres in
under 2 minutes and 4 GB; the north star: 10^6 spheres in under ~3 minutes
wall and ~8 GB.

Each extraction runs in a fresh child process, so its peak resident memory
(``VmHWM`` from /proc/self/status, everything: Python, numba, Qhull, arrays) is
its own. Numba kernels are compiled (or loaded from cache) on a small pack
before the clock starts. Times are wall clock and process CPU time (the machine
may be shared; numba's parallel kernels make CPU time exceed wall time on
several cores).

Packs come from ``poregas.packing.generate_packing`` (seeded) and are cached in
``--cache`` so repeated runs time only the network. ``--tile K`` repeats each
pack K x K x K times: a valid periodic pack of K^3 N grains (copies, not a new
random pack) for timing at sizes too slow to generate:

    python benchmarks/bench_network.py [--sizes 7000 100000] [--std 0.0 0.5] [--cache /tmp/poregas-bench]
    python benchmarks/bench_network.py --pack pack15625.npz --tile 4 --tessellations delaunay

Measured 2026-12-12 (2 cores shared with other jobs, load average 5-10, so wall
time is 1.5-4x the CPU time; the 100,000-sphere pack, lognormal std/mean 0.3,
took generate_packing 1,818 s wall; the 10^6 rows are a 15,625-grain pack
``generate_packing(15625, distribution="lognormal", std=0.3, seed=1)`` tiled
4 x 4 x 4).

Before the numba topology kernels and face-bounded pore spheres:

      N std/R tessellation  wall s   cpu s  peak MB    pores   nbr phi_pores phi_grains   neg  offc  med r
   7000  0.00     delaunay    2.83    1.31      286    42818 4-4    0.354361   0.354361     0 0.039  0.271
   7000  0.00      regular    2.32    1.18      283    42818 4-4    0.354361   0.354361     0 0.039  0.271
   7000  0.50     delaunay    4.53    2.03      285    44506 4-4    0.304132   0.304132   415 0.366  0.341
   7000  0.50      regular    4.15    1.65      278    39115 4-4    0.304132   0.304132     0 0.119  0.314
 100000  0.30     delaunay   68.29   27.76     1271   616135 4-4    0.331352   0.331352    62 0.178  0.284
 100000  0.30      regular   57.46   25.23     1176   586839 4-4    0.331352   0.331352     0 0.071  0.281
1000000  0.30     delaunay 1369.6   355.6     10388  6159872  (stage script, load ~8)

After (identical networks):

      N std/R tessellation  wall s   cpu s  peak MB    pores   nbr phi_pores phi_grains   neg  offc  med r
 100000  0.30     delaunay   95.93   19.17      868   616135 4-4    0.331352   0.331352    62 0.178  0.284
 100000  0.30      regular  119.70   16.68      817   586839 4-4    0.331352   0.331352     0 0.071  0.281
1000000  0.30     delaunay  277.21  184.88     6492  6159872 4-4    0.331036   0.331036   448 0.178  0.283
1000000  0.30      regular  248.81  164.48     6180  5869056 4-4    0.331036   0.331036     0 0.070  0.280

At 10^6 grains about half the CPU time (~94 s) is Qhull on the grains and their
image shell (single-threaded); the rest is parallel numba kernels and NumPy
geometry (pore volumes ~11 s, open areas ~14 s, CPU).

(neg = pores of negative volume, offc = fraction of throats whose tangent circle
is centred outside the face, med r = median throat radius / R_avg.)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path


def _vm_hwm_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return float("nan")


def tile(pack, k: int):
    """The periodic pack repeated k x k x k times: a valid periodic Packing of k^3 N grains.

    Every translate is a copy, so it is not a new random pack, but its
    tessellation is that of an N k^3 pack and the extraction does the same work.
    """
    import numpy as np

    from poregas.packing import Box, Packing

    if k == 1:
        return pack
    if not pack.periodic:
        raise SystemExit("--tile needs a periodic pack")
    L = pack.box.lengths
    cells = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    centers = (pack.centers[None] - pack.box.origin + cells[:, None] * L).reshape(-1, 3)
    return Packing(centers, np.tile(pack.radii, len(cells)), Box(L * k, periodic=True))


def child(pack_file: str, tessellation: str, k: str = "1") -> None:
    """Time one extraction (run in a fresh process) and print a JSON line."""
    import numpy as np

    from poregas.network import extract_network
    from poregas.packing import Box, Packing, read_packing

    rng = np.random.default_rng(0)
    warm = Packing(rng.uniform(0, 8, (40, 3)), np.full(40, 0.5), Box([8.0, 8.0, 8.0]))
    extract_network(warm, tessellation=tessellation, max_overlap=np.inf)  # compile / load the numba kernels (random, overlapping grains)
    pack = tile(read_packing(pack_file), int(k))
    base = _vm_hwm_mb()
    w0, c0 = time.perf_counter(), time.process_time()
    net = extract_network(pack, tessellation=tessellation)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    s = net.summary()
    print(json.dumps({
        "n": pack.n, "std_over_mean": pack.std_radius / pack.mean_radius, "tessellation": tessellation,
        "wall_s": wall, "cpu_s": cpu, "peak_mb": _vm_hwm_mb(), "baseline_mb": base,
        "n_pores": s["n_pores"], "n_throats": s["n_throats"], "n_contacts": s["n_contacts"],
        "neighbours": [s["neighbours_min"], s["neighbours_max"]],
        "porosity_pores": s["porosity_from_pores"], "porosity_grains": s["porosity_from_grains"],
        "negative_pores": s["n_negative_pores"], "off_centre_throats": s["throat_off_center_fraction"],
        "median_r": s["throat_r_median"],
    }))


def get_pack(n: int, std: float, seed: int, cache: Path) -> Path:
    """A cached generate_packing pack (lognormal with std/mean = std, or mono for std = 0)."""
    from poregas.packing import generate_packing, write_packing

    cache.mkdir(parents=True, exist_ok=True)
    path = cache / f"pack_n{n}_std{std:g}_seed{seed}.npz"
    if not path.exists():
        t0 = time.perf_counter()
        kw = {"distribution": "mono"} if std == 0 else {"distribution": "lognormal", "std": std}
        pack = generate_packing(n, seed=seed, **kw)
        write_packing(path, pack)
        print(f"  generated {path.name} in {time.perf_counter() - t0:.1f} s "
              f"(porosity {pack.porosity:.4f}, max overlap {pack.max_overlap:.1e} R)", flush=True)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[7000, 100000])
    ap.add_argument("--std", type=float, nargs="+", default=[0.0, 0.5], help="std/mean of the radii (0 = mono)")
    ap.add_argument("--tessellations", nargs="+", default=["delaunay", "regular"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cache", type=Path, default=Path(os.environ.get("TMPDIR", "/tmp")) / "poregas-bench")
    ap.add_argument("--pack", help="use this packing file instead of generating (one size)")
    ap.add_argument("--tile", type=int, default=1, metavar="K",
                    help="repeat each pack K x K x K times (a valid periodic pack of K^3 N grains for timing)")
    ap.add_argument("--child", nargs=3, metavar=("PACK", "TESSELLATION", "K"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return 0
    jobs = []
    if args.pack:
        jobs = [Path(args.pack)]
    else:
        for n in args.sizes:
            for std in args.std:
                jobs.append(get_pack(n, std, args.seed, args.cache))
    header = (f"{'N':>7} {'std/R':>5} {'tessellation':>12} {'wall s':>7} {'cpu s':>7} {'peak MB':>8} "
              f"{'pores':>8} {'nbr':>5} {'phi_pores':>9} {'phi_grains':>10} {'neg':>5} {'offc':>5} {'med r':>6}")
    if args.tile < 1:
        raise SystemExit(f"--tile must be >= 1, got {args.tile}")
    if args.tile > 1:
        print(f"packs tiled {args.tile}x{args.tile}x{args.tile} ({args.tile ** 3} copies): valid periodic "
              "input for timing the extraction, not a new random pack")
    print(header)
    for path in jobs:
        for tess in args.tessellations:
            res = subprocess.run([sys.executable, __file__, "--child", str(path), tess, str(args.tile)],
                                 capture_output=True, text=True, check=False)
            if res.returncode != 0:
                print(f"{path.name} {tess}: failed\n{res.stderr[-2000:]}")
                continue
            r = json.loads(res.stdout.strip().splitlines()[-1])
            print(f"{r['n']:>7} {r['std_over_mean']:>5.2f} {tess:>12} {r['wall_s']:>7.2f} {r['cpu_s']:>7.2f} "
                  f"{r['peak_mb']:>8.0f} {r['n_pores']:>8} {r['neighbours'][0]}-{r['neighbours'][1]:<3} "
                  f"{r['porosity_pores']:>9.6f} {r['porosity_grains']:>10.6f} {r['negative_pores']:>5} "
                  f"{r['off_centre_throats']:>5.3f} {r['median_r']:>6.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
