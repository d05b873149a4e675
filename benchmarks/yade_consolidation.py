"""YADE script: the drained consolidation of ``poregas dem consolidation`` with YADE's FlowEngine, side by side.

Run by YADE, not by Python (``benchmarks/consolidation_vs_yade.py`` does it)::

    yade -n -x -j1 benchmarks/yade_consolidation.py CONFIG.json

``CONFIG.json`` holds (SI units, compression positive; the loaded axis is YADE's y,
the one ``TriaxialStressController`` calls vertical)::

    packing        .xyzr file of spheres (poregas.packing.write_packing; a "# box:" line is ignored)
    walls          [[lo_x, lo_y, lo_z], [hi_x, hi_y, hi_z]] inner wall faces
    out_csv, out_json
    young, stiffness_ratio, friction, density, local_damping   the DEM model (yade_triaxial.py's)
    confining      stress of the dry consolidation on every wall (Pa)
    load           total-stress step on the top wall (Pa)
    bulk_modulus, viscosity   the fluid (FlowEngine.fluidBulkModulus, .viscosity)
    dt             the time step (s)
    rest_steps     steps of the dry consolidation (all walls servo'd to ``confining``)
    steps          steps of the consolidation after the load step
    record_every   steps between two rows
    preload        overconsolidation, as poregas's ``--preload``: after the dry consolidation the top wall is
                   taken oedometrically (lateral walls fixed) to ``confining + preload * load`` and back to
                   ``confining``, ``cycle_steps`` steps each (default 0: no cycle)
    permeability_factor   FlowEngine.permeabilityFactor, a uniform multiplier of YADE's throat conductances
                   (default 1: YADE's own law)

Before the load step, YADE's own permeability of the consolidated sample is measured: the
top and bottom walls drained at 1 Pa and 0 (the fluid incompressible, one step),
``k = mu Q H / (A dp)`` with Q the flux through the top wall (``getBoundaryFlux``).

The fluid is ``FlowEngine`` (CHOLMOD, ``useSolver=3``, one thread): its own pore
network (regular triangulation of the spheres, walls as boundaries), its own
conductance law (Poiseuille through the throats' hydraulic radius), the top wall
drained (``bndCondIsPressure`` at 0) and the others impermeable. The lateral walls
are fixed after the dry consolidation (oedometric, as poregas's periodic lateral
cell), the top wall servo'd by ``TriaxialStressController`` to ``confining + load``
(YADE's controller counts the contact forces on the wall; at the drained top the
fluid's push is zero, so that is the total stress there, as in poregas).

Writes ``out_csv`` (``time, settlement, top_stress, mean_pressure``, time from the
step) and ``out_json`` (steps, seconds, cells, the final settlement, dt, the measured
``permeability``, the sample's ``height`` and cross-section ``area``).
"""

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # _yade_common beside this script
from _yade_common import read_config, read_xyzr  # noqa: E402

cfg = read_config(sys.argv[1], {"permeability_factor": 1.0})
spheres = read_xyzr(cfg["packing"])[0]  # walls, not a periodic cell: a "# box:" line is not used

mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                  frictionAngle=math.atan(cfg["friction"]), density=cfg["density"]))
wall_mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"], frictionAngle=0.0,
                                       density=0.0))
lo, hi = cfg["walls"]
walls = aabbWalls([Vector3(*lo), Vector3(*hi)], thickness=0.0, material=wall_mat)
wall_ids = O.bodies.append(walls)
O.bodies.append([sphere((x, y, z), r, material=mat) for x, y, z, r in spheres])

conf = cfg["confining"]
triax = TriaxialStressController(wall_left_id=wall_ids[0], wall_right_id=wall_ids[1], wall_bottom_id=wall_ids[2],
                                 wall_top_id=wall_ids[3], wall_back_id=wall_ids[4], wall_front_id=wall_ids[5],
                                 internalCompaction=False, stressMask=7, goal1=-conf, goal2=-conf, goal3=-conf,
                                 thickness=0.0, max_vel=1.0, label="triax")
flow = FlowEngine(dead=True, label="flow", useSolver=3, multithread=False,
                  permeabilityFactor=cfg["permeability_factor"])
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    flow,
    triax,
    NewtonIntegrator(damping=cfg["local_damping"], gravity=(0, 0, 0)),
]
O.dt = cfg["dt"]
O.run(cfg["rest_steps"], True)

# overconsolidation: an oedometric load-unload cycle of the dry sample (lateral walls fixed from here on)
triax.stressMask = 2
triax.goal1 = triax.goal3 = 0.0
if cfg.get("preload", 0.0) > 0:
    for goal in (conf + cfg["preload"] * cfg["load"], conf):
        triax.goal2 = -goal
        O.run(cfg["cycle_steps"], True)

# YADE's permeability of the consolidated sample: steady flow between the drained top and bottom walls
triax.goal2 = -conf
flow.dead = False
flow.fluidBulkModulus = 0.0
flow.viscosity = cfg["viscosity"]
flow.boundaryUseMaxMin = [0, 0, 0, 0, 0, 0]
flow.bndCondIsPressure = [0, 0, 1, 1, 0, 0]
flow.bndCondValue = [0, 0, 0, 1.0, 0, 0]
flow.updateTriangulation = True
O.run(1, True)
height = O.bodies[wall_ids[3]].state.pos[1] - O.bodies[wall_ids[2]].state.pos[1]
area = (O.bodies[wall_ids[1]].state.pos[0] - O.bodies[wall_ids[0]].state.pos[0]) * \
    (O.bodies[wall_ids[5]].state.pos[2] - O.bodies[wall_ids[4]].state.pos[2])
flux = abs(flow.getBoundaryFlux(wall_ids[3]))
permeability = cfg["viscosity"] * flux * height / (area * 1.0)

# oedometric: lateral walls fixed, the top wall servo'd to the total stress; the fluid switched on
triax.goal2 = -(conf + cfg["load"])
flow.fluidBulkModulus = cfg["bulk_modulus"]
flow.bndCondIsPressure = [0, 0, 0, 1, 0, 0]
flow.bndCondValue = [0, 0, 0, 0, 0, 0]
flow.updateTriangulation = True
flow.meshUpdateInterval = 200
flow.defTolerance = 0.3
top = O.bodies[wall_ids[3]]
y0 = top.state.pos[1]
t0 = O.time
rows = []
start = time.perf_counter()
done = 0
while done < cfg["steps"]:
    n = min(cfg["record_every"], cfg["steps"] - done)
    O.run(n, True)
    done += n
    rows.append((O.time - t0, y0 - top.state.pos[1], -triax.stress(triax.wall_top_id)[1], flow.averagePressure()))
seconds = time.perf_counter() - start

with open(cfg["out_csv"] + ".tmp", "w") as fh:
    fh.write("time,settlement,top_stress,mean_pressure\n")
    for row in rows:
        fh.write(",".join(repr(float(v)) for v in row) + "\n")
os.replace(cfg["out_csv"] + ".tmp", cfg["out_csv"])
result = {"code": "yade", "yade_version": version, "n_grains": len(spheres), "steps": cfg["steps"],
          "seconds": seconds, "n_cells": flow.nCells(), "dt": O.dt, "final_settlement": rows[-1][1],
          "permeability": permeability, "height": height, "area": area,
          "permeability_factor": cfg["permeability_factor"],
          "config": cfg}
with open(cfg["out_json"] + ".tmp", "w") as fh:
    json.dump(result, fh, indent=2)
os.replace(cfg["out_json"] + ".tmp", cfg["out_json"])
print("yade_consolidation: %d grains, %d cells, %d steps in %.3f s" % (len(spheres), flow.nCells(), cfg["steps"],
                                                                      seconds))
