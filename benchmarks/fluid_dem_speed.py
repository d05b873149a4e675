"""Coupled DEM + single-fluid speed: particle-steps per second and the cost split (grains / fluid / remeshing).

    NUMBA_NUM_THREADS=1 python benchmarks/fluid_dem_speed.py --dim 3 --n 1000 --steps 200

A jammed periodic pack (poregas's generator), water-saturated, compacted at a
constant cell strain rate (so the grains move, the domains change volume and
the implicit update refactorises every step), for each pressure update; also
the fixed-grain case (one factorisation reused). Prints one line per case.
YADE's FlowEngine on the same assembly is the issue's reference (0.44 M
particle-steps/s coupled at 1,000 spheres on this machine); it is not run here.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.fluid import Fluid
from poregas.dem.fluid_dem import FluidDEM
from poregas.packing import generate_packing


def case(pack, fluid, update: str, steps: int, moving: bool, remesh_every: int) -> dict:
    material = Material(young=1e8, local_damping=0.2)
    probe = FluidDEM(DEMSimulation(pack, material), fluid, pressure_update=update)
    probe.dem.prepare()
    ds = probe.dem.state
    mesh = probe._build(ds.x, ds.lengths, ds.origin)
    limit = probe.fluid_time_step(mesh, probe._geometry(mesh, ds.x, ds.lengths, np.zeros(mesh.n_domains)))
    dt = min(0.2 * probe.dem.dt_critical, 0.9 * limit)
    sim = DEMSimulation(pack, material, dt=dt, fixed=None if moving else np.ones(pack.n, bool))
    model = FluidDEM(sim, fluid, pressure_update=update, steps_per_record=steps, remesh_every=remesh_every)
    ctrl = Control(strain_rate={a: 0.05 / (steps * dt) * 0.01 for a in "xyz"[:pack.dim]}) if moving else Control()
    model.prepare()
    t0 = time.perf_counter()
    row = model.step(ctrl)
    wall = time.perf_counter() - t0
    s = model.conclude().summary()
    return {"update": update, "moving": moving, "n": pack.n, "domains": s["n_domains"], "dt": dt,
            "dt_fluid_limit_dem": limit, "steps": steps, "wall_s": wall,
            "particle_steps_per_s": pack.n * steps / wall, "grains_s": s["seconds_grains"],
            "fluid_s": s["seconds_fluid"], "remesh_s": s["seconds_remesh"], "remeshes": s["remeshes"],
            "substeps": s["fluid_substeps"], "factorisations": s["factorisations"],
            "mean_pressure": row["mean_pressure"], "mass_balance_error": row["mass_balance_error"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--bulk-modulus", type=float, default=2.2e9)
    ap.add_argument("--remesh-every", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    pack = generate_packing(a.n, dim=a.dim, mean_radius=5e-4, seed=a.seed)
    fluid = Fluid(bulk_modulus=a.bulk_modulus, a0=0.02 * 5e-4, conductance="lubrication")
    for update, moving in (("implicit", False), ("implicit", True), ("explicit", True)):
        try:
            r = case(pack, fluid, update, a.steps, moving, a.remesh_every)
        except ValueError as exc:  # the explicit update with water: far too many sub-steps
            print(f"update={update} moving={moving}: refused: {exc}", flush=True)
            continue
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()), flush=True)


if __name__ == "__main__":
    main()
