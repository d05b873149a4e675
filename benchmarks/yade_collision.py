"""YADE script: a few free spheres colliding with friction and spin, for the contact-law check against poregas.

Run by YADE (``benchmarks/yade_dem.py``'s ``yade_collision`` does it)::

    yade -n -x -j1 benchmarks/yade_collision.py CONFIG.json

``CONFIG.json``: ``spheres`` (rows ``x y z r vx vy vz wx wy wz``), ``young,
stiffness_ratio, friction, density``, ``dt``, ``n_steps``, ``out_json``. No walls, no
gravity, no damping: ``FrictMat`` + ``Ip2_FrictMat_FrictMat_FrictPhys`` +
``Law2_ScGeom_FrictPhys_CundallStrack``, ``NewtonIntegrator(damping=0)``. Writes the
final positions, velocities and angular velocities (YADE's leap-frog velocities are
those of the half step; after the spheres separate no force acts, so they are exact)
and the largest normal force seen.
"""

import json
import math
import os
import sys

with open(sys.argv[1]) as fh:
    cfg = json.load(fh)
mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                  frictionAngle=math.atan(cfg["friction"]), density=cfg["density"]))
for row in cfg["spheres"]:
    x, y, z, r, vx, vy, vz, wx, wy, wz = map(float, row)
    b = O.bodies[O.bodies.append(sphere((x, y, z), r, material=mat))]
    b.state.vel = Vector3(vx, vy, vz)
    b.state.angVel = Vector3(wx, wy, wz)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
]
O.dt = float(cfg["dt"])
fmax = 0.0
contact_steps = 0
for _ in range(int(cfg["n_steps"])):
    O.step()
    f = max((i.phys.normalForce.norm() for i in O.interactions if i.isReal), default=0.0)
    contact_steps += f > 0
    fmax = max(fmax, f)
out = {
    "x": [list(b.state.pos) for b in O.bodies],
    "v": [list(b.state.vel) for b in O.bodies],
    "w": [list(b.state.angVel) for b in O.bodies],
    "max_normal_force": fmax,
    "contact_steps": contact_steps,
    "dt": O.dt,
    "yade_version": version,
}
with open(cfg["out_json"] + ".tmp", "w") as fh:
    json.dump(out, fh, indent=2)
os.replace(cfg["out_json"] + ".tmp", cfg["out_json"])
