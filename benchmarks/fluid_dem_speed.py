"""Coupled DEM + single-fluid speed: particle-steps per second and the cost split (grains / fluid / remeshing).

    NUMBA_NUM_THREADS=1 NUMBA_THREADING_LAYER=omp python benchmarks/fluid_dem_speed.py --dim 3 --n 1000 --steps 100
    ... --yade        # also YADE's PeriodicFlowEngine on the same assembly (benchmarks/yade_flow_speed.py)
    ... --repeats 3   # every case three times, interleaved (poregas, YADE, poregas, YADE, ...)

A jammed periodic pack (poregas's generator), water-saturated, compacted at a
constant cell strain rate (so the grains move, the domains change volume and
the implicit update iterates every step), for each pressure update; also the
fixed-grain case (one factorisation reused), and the moving case with the
throats updated every coupled step (``FluidDEM(throat_update_every=1)``), every
``DEFAULT_UPDATES`` steps (FluidDEM's default) and frozen between remeshes
(``throat_update_every=0``: what YADE's FlowEngine does, its conductances,
facet-force cache and CHOLMOD factor kept from one triangulation to the next,
``meshUpdateInterval`` steps apart; ``--remesh-every`` sets both). ``--warmup`` coupled steps run
first and are not timed (compilation, the first factorisation; YADE's run
likewise starts with untimed steps: its first triangulation and factorisation).
Prints one line per case: wall and CPU rates (on a loaded shared machine the
CPU figure is the code's speed), the CPU split grains / fluid geometry /
pressure solve / fluid forces / remeshing (with throat updates) / other
(Python between them) of the timed steps in milliseconds a coupled step
(``FluidDEM.cpu``; YADE's engines' wall-clock split), the load average and
numba's threading layer; at the end a summary per case over the repeats (the rate's range, its ratio to
YADE's median, the median split and the preconditioner solves a step). With ``--yade``
the same packing file, dt, strain rate, fluid bulk modulus and viscosity go to
YADE (one thread, CHOLMOD, the triangulation in the foreground).
"""

from __future__ import annotations

import argparse
import inspect
import os
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.fluid import Fluid
from poregas.dem.fluid_dem import FluidDEM
from poregas.packing import generate_packing, write_packing

HERE = Path(__file__).resolve().parent
#: FluidDEM's default throat update interval (the default-settings case)
DEFAULT_UPDATES = inspect.signature(FluidDEM).parameters["throat_update_every"].default


def _layer() -> str | None:
    try:
        return numba.threading_layer()
    except ValueError:  # no parallel kernel has run yet
        return None


def time_step(pack, fluid, update: str) -> tuple[float, float]:
    """The DEM dt of the benchmark (0.2 of the dry critical step, 0.9 of the fluid's limit) and that limit."""
    material = Material(young=1e8, local_damping=0.2)
    probe = FluidDEM(DEMSimulation(pack, material), fluid, pressure_update=update)
    probe.dem.prepare()
    ds = probe.dem.state
    mesh = probe._build(ds.x, ds.lengths, ds.origin)
    limit = probe.fluid_time_step(mesh, probe._geometry(mesh, ds.x, ds.lengths, np.zeros(mesh.n_domains)))
    return min(0.2 * probe.dem.dt_critical, 0.9 * limit), limit


def case(pack, fluid, update: str, steps: int, moving: bool, remesh_every: int, warmup: int, dt: float,
         rate: float, throat_update_every: int = 1) -> dict:
    """One poregas run: ``warmup`` untimed coupled steps, then ``steps`` timed ones."""
    material = Material(young=1e8, local_damping=0.2)
    sim = DEMSimulation(pack, material, dt=dt, fixed=None if moving else np.ones(pack.n, bool))
    model = FluidDEM(sim, fluid, pressure_update=update, steps_per_record=max(warmup, 1), remesh_every=remesh_every,
                     throat_update_every=throat_update_every)
    ctrl = Control(strain_rate={a: rate for a in "xyz"[:pack.dim]}) if moving else Control()
    model.prepare()
    model.step(ctrl)
    before, cpu0 = dict(model.seconds), dict(model.cpu)
    f0, i0, r0 = model.factorisations, model.solver.iterations, model.state.remeshes
    model.steps_per_record = steps
    t0, c0 = time.perf_counter(), time.process_time()
    row = model.step(ctrl)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    s = model.conclude().summary()
    split = {k: model.seconds[k] - before[k] for k in model.seconds}
    part = {k: model.cpu[k] - cpu0[k] for k in model.cpu}
    ms = 1e3 / steps
    return {"code": "poregas", "update": update, "moving": moving, "throat_update_every": throat_update_every,
            "n": pack.n, "domains": s["n_domains"], "dt": dt,
            "steps": steps, "wall_s": wall, "cpu_s": cpu, "particle_steps_per_s": pack.n * steps / wall,
            "particle_steps_per_cpu_s": pack.n * steps / cpu, "grains_s": split["grains"],
            "fluid_s": split["fluid"], "remesh_s": split["remesh"],
            **{f"cpu_ms_{k}": v * ms for k, v in part.items()}, "cpu_ms_other": (cpu - sum(part.values())) * ms,
            "remeshes": model.state.remeshes - r0,
            "substeps": s["fluid_substeps"], "factorisations": model.factorisations - f0,
            "cg_iterations": None if model.state.remeshes > r0 else model.solver.iterations - i0,
            "mean_pressure": row["mean_pressure"],
            "mass_balance_error": row["mass_balance_error"], "load": os.getloadavg()[0], "layer": _layer()}


def yade_case(pack, fluid, steps: int, warmup: int, dt: float, rate: float, remesh_every: int) -> dict:
    """YADE's PeriodicFlowEngine on the same packing, dt, strain rate and fluid (``yade_flow_speed.py``)."""
    sys.path.insert(0, str(HERE))
    from yade_dem import run_yade

    with tempfile.TemporaryDirectory(prefix="yade_flow_") as tmp:
        path = Path(tmp) / "pack.xyzr"
        write_packing(path, pack)
        cfg = {"packing": str(path), "out_json": str(Path(tmp) / "out.json"), "n_steps": steps,
               "warmup": warmup, "dt": dt, "strain_rate": rate, "young": 1e8, "local_damping": 0.2,
               "bulk_modulus": fluid.bulk_modulus, "viscosity": fluid.viscosity,
               "mesh_update": remesh_every or 1000}
        r = run_yade(HERE / "yade_flow_speed.py", cfg, threads=1)
    ms = 1e3 / steps
    return {"code": "yade", "n": r["n_grains"], "domains": r["n_cells"], "dt": r["dt"], "steps": steps,
            "wall_s": r["seconds"], "cpu_s": r["cpu_seconds"], "particle_steps_per_s": r["particle_steps_per_second"],
            "particle_steps_per_cpu_s": r["particle_steps_per_cpu_second"], "grains_s": r["seconds_grains"],
            "fluid_s": r["seconds_fluid"], "wall_ms_grains": r["seconds_grains"] * ms,
            "wall_ms_fluid": r["seconds_fluid"] * ms,
            "mean_pressure": r["mean_pressure"], "load": r["load_average"][0]}


def _label(r: dict) -> str:
    if r["code"] == "yade":
        return "YADE PeriodicFlowEngine"
    if not r["moving"]:
        return "poregas fixed grains"
    default = " (default)" if r["throat_update_every"] == DEFAULT_UPDATES else ""
    return f"poregas moving, throat_update_every={r['throat_update_every']}{default}"


def summarise(results: list[dict]) -> None:
    """Print, per case over the repeats, the particle-steps per CPU second (range), the ratio to YADE's median,
    the median CPU split of a coupled step (ms) and the preconditioner solves a step."""
    groups: dict[str, list[dict]] = {}
    for r in results:
        groups.setdefault(_label(r), []).append(r)
    yade = groups.get("YADE PeriodicFlowEngine")
    ref = float(np.median([r["particle_steps_per_cpu_s"] for r in yade])) if yade else None
    print("summary: particle-steps per CPU second, one thread each, load "
          f"{min(r['load'] for r in results):.2f}-{max(r['load'] for r in results):.2f}, layer {_layer()}")
    for name, rs in groups.items():
        rate = [r["particle_steps_per_cpu_s"] for r in rs]
        line = f"  {name}: {min(rate) / 1e3:.0f}k-{max(rate) / 1e3:.0f}k"
        if ref:
            line += f" ({min(rate) / ref:.2f}-{max(rate) / ref:.2f}x YADE's median)"
        if rs[0]["code"] == "poregas":
            parts = ("grains", "geometry", "solve", "forces", "remesh", "other")
            line += "; CPU ms a step: " + ", ".join(
                f"{k} {np.median([r[f'cpu_ms_{k}'] for r in rs]):.2f}" for k in parts)
            if rs[0]["cg_iterations"] is not None:
                line += f"; preconditioner solves a step {np.median([r['cg_iterations'] for r in rs]) / rs[0]['steps']:.2f}"
        else:
            line += "; wall ms a step (its timers): grains " + \
                f"{np.median([r['wall_ms_grains'] for r in rs]):.2f}, fluid {np.median([r['wall_ms_fluid'] for r in rs]):.2f}"
        print(line, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--bulk-modulus", type=float, default=2.2e9)
    ap.add_argument("--remesh-every", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--warmup", type=int, default=10, help="untimed coupled steps first")
    ap.add_argument("--repeats", type=int, default=1, help="run every case this many times, interleaved")
    ap.add_argument("--yade", action="store_true", help="also YADE's PeriodicFlowEngine (3D only)")
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()
    if a.yade and a.dim != 3:
        raise SystemExit("fluid_dem_speed: --yade needs --dim 3 (YADE's flow engine is 3D)")
    pack = generate_packing(a.n, dim=a.dim, mean_radius=5e-4, seed=a.seed)
    fluid = Fluid(bulk_modulus=a.bulk_modulus, a0=0.02 * 5e-4, conductance="lubrication")
    dt, _ = time_step(pack, fluid, "implicit")
    rate = 0.05 / (a.steps * dt) * 0.01  # 0.05 % strain over the timed steps
    updates = sorted({1, DEFAULT_UPDATES}) + [0]
    cases = [("implicit", False, 1)] + [("implicit", True, k) for k in updates] + [("explicit", True, 1)]
    out = []
    for rep in range(a.repeats):
        for update, moving, every in cases:
            if update == "explicit" and rep:
                continue  # refused with water: once is enough
            try:
                r = case(pack, fluid, update, a.steps, moving, a.remesh_every, a.warmup, dt, rate, every)
            except ValueError as exc:  # the explicit update with water: far too many sub-steps
                print(f"update={update} moving={moving}: refused: {exc}", flush=True)
                continue
            out.append(r)
            print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()), flush=True)
        if a.yade:
            r = yade_case(pack, fluid, a.steps, a.warmup, dt, rate, a.remesh_every)
            out.append(r)
            print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()), flush=True)
    summarise(out)
    if a.json:
        from poregas.io.files import write_json

        write_json(a.json, {"results": out, "threads": numba.get_num_threads(), "layer": _layer()})


if __name__ == "__main__":
    main()
