"""YADE script: coupled DEM + pore-fluid particle-steps per second (PeriodicFlowEngine), for the speed comparison.

Run by YADE, not by Python (``benchmarks/fluid_dem_speed.py --yade`` does it)::

    yade -n -x -j1 benchmarks/yade_flow_speed.py CONFIG.json

``CONFIG.json`` holds::

    packing         .xyzr file with a "# box:" line (periodic cell; poregas.packing.write_packing)
    out_json        where to write the result
    n_steps         timed steps
    warmup          untimed steps first (the first triangulation and factorisation); default 10
    dt              the time step (s): the one poregas's run takes, so both integrate the same motion
    strain_rate     compressive true strain rate of every cell axis (1/s), O.cell.velGrad = -rate I
    young, stiffness_ratio, friction, density, local_damping   the DEM model (as yade_speed.py)
    bulk_modulus    the fluid's K_f (Pa; FlowEngine.fluidBulkModulus: compressible fluid)
    viscosity       Pa s
    mesh_update     FlowEngine.meshUpdateInterval (re-triangulation every this many steps; YADE's default 1000)

What YADE's FlowEngine does per step in this configuration (its sources,
``pkg/pfv/FlowEngine.ipp.in`` and ``lib/triangulation/FlowBoundingSphereLinSolv.ipp``):
the cell volumes and their rates (``updateVolumes``), the right-hand side (the
volume rates and, with ``fluidBulkModulus``, ``p / (K_f dt invVoidVolume)``), one
solve with the CHOLMOD factor, and the pressure forces from the facet cache
(``computeFacetForcesWithCache``). The conductances (``kNorm``), the void
volumes of the compressibility term, the matrix (``isLinearSystemSet``) and its
factor are made at a triangulation only: every ``meshUpdateInterval`` steps or
past a cumulative volumetric strain ``defTolerance``. poregas's like-for-like
case is ``FluidDEM(throat_update_every=0)``.

The DEM is ``yade_speed.py``'s (FrictMat, CundallStrack, NewtonIntegrator with Cundall
damping); the fluid is ``PeriodicFlowEngine`` with CHOLMOD (``useSolver=3``), one
thread (``multithread=False``: the triangulation is not run in a background thread).
Writes ``particle_steps_per_second = n * n_steps / seconds`` of ``O.run(n_steps, True)``
and of the process's CPU time, the engines' own time split (``O.timingEnabled``:
``seconds_fluid`` the flow engine's, ``seconds_grains`` the others'), the remeshes
done, the mean pore pressure and the load average.
"""

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # _yade_common beside this script
from _yade_common import read_config, read_xyzr  # noqa: E402

DEFAULTS = {"warmup": 10, "young": 1e8, "stiffness_ratio": 0.25, "friction": 0.5, "density": 2650.0,
            "local_damping": 0.2, "bulk_modulus": 2.2e9, "viscosity": 1e-3, "mesh_update": 1000}
cfg = read_config(sys.argv[1], DEFAULTS)
for k in ("n_steps", "dt", "strain_rate"):
    if k not in cfg:
        raise SystemExit(f"yade_flow_speed: the config needs {k!r}")

spheres, box = read_xyzr(cfg["packing"])
if box is None:
    raise SystemExit(f"{cfg['packing']}: no '# box:' line; the flow benchmark needs a periodic cell")

mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                  frictionAngle=math.atan(cfg["friction"]), density=cfg["density"]))
O.periodic = True
O.cell.setBox(*box)
O.bodies.append([sphere((x, y, z), r, material=mat) for x, y, z, r in spheres])
flow = PeriodicFlowEngine(label="flow", useSolver=3, multithread=False, fluidBulkModulus=cfg["bulk_modulus"],
                          viscosity=cfg["viscosity"], meshUpdateInterval=cfg["mesh_update"], dead=False)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    flow,
    NewtonIntegrator(damping=cfg["local_damping"], gravity=(0, 0, 0)),
]
O.dt = cfg["dt"]
rate = cfg["strain_rate"]
O.cell.velGrad = Matrix3(-rate, 0, 0, 0, -rate, 0, 0, 0, -rate)
O.run(cfg["warmup"], True)
O.timingEnabled = True
for e in O.engines:
    e.execTime = 0
t, c = time.perf_counter(), time.process_time()
O.run(cfg["n_steps"], True)
seconds, cpu_seconds = time.perf_counter() - t, time.process_time() - c
n = len(spheres)
fluid_ns = flow.execTime
grain_ns = sum(e.execTime for e in O.engines if e is not flow)
result = {
    "code": "yade",
    "yade_version": version,
    "n_grains": n,
    "n_steps": cfg["n_steps"],
    "n_cells": flow.nCells(),
    "seconds": seconds,
    "particle_steps_per_second": n * cfg["n_steps"] / seconds,
    "cpu_seconds": cpu_seconds,
    "particle_steps_per_cpu_second": n * cfg["n_steps"] / cpu_seconds,
    "seconds_fluid": fluid_ns * 1e-9,
    "seconds_grains": grain_ns * 1e-9,
    "mean_pressure": flow.averagePressure(),
    "load_average": os.getloadavg(),
    "threads": O.numThreads,
    "dt": O.dt,
    "config": cfg,
}
with open(cfg["out_json"] + ".tmp", "w") as fh:
    json.dump(result, fh, indent=2)
os.replace(cfg["out_json"] + ".tmp", cfg["out_json"])
print("yade_flow_speed: %d grains, %d cells, %d steps in %.3f s: %.4g particle-steps/s on %d thread(s)"
      % (n, result["n_cells"], cfg["n_steps"], seconds, result["particle_steps_per_second"], O.numThreads))
