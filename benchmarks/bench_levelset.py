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
   drainage to breakthrough (``--finney-dx``, default 0.08: 100^3), and ``finney-cycle``: its Fig. 13-14 cycle
   (drainage from C = 1.5 to 8, imbibition back to 1, steps of 0.1; ``--compare-cases`` picks among the four).
   Prints entry curvatures, the final Sw, steps, iterations (and per step), CPU ms an iteration, the events,
   whether the two codes gave the same bytes and the same events, and the largest Sw difference over the
   rungs both ran. ``--pqs-option
   KEY=VALUE`` (repeatable) sets a PQS parameter of the current code's Fig. 13 run only: ``--compare`` of the
   current ``src`` against itself then measures a numerical lead beside the default (e.g. ``--compare src
   --compare-cases finney --finney-dx 0.16 --pqs-option reinit_every=30``).
5. ``figures`` (issue 17.5): the README's PQS commands as a user runs them, ``poregas --threads N pqs
   --geometry G [--cycle both] --no-vtk --quiet``, each in its own process with one and with two threads
   (``--threads``), and with ``--compare OLD_SRC`` the old code beside the new one at the same time: wall and
   CPU seconds (the child's rusage), the load (``os.getloadavg``) before and after, numba's threading layer,
   the threads, the steps and the last curvature, the rate evaluations (Euler steps or RKL2 stages) and CPU ms
   each, the entry curvature, the breakthrough curvature and its Sw, Sw at the end of each cycle, the events. ``--cases``
   picks among ``fracture2d`` (Fig. 11-12 cycle), ``finney-bt`` (Fig. 13 drainage to breakthrough) and
   ``finney-cycle`` (Fig. 13-14: drainage to C = 8 and back to C = 1 in steps of 0.1), each also as
   ``<case>-stride`` with ``--max-stride 8`` (the old code, which has no such option, runs the fixed
   ladder there) and as ``<case>-rkl`` with ``--stages 8`` (RKL2 super steps; the old code runs its Euler
   steps there). A small PQS cycle per source folder first fills numba's cache, so that no timed run
   compiles. Each run prints its events.

6. ``profile``: where one Fig. 13 drainage step spends its CPU seconds (one thread): the Eq. 2 sweeps, the
   band rebuilds (reinitialisation and the list of cells to evolve), the volume sums of the convergence test,
   the trapping labels and the row's measures, over ``--profile-steps`` steps from ``--profile-start``
   (``--finney-dx``: the cell size, 0.08 = 100^3 by default), then the CPU milliseconds of each stage of one
   band rebuild on the last state (interface cells, propagation, writes, the cells to evolve).

Options: ``--only reinit|cycle2d|finney|compare|figures|profile``, ``--dkappa`` for the Finney run, ``--cases`` and
``--threads`` for ``figures``.
"""

from __future__ import annotations

import argparse
import csv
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
    ladder = dict(cycle="both", kappa_max=8.0, kappa_min=1.0) if case == "finney-cycle" else {}
    res = run_pqs(geo.psi, geo.grid, curvature_start=1.5, dkappa=0.1, max_steps=200, **ladder, **geo.pqs_kwargs(),
                  **arg.get("options", {}))
h = hashlib.sha256(np.ascontiguousarray(res.phi).tobytes())
for k in ("curvature", "sw", "iterations"):
    h.update(np.asarray(res.curve[k], dtype=float).tobytes())
try:
    layer = numba.threading_layer()
except ValueError:
    layer = None
print(json.dumps({"src": poregas.__file__, "wall": time.perf_counter() - t0, "cpu": time.process_time() - c0,
                  "entry": res.entry_curvature, "sw_end": float(res.curve["sw"][-1]), "steps": int(res.n_steps),
                  "iterations": int(np.sum(res.curve["iterations"])), "sha": h.hexdigest()[:16], "layer": layer,
                  "sw": [float(v) for v in res.curve["sw"]], "curvature": [float(v) for v in res.curve["curvature"]],
                  "step_iterations": [int(v) for v in res.curve["iterations"]],
                  "events": [[float(k), e] for k, e in zip(res.curve["curvature"], res.curve["event"]) if e]}))
"""


def _run_case(src: str, case: str, arg: dict) -> dict:
    """One case in a fresh process with ``src`` first on the path (one numba thread, the omp layer)."""
    env = dict(os.environ, PYTHONPATH=src, NUMBA_NUM_THREADS="1", NUMBA_THREADING_LAYER="omp")
    out = subprocess.run([sys.executable, "-c", _CASE, case, json.dumps(arg)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _events(r: dict) -> str:
    """A run's events as ``C:event`` pairs."""
    return " ".join(f"{k:.2f}:{e}" for k, e in r["events"]) or "none"


def bench_compare(old_src: str, finney_dx: float, options: dict, cases: list[str]) -> None:
    """Old and current code on the same cases, each case's two runs at the same time (same machine load).

    ``options`` (PQS parameters) go to the current code's Fig. 13 run only, so that ``--compare`` of the
    current ``src`` against itself measures a numerical lead (``--pqs-option reinit_every=30``) beside the
    default: CPU seconds, iterations, and whether the events, the entry and the Sw curve stayed.
    """
    from concurrent.futures import ThreadPoolExecutor

    new_src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
    runs = {"disks10": ("disks", {"start": 10.0}), "disks2": ("disks", {"start": 2.0}),
            "finney": ("finney", {"dx": finney_dx}), "finney-cycle": ("finney-cycle", {"dx": finney_dx})}
    for name in cases:
        case, arg = runs[name]
        new_arg = dict(arg, options=options) if case.startswith("finney") and options else arg
        load0 = os.getloadavg()[0]
        with ThreadPoolExecutor(2) as pool:
            old, new = pool.map(_run_case, (old_src, new_src), (case, case), (arg, new_arg))
        print(f"  {case} {new_arg} (load {load0:.1f} -> {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
              f"layer {new['layer']}, 1 thread):")
        for label, r in (("old", old), ("new", new)):
            print(f"    {label}: entry {r['entry']:.2f}, Sw end {r['sw_end']:.4f}, {r['steps']} steps, "
                  f"{r['iterations']} iterations, {r['cpu']:.1f} s CPU ({1e3 * r['cpu'] / max(r['iterations'], 1):.2f} "
                  f"ms an iteration), {r['wall']:.1f} s wall [{r['sha']}]; events {_events(r)}")
        for label, r in (("old", old), ("new", new)):
            print(f"    {label} iterations a step: " + " ".join(f"{k:.2f}:{n}" for k, n in
                                                            zip(r["curvature"], r.get("step_iterations", []))))
        old_sw = {(round(k, 9), i > 0 and old["curvature"][i - 1] > k): s
                  for i, (k, s) in enumerate(zip(old["curvature"], old["sw"]))}
        pairs = [(old_sw[key], s) for i, (k, s) in enumerate(zip(new["curvature"], new["sw"]))
                 if (key := (round(k, 9), i > 0 and new["curvature"][i - 1] > k)) in old_sw]
        dsw = max((abs(a - b) for a, b in pairs), default=0.0)
        print(f"    same bytes: {old['sha'] == new['sha']}; same events: {old['events'] == new['events']}; "
              f"largest Sw difference over the {len(pairs)} rungs both ran: {dsw:.4f}; iterations new / old "
              f"{new['iterations'] / max(old['iterations'], 1):.3f}", flush=True)


_FIGURE = r"""
import json, resource, sys, time
import numba
from poregas.cli.main import main
t0 = time.perf_counter()
code = main(sys.argv[1:])
self_cpu = resource.getrusage(resource.RUSAGE_SELF)
try:
    layer = numba.threading_layer()
except ValueError:
    layer = None
print(json.dumps({"code": code, "wall": time.perf_counter() - t0, "cpu": self_cpu.ru_utime + self_cpu.ru_stime,
                  "layer": layer, "threads": numba.get_num_threads()}))
"""

#: loads (or compiles into numba's cache) every kernel of a PQS cycle, so that no timed run compiles
_WARM = r"""
from poregas.levelset import run_pqs
from poregas.levelset.geometries import finney75
geo = finney75(dx=0.32, cells=25)
run_pqs(geo.psi, geo.grid, cycle="both", curvature_start=2.0, dkappa=1.0, kappa_max=4.0, kappa_min=2.0,
        **geo.pqs_kwargs())
"""

#: the README's PQS commands (issue 17.5): name -> pqs arguments
FIGURE_CASES = {
    "fracture2d": ["--geometry", "fracture2d", "--cycle", "both"],
    "finney-bt": ["--geometry", "finney75"],
    "finney-cycle": ["--geometry", "finney75", "--cycle", "both", "--kappa-max", "8"],
}
FIGURE_CASES |= {f"{name}-stride": [*args, "--max-stride", "8"] for name, args in list(FIGURE_CASES.items())}
FIGURE_CASES |= {f"{name}-rkl": [*args, "--stages", "8"] for name, args in list(FIGURE_CASES.items())
                 if not name.endswith("-stride")}


def _run_figure(src: str, case: str, threads: int, out: str) -> dict:
    """One README command in a fresh process with ``src`` first on the path: timings and its summary.

    The old code runs a ``-stride`` case without ``--max-stride`` (it has no such option): the fixed ladder; and
    a ``-rkl`` case without ``--stages``: the Euler steps.
    """
    env = dict(os.environ, PYTHONPATH=src)
    args = FIGURE_CASES[case]
    if case.endswith("-stride") and not os.path.exists(os.path.join(src, "poregas", "levelset", "steady.py")):
        args = args[:-2]
    if case.endswith("-rkl") and not os.path.exists(os.path.join(src, "poregas", "levelset", "_kernels", "rkl.py")):
        args = args[:-2]
    argv = ["--threads", str(threads), "pqs", *args, "--no-vtk", "--quiet", "--out", out]
    load0 = os.getloadavg()[0]
    res = subprocess.run([sys.executable, "-c", _FIGURE, *argv], check=False, env=env, capture_output=True,
                         text=True)
    if res.returncode != 0 or not res.stdout.strip():
        return {"error": (res.stderr.strip().splitlines() or ["no output"])[-1], "load0": load0}
    r = json.loads(res.stdout.strip().splitlines()[-1])
    r["load0"], r["load1"] = load0, os.getloadavg()[0]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "pqs.csv")) as f:
        rows = list(csv.DictReader(f))
    r["entry"] = summary.get("entry_curvature")
    r["broke_through"] = any("breakthrough" in row["event"] for row in rows)
    r["steps"] = len(rows)
    r["iterations"] = sum(int(row["iterations"]) for row in rows)
    r["events"] = " ".join(f"{float(row['curvature']):.2f}:{row['event']}" for row in rows if row["event"]) or "none"
    bt = [row for row in rows if "breakthrough" in row["event"]]
    r["bt_curvature"] = float(bt[0]["curvature"]) if bt else None
    r["bt_sw"] = float(bt[0]["sw"]) if bt else None
    r["last_curvature"] = float(rows[-1]["curvature"]) if rows else None
    for cyc in ("drainage", "imbibition"):
        last = [row for row in rows if row.get("cycle", "drainage") == cyc]
        r[f"sw_{cyc}"] = float(last[-1]["sw"]) if last else None
        r[f"steps_{cyc}"] = len(last)
        r[f"iterations_{cyc}"] = sum(int(row["iterations"]) for row in last)
    r["snap_offs"] = [float(row["curvature"]) for row in rows if "snap-off" in row["event"]]
    r["unconverged"] = sum("unconverged" in row["event"] for row in rows)
    return r


def bench_figures(old_src: str | None, cases: list[str], threads: list[int]) -> None:
    """Each case with each thread count; with ``old_src`` the old and the new code at the same time."""
    import tempfile
    from concurrent.futures import ThreadPoolExecutor

    new_src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
    srcs = [("new", new_src)] + ([("old", old_src)] if old_src else [])
    for _, src in srcs:
        subprocess.run([sys.executable, "-c", _WARM], check=True, env=dict(os.environ, PYTHONPATH=src),
                       capture_output=True)
    for case in cases:
        for n in threads:
            with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(len(srcs)) as pool:
                outs = [os.path.join(tmp, name) for name, _ in srcs]
                got = list(pool.map(_run_figure, [src for _, src in srcs], [case] * len(srcs), [n] * len(srcs), outs))
            print(f"  poregas --threads {n} pqs {' '.join(FIGURE_CASES[case])} --no-vtk:")
            for (name, _), r in zip(srcs, got):
                if "error" in r:
                    print(f"    {name}: failed: {r['error']}")
                    continue
                entry = "none" if r["entry"] is None else f"{r['entry']:.3f}"
                sw = ", ".join(f"Sw end of {c} {r[f'sw_{c}']:.3f}" for c in ("drainage", "imbibition")
                               if r[f"sw_{c}"] is not None)
                bt = ("no" if r["bt_curvature"] is None
                      else f"at C = {r['bt_curvature']:.3f} with Sw {r['bt_sw']:.4f}")
                phases = ", ".join(f"{c} {r[f'steps_{c}']} steps / {r[f'iterations_{c}']} evaluations"
                                   for c in ("drainage", "imbibition") if r[f"steps_{c}"])
                snaps = ", ".join(f"{k:.2f}" for k in r["snap_offs"]) or "none"
                print(f"    {name}: {r['wall']:.1f} s wall, {r['cpu']:.1f} s CPU, layer {r['layer']}, "
                      f"{r['threads']} threads, load {r['load0']:.1f} -> {r['load1']:.1f} on {os.cpu_count()} cores; "
                      f"{r['steps']} steps to C = {r['last_curvature']:.3f}, {r['iterations']} rate evaluations "
                      f"({1e3 * r['cpu'] / max(r['iterations'], 1):.2f} ms CPU each; {phases}; "
                      f"{r['unconverged']} unconverged), entry kappa {entry}, breakthrough {bt}, snap-off at C = "
                      f"{snaps}; {sw}; events {r['events']}", flush=True)


def bench_profile(start: float, steps: int, dx: float) -> None:
    """CPU seconds per part of the relaxation over ``steps`` Fig. 13 steps at ``dx`` (kernels loaded untimed)."""
    import numba

    from poregas.levelset import pqs, relax
    from poregas.levelset.geometries import finney75

    spent: dict[str, float] = {}
    calls: dict[str, int] = {}

    def timed(name, f):
        def g(*args, **kwargs):
            t = time.process_time()
            out = f(*args, **kwargs)
            spent[name] = spent.get(name, 0.0) + time.process_time() - t
            calls[name] = calls.get(name, 0) + 1
            return out
        return g

    kernels = relax._kernels
    small = finney75(dx=0.32, cells=25)  # loads every kernel from numba's cache (or compiles it) untimed
    pqs.run_pqs(small.psi, small.grid, curvature_start=start, dkappa=0.5, max_steps=2, **small.pqs_kwargs())
    numba.set_num_threads(1)
    geo = finney75(dx=dx, cells=round(8.0 / dx))
    sim = pqs.PQSSimulation(geo.psi, geo.grid, curvature_start=start, dkappa=0.1, **geo.pqs_kwargs())
    timed_kernels = type("TimedKernels", (), {k: staticmethod(getattr(kernels, k)) for k in kernels.__all__})
    timed_kernels.evolve = staticmethod(timed("Eq. 2 sweeps (evolve)", kernels.evolve))
    timed_kernels.moving_part = staticmethod(timed("moving part", kernels.moving_part))
    parts = [(relax, "rebuild_band", "band rebuild"), (relax, "update_trapping", "trapping labels"),
             (relax, "region_volume", "volume sums"), (pqs.PQSSimulation, "_measure", "row measures")]
    originals = [getattr(owner, attr) for owner, attr, _ in parts]
    relax._kernels = timed_kernels
    for (owner, attr, name), f in zip(parts, originals):
        setattr(owner, attr, timed(name, f))
    try:
        c0 = time.process_time()
        iters = 0
        for row in sim.iterate(max_steps=steps):
            iters += row["iterations"]
            print(f"    step {row['step']} C {row['curvature']:.2f} Sw {row['sw']:.4f} {row['iterations']} it "
                  f"{'converged' if row['converged'] else 'unconverged'} {row['event']}", flush=True)
        total = time.process_time() - c0
    finally:
        relax._kernels = kernels
        for (owner, attr, _), f in zip(parts, originals):
            setattr(owner, attr, f)
    print(f"  {steps} steps, {iters} iterations, {total:.1f} s CPU ({total / max(iters, 1) * 1e3:.2f} ms an "
          f"iteration; layer {numba.threading_layer()}, 1 thread, {_load()}):")
    for name in ["Eq. 2 sweeps (evolve)", "moving part"] + [name for _, _, name in parts]:
        print(f"    {name:24s} {spent.get(name, 0.0):7.1f} s  {100 * spent.get(name, 0.0) / total:5.1f} %  "
              f"{calls.get(name, 0)} calls")
    _rebuild_stages(sim)


def _pqs_option(text: str) -> tuple[str, int | float | str]:
    """``KEY=VALUE`` as a PQS parameter (the value an int, a float or a string)."""
    from poregas.levelset.state import PQSParams

    key, sep, value = text.partition("=")
    if not sep or key not in PQSParams.__dataclass_fields__:
        raise argparse.ArgumentTypeError(f"--pqs-option: expected KEY=VALUE with KEY a PQSParams field, got {text!r}")
    for kind in (int, float):
        try:
            return key, kind(value)
        except ValueError:
            pass
    return key, value


def _rebuild_stages(sim, reps: int = 5) -> None:
    """CPU milliseconds of each stage of one band rebuild on ``sim``'s current state (one thread, ``reps`` runs).

    The stages of :func:`poregas.levelset._kernels.reinit.band_rebuild` called one by one: the interface
    cells and their closest points, the propagation into both signs, the writes, then the list of cells to
    evolve (:func:`~poregas.levelset._kernels.flow.build_band`); phi is not changed.
    """
    from poregas.levelset import relax
    from poregas.levelset._kernels import flow, reinit
    from poregas.levelset.grid import as3d

    st, solid, p, ws = sim.state, sim.solid, sim.params, sim.work
    relax.rebuild_band(ws, st, solid, p)
    phi = as3d(st.phi)
    out = phi.copy()
    pf, of, ff = phi.ravel(), out.ravel(), solid.psi3.ravel()
    nx, ny, nz = phi.shape
    per, sc, scan, width, h = (False, False, False), ws.scratch, ws.band_all, p.band, solid.grid.dx
    spent = dict.fromkeys(["interface cells", "propagation", "writes", "cells to evolve"], 0.0)
    counts = np.zeros(2, np.int64)
    for rep in range(reps + 1):  # the first run loads the kernels
        t0 = time.process_time()
        seeds, cp, d2 = reinit.band_seeds(phi, False, False, False, scan, sc.slot, sc.best)
        t1 = time.process_time()
        reinit._propagate_both(seeds, cp, d2, phi, sc.slot, sc.best, per, width, sc.rows, sc.src, sc.d2, sc.cand,
                               counts)
        t2 = time.process_time()
        sc.best[seeds] = np.inf
        n0, n1 = counts
        reinit._write_outside(pf, of, ff, True, scan, sc.slot, width, h)
        for side, stop in ((0, n0), (1, n1)):
            reinit._write_band(pf, of, ff, True, sc.rows[side], sc.src[side], cp, sc.d2[side], seeds.size,
                               side * seeds.size, stop, True, width, h, nx, ny, nz, per)
        t3 = time.process_time()
        sc.slot[sc.rows[0, :n0]] = -1
        sc.slot[sc.rows[1, :n1]] = -1
        t4 = time.process_time()
        flow.build_band(phi, solid.psi3, ws.band_all, ws.active3, (p.band - 2.5) * h, 1.5 * h, ws.mark)
        t5 = time.process_time()
        if rep:
            for name, dt in zip(spent, (t1 - t0, t2 - t1, t3 - t2, t5 - t4)):
                spent[name] += dt / reps
    print(f"  one band rebuild on the last state: {seeds.size} interface cells, {n0} + {n1} band cells per sign "
          f"(seeds in both), {ws.band.size} to evolve; CPU ms, one thread:")
    for name, secs in spent.items():
        print(f"    {name:24s} {1e3 * secs:7.2f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["reinit", "cycle2d", "finney", "compare", "figures", "profile"])
    ap.add_argument("--compare", metavar="OLD_SRC", help="the src folder of the old code (a git worktree)")
    ap.add_argument("--finney-dx", type=float, default=0.08)
    ap.add_argument("--dkappa", type=float, default=0.05)
    ap.add_argument("--start", type=float, default=1.4)
    ap.add_argument("--max-steps", type=int, default=60)
    ap.add_argument("--cases", nargs="+", choices=sorted(FIGURE_CASES), default=list(FIGURE_CASES))
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--profile-steps", type=int, default=3)
    ap.add_argument("--profile-start", type=float, default=1.5)
    ap.add_argument("--pqs-option", action="append", default=[], metavar="KEY=VALUE", type=_pqs_option,
                    help="a PQS parameter for the current code's Fig. 13 run of --compare (repeatable)")
    ap.add_argument("--compare-cases", nargs="+", choices=["disks10", "disks2", "finney", "finney-cycle"],
                    default=["disks10", "disks2", "finney"])
    args = ap.parse_args()
    print(f"bench_levelset ({_load()}; {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())})")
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
        bench_compare(args.compare, args.finney_dx, dict(args.pqs_option), args.compare_cases)
    if args.only in (None, "figures"):
        print("the README's PQS commands (issue 17.5):")
        bench_figures(args.compare, args.cases, args.threads)
    if args.only in (None, "profile"):
        print("where a Fig. 13 drainage step spends its time:")
        bench_profile(args.profile_start, args.profile_steps, args.finney_dx)
    print(f"done ({_load()}; {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())})")


if __name__ == "__main__":
    main()
