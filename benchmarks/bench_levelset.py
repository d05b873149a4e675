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

4. ``compare`` (``--compare OLD_SRC``, e.g. the ``src`` of ``git worktree add /tmp/wt-pqs HEAD``): the same
   runs with the old and the current code side by side, each in its own process (one numba thread, CPU
   seconds beside wall seconds, since the machine is shared): the 4 x 5 disk pack of the coupled model
   started at kappa = 10 and at kappa = 2 (dx = 0.08, steps of 0.5 to 14), and the Fig. 13 sample's
   drainage to breakthrough (``--finney-dx``, default 0.08: 100^3). Prints entry curvatures, the final
   Sw, steps, iterations and whether the two codes gave the same bytes.

Options: ``--only reinit|cycle2d|finney|compare`` and ``--dkappa`` for the Finney run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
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


_CASE = r"""
import hashlib, json, sys, time
import numpy as np
import numba
import poregas
case, arg = sys.argv[1], json.loads(sys.argv[2])
t0, c0 = time.perf_counter(), time.process_time()
if case == "disks":
    from poregas.coupled.job import CoupleConfig, couple_job
    res = couple_job(CoupleConfig(geometry="triangular-offset", nx=4, ny=5, stationary=True, dx=0.08,
                                  curvature_start=arg["start"], dkappa=0.5, kappa_max=14.0)).result.pqs
else:
    from poregas.levelset import run_pqs
    from poregas.levelset.geometries import finney75
    geo = finney75(dx=arg["dx"], cells=int(round(8.0 / arg["dx"])))
    res = run_pqs(geo.psi, geo.grid, curvature_start=1.5, dkappa=0.1, max_steps=60, **geo.pqs_kwargs())
h = hashlib.sha256(np.ascontiguousarray(res.phi).tobytes())
for k in ("curvature", "sw", "iterations"):
    h.update(np.asarray(res.curve[k], dtype=float).tobytes())
try:
    layer = numba.threading_layer()
except ValueError:
    layer = None
print(json.dumps({"src": poregas.__file__, "wall": time.perf_counter() - t0, "cpu": time.process_time() - c0,
                  "entry": res.entry_curvature, "sw_end": float(res.curve["sw"][-1]), "steps": int(res.n_steps),
                  "iterations": int(np.sum(res.curve["iterations"])), "sha": h.hexdigest()[:16], "layer": layer}))
"""


def _run_case(src: str, case: str, arg: dict) -> dict:
    """One case in a fresh process with ``src`` first on the path (one numba thread, the omp layer)."""
    env = dict(os.environ, PYTHONPATH=src, NUMBA_NUM_THREADS="1", NUMBA_THREADING_LAYER="omp")
    out = subprocess.run([sys.executable, "-c", _CASE, case, json.dumps(arg)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_compare(old_src: str, finney_dx: float) -> None:
    """Old and current code on the same cases, each case's two runs at the same time (same machine load)."""
    from concurrent.futures import ThreadPoolExecutor

    new_src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
    cases = [("disks", {"start": 10.0}), ("disks", {"start": 2.0}), ("finney", {"dx": finney_dx})]
    for case, arg in cases:
        with ThreadPoolExecutor(2) as pool:
            old, new = pool.map(lambda s: _run_case(s, case, arg), (old_src, new_src))
        print(f"  {case} {arg} ({_load()}; layer {new['layer']}):")
        for name, r in (("old", old), ("new", new)):
            print(f"    {name}: entry {r['entry']:.2f}, Sw end {r['sw_end']:.4f}, {r['steps']} steps, "
                  f"{r['iterations']} iterations, {r['cpu']:.1f} s CPU, {r['wall']:.1f} s wall [{r['sha']}]")
        print(f"    same bytes: {old['sha'] == new['sha']}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["reinit", "cycle2d", "finney", "compare"])
    ap.add_argument("--compare", metavar="OLD_SRC", help="the src folder of the old code (a git worktree)")
    ap.add_argument("--finney-dx", type=float, default=0.08)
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
    if args.compare and args.only in (None, "compare"):
        print("old against current code, side by side:")
        bench_compare(args.compare, args.finney_dx)
    print(f"done ({_load()})")


if __name__ == "__main__":
    main()
