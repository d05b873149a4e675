"""YADE script: dry DEM particle-steps per second on a sphere assembly, for the speed comparison.

Run by YADE, not by Python (``benchmarks/yade_dem.py``'s ``yade_speed`` does it)::

    yade -n -x -j1 benchmarks/yade_speed.py CONFIG.json

``CONFIG.json`` holds::

    packing         .xyzr file (poregas.packing.write_packing); a "# box:" line makes
                    the cell periodic (O.periodic, O.cell.setBox), else the grains
                    are free (no walls)
    out_json        where to write the result
    n_steps         timed steps
    warmup          untimed steps first (collider's first sort, allocation); default 100
    scale           multiply every length of the file (positions, radii, box) by this
                    (default 1)
    compress        isotropic affine compression of the cell and grains before the run
                    (a fraction of the lengths; default 0: the assembly as given)
    velocity_std    initial velocities numpy.random.default_rng(seed).normal(size=(n, 3))
    seed            times velocity_std (m/s; default 0: at rest), as dem_speed.py's poregas run
    young, stiffness_ratio, friction, density, local_damping, dt_safety   the model

The model is the one of ``yade_triaxial.py`` (``FrictMat``,
``Ip2_FrictMat_FrictMat_FrictPhys``, ``Law2_ScGeom_FrictPhys_CundallStrack``,
``NewtonIntegrator`` with Cundall damping, rotation integrated, no gravity), with
YADE's default ``InsertionSortCollider`` (Verlet distance 0.5 times the smallest
radius). ``O.dt = dt_safety * PWaveTimeStep()``. The threads are YADE's ``-j``
option. Writes ``particle_steps_per_second = n_grains * n_steps / seconds``
(wall-clock of ``O.run(n_steps, True)`` alone), the same per second of the process's
CPU time (``particle_steps_per_cpu_second``: on one thread, the rate an idle machine
would show when other jobs share the cores; the load average is written beside it),
the thread count and the dt.
"""

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # _yade_common beside this script
from _yade_common import read_config, read_xyzr  # noqa: E402

DEFAULTS = {"warmup": 100, "compress": 0.0, "scale": 1.0, "velocity_std": 0.0, "seed": 0, "young": 1e8,
            "stiffness_ratio": 0.25, "friction": 0.5, "density": 2650.0, "local_damping": 0.0, "dt_safety": 0.5}
cfg = read_config(sys.argv[1], DEFAULTS)
if not (isinstance(cfg.get("n_steps"), int) and cfg["n_steps"] >= 1):
    raise SystemExit(f"yade_speed: n_steps must be an integer >= 1, got {cfg.get('n_steps')!r}")
if not 0 <= cfg["compress"] < 0.1:
    raise SystemExit(f"yade_speed: compress must be in [0, 0.1), got {cfg['compress']!r}")

spheres, box = read_xyzr(cfg["packing"])

scale = cfg["scale"] * (1.0 - cfg["compress"])
mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                  frictionAngle=math.atan(cfg["friction"]), density=cfg["density"]))
if box is not None:
    O.periodic = True
    O.cell.setBox(*[scale * v for v in box])
ids = O.bodies.append([sphere((scale * x, scale * y, scale * z), cfg["scale"] * r, material=mat)
                       for x, y, z, r in spheres])
if cfg["velocity_std"] > 0:
    import numpy as np

    vel = np.random.default_rng(cfg["seed"]).normal(size=(len(ids), 3)) * cfg["velocity_std"]
    for b, u in zip(ids, vel):
        O.bodies[b].state.vel = Vector3(*map(float, u))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=cfg["local_damping"], gravity=(0, 0, 0)),
]
O.dt = cfg["dt_safety"] * PWaveTimeStep()
O.run(cfg["warmup"], True)
t, c = time.perf_counter(), time.process_time()
O.run(cfg["n_steps"], True)
seconds, cpu_seconds = time.perf_counter() - t, time.process_time() - c
n = len(spheres)
contacts = sum(1 for i in O.interactions if i.isReal and i.phys.normalForce.norm() > 0)
result = {
    "code": "yade",
    "yade_version": version,
    "n_grains": n,
    "n_steps": cfg["n_steps"],
    "seconds": seconds,
    "particle_steps_per_second": n * cfg["n_steps"] / seconds,
    "cpu_seconds": cpu_seconds,
    "particle_steps_per_cpu_second": n * cfg["n_steps"] / cpu_seconds,
    "load_average": os.getloadavg(),
    "threads": O.numThreads,
    "dt": O.dt,
    "periodic": box is not None,
    "contacts_per_grain": 2.0 * contacts / n,
    "config": cfg,
}
with open(cfg["out_json"] + ".tmp", "w") as fh:
    json.dump(result, fh, indent=2)
os.replace(cfg["out_json"] + ".tmp", cfg["out_json"])
print("yade_speed: %d grains, %d steps in %.3f s: %.4g particle-steps/s on %d thread(s)"
      % (n, cfg["n_steps"], seconds, result["particle_steps_per_second"], O.numThreads))
