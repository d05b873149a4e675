"""Benchmarks of the level-set PQS engine (run: ``python benchmarks/bench_levelset.py``).

1. ``reinit``: narrow-band reinitialisation against scikit-fmm's ``distance`` on
   the same 200^3 grid (the grain level set of the 75 central Finney spheres
   at dx = 0.04, distorted so that it is no longer a distance), with the error
   in the 6-cell band measured against the exact distance.
2. ``cycle2d``: a drainage-imbibition cycle in a 2-D disk pack on a 400x400 grid.
3. ``finney``: drainage of the Fig. 13 sample (the 76 Finney spheres whose
   centres lie in the central cube of side 8, R = 1, dx = 0.08, 100^3) from x-
   to percolation at x+, dkappa = 0.05 from C = 1.4 (>= 30 steps), with the time per step
   against the area of the non-wetting region's boundary.

Options: ``--only reinit|cycle2d|finney`` and ``--dkappa`` for the Finney run.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def _load() -> str:
    try:
        return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    except OSError:
        return "load average unknown"


def bench_reinit() -> None:
    import skfmm

    from poregas.levelset import Grid, grain_levelset, reinitialize
    from poregas.packing.known import central_spheres, finney_pack

    full = finney_pack()
    centre = full.centers.mean(axis=0)
    pack = central_spheres(full, 75, center=centre)
    dx = 0.04
    grid = Grid(shape=(200, 200, 200), dx=dx, origin=tuple(centre - 4.0))
    exact = grain_levelset(pack, grid)
    x, y, z = grid.coords()
    phi = exact * (1.0 + 0.3 * np.sin(1.3 * x) * np.cos(0.9 * y)) * (1.2 + 0.2 * np.cos(z))
    band = np.abs(exact) < 5.5 * dx
    inner = np.zeros(band.shape, bool)
    inner[8:-8, 8:-8, 8:-8] = True      # near the faces the surface is cut off and distances differ
    band &= inner
    reinitialize(phi[:20, :20, :20], dx)  # compile outside the timing

    def report(name, out, secs):
        err = np.abs(np.asarray(out) - exact)[band] / dx
        print(f"  {name:34s} {secs:7.2f} s   band error mean {err.mean():.4f} max {err.max():.3f} cells")

    for refine in (0, 1, 2):
        t = time.perf_counter()
        mine = reinitialize(phi, dx, width=6 * dx, refine=refine)
        report(f"poregas reinitialize refine={refine}", mine, time.perf_counter() - t)
    t = time.perf_counter()
    fm = skfmm.distance(phi, dx=dx, narrow=6 * dx)
    report("skfmm.distance narrow=6dx", np.ma.filled(fm, 0.0), time.perf_counter() - t)
    t = time.perf_counter()
    fp = skfmm.distance(phi, dx=dx, periodic=True)
    report("skfmm.distance periodic=True", fp, time.perf_counter() - t)


def bench_cycle2d() -> None:
    from poregas.levelset import Grid, grain_levelset, run_pqs
    from poregas.packing.packing import Packing

    # a dense 2-D disk pack has no connected pore space, so: disks of radius
    # 0.8..1.0 on a jittered 6 x 6 lattice of spacing 2.3 (throats 0.2..0.7 wide)
    rng = np.random.default_rng(7)
    n, s = 6, 2.3
    ij = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1).reshape(-1, 2)
    centers = (ij + 0.5) * s + rng.uniform(-0.15, 0.15, (n * n, 2))
    radii = rng.uniform(0.8, 1.0, n * n)
    L = n * s
    pack = Packing.finite(centers, radii)
    grid = Grid(shape=(400, 400), dx=L / 400)
    psi = grain_levelset(pack, grid)
    t = time.perf_counter()
    res = run_pqs(psi, grid, cycle="both", curvature_start=1.0, dkappa=0.4, kappa_max=9.0, kappa_min=0.6)
    secs = time.perf_counter() - t
    c = res.curve
    print(f"  400x400 disk lattice (36 disks, box {L:.1f}, dx {grid.dx:.4f}): {res.n_steps} steps "
          f"({(c['cycle'] == 'drainage').sum()} drainage + {(c['cycle'] == 'imbibition').sum()} imbibition) "
          f"in {secs:.1f} s; entry C = {res.entry_curvature:.2f}; Sw {c['sw'].min():.3f}..{c['sw'].max():.3f}; "
          f"{sum(bool(e) for e in c['event'])} events: {sorted(set('+'.join(c['event']).split('+')) - {''})}")


def bench_finney(dkappa: float, start: float, max_steps: int) -> None:
    from poregas.levelset import Grid, PQSSimulation, grain_levelset
    from poregas.packing.known import cubic_sub_box, finney_pack

    # the cube of side 8 (100^3 cells at dx = 0.08) around the pack's centre holds
    # 76 sphere centres: the paper's "75 spheres ... a 100^3 sample"
    sub = cubic_sub_box(finney_pack(), 8.0)
    grid = Grid.covering(sub.box, 0.08)
    psi = grain_levelset(sub, grid)
    sim = PQSSimulation(psi, grid, curvature_start=start, dkappa=dkappa, max_iter=8000)
    t0 = time.perf_counter()
    rows = sim.iterate(max_steps=max_steps)
    times, areas, iters = [], [], []
    while True:
        t = time.perf_counter()
        row = next(rows, None)
        if row is None:
            break
        times.append(time.perf_counter() - t)
        areas.append(row["area_fluid_fluid"] + row["area_fluid_solid"])
        iters.append(row["iterations"])
        print(f"    step {row['step']:3d} C {row['curvature']:.2f} Sw {row['sw']:.3f} "
              f"A_nw {areas[-1]:7.2f} {row['iterations']:6d} it {times[-1]:6.1f} s {row['event']}", flush=True)
    total = time.perf_counter() - t0
    t, a, it = np.array(times), np.array(areas), np.array(iters)
    per_it = t / np.maximum(it, 1)
    slope, icpt = np.polyfit(a, per_it * 1e3, 1)
    print(f"  Finney {sub.n} spheres 100^3: {len(t)} steps to percolation (entry C = {sim.state.entry_curvature:.2f}) "
          f"in {total:.0f} s; {t.mean():.1f} s per step; time per iteration = {icpt:.2f} ms + "
          f"{slope:.3f} ms per unit of non-wetting boundary area (R^2) [{per_it.min()*1e3:.2f}..{per_it.max()*1e3:.2f} ms]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["reinit", "cycle2d", "finney"])
    ap.add_argument("--dkappa", type=float, default=0.05)
    ap.add_argument("--start", type=float, default=1.4)
    ap.add_argument("--max-steps", type=int, default=60)
    args = ap.parse_args()
    print(f"bench_levelset ({_load()})")
    if args.only in (None, "reinit"):
        print("reinitialisation, 200^3:")
        bench_reinit()
    if args.only in (None, "cycle2d"):
        print("2-D drainage-imbibition cycle:")
        bench_cycle2d()
    if args.only in (None, "finney"):
        print("Finney 100^3 drainage:")
        bench_finney(args.dkappa, args.start, args.max_steps)
    print(f"done ({_load()})")


if __name__ == "__main__":
    main()
