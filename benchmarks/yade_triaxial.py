"""YADE script: the triaxial test of ``poregas dem triaxial`` on a packing file, for the side-by-side comparison.

Run by YADE, not by Python (``benchmarks/yade_dem.py`` does it for you)::

    yade -n -x -j1 benchmarks/yade_triaxial.py CONFIG.json

``CONFIG.json`` holds (SI units, compression positive)::

    packing           path of an .xyzr file (poregas.packing.write_packing; a "# box:"
                      line is ignored: the walls go where "walls" says)
    out_csv, out_json where to write the curve and the summary
    young, stiffness_ratio, friction, density, local_damping     the material
    wall_friction     friction coefficient of the grain-wall contacts
    consolidation_friction   grain friction during consolidation (grain-wall: the
                      lower of it and wall_friction); null: friction throughout
    confining         the confining stress (Pa, > 0)
    strain_rate       axial strain rate of the loading (1/s, > 0)
    axial_strain_end  the loading stops at this axial strain
    axial_axis        0, 1 or 2 (default 2: z)
    walls             [[lo_x, lo_y, lo_z], [hi_x, hi_y, hi_z]] inner wall faces
                      (default: the grains' bounding box)
    dt_safety         O.dt = dt_safety * PWaveTimeStep(); or "dt" to give it
    stress_tol        the consolidation ends when every wall stress is within
    unbalanced_tol    stress_tol * confining and YADE's unbalancedForce() < this
    record_every      steps between two rows of the curve
    rattler_below     grains with fewer contacts are rattlers (coordination)
    max_steps         refuse to run longer than this (consolidation + loading)
    avoid_ratcheting  YADE's Ig2_Sphere_Sphere_ScGeom.avoidGranularRatcheting (default
                      true: the relative velocity of a contact from the radii; false:
                      from the contact point, lever arms r - overlap/2, as poregas)
    stiffness_update_interval  steps between two sums of the wall stiffness (YADE's
                      default 10; poregas sums it every step: 1)
    strain_damping    TriaxialStressController.strainDamping of the axial walls
                      (default 0.99: full speed after about 100 steps; 0: at once,
                      as poregas)
    max_vel           TriaxialStressController.max_vel (m/s; YADE's default 1): its cap on a
                      servo wall's demanded move per step, max_vel dt times 3 L_axis / (Lx + Ly +
                      Lz), before the memory 0.8 adds the last move
    check_every       steps between two checks of the consolidation criterion (100)
    consolidation_steps   consolidate for exactly this many steps instead (the criterion
                      is not checked; null: until it is met)

The model is the one poregas's DEM implements (its brief and YADE's manual):

- ``FrictMat(young=E, poisson=ks/kn, frictionAngle=atan(mu), density=rho)`` with
  ``Ip2_FrictMat_FrictMat_FrictPhys``: ``kn = 2 E r1 r2 / (r1 + r2)``, ``ks = poisson kn``;
  a sphere on a wall ``kn = E r`` (YADE sets both reference radii to the sphere's);
  ``Law2_ScGeom_FrictPhys_CundallStrack``: linear springs, no tension, incremental
  shear spring rotated with the contact, Coulomb cap ``|fs| <= tan(phi) fn``;
- ``NewtonIntegrator(damping=alpha)``: Cundall local damping, rotation integrated,
  no gravity;
- six rigid box walls (``utils.aabbWalls``) driven by YADE's own
  ``TriaxialStressController``: its servo moves each stress-controlled wall per step
  by ``(F_wall - sigma_goal A) / k_wall`` (``k_wall`` = sum of its contacts' kn), capped
  at ``max_vel dt`` and smoothed (``stressDamping``); the two axial walls move at the
  constant speed ``strain_rate * L0 / 2`` each (engineering strain rate, as poregas:
  the controller's true-rate goal is reset to ``strain_rate * L0 / L`` after every
  record), reached through YADE's smoothing ``strainDamping`` (``strain_damping``,
  0.99 by default: the full speed after about 100 steps).

Phases: isotropic consolidation (all walls servo'd to ``confining``) until every wall
stress is within ``stress_tol`` and the unbalanced force is below ``unbalanced_tol``
at a check (every ``check_every`` steps; the summary's ``consolidation.log`` holds each
check), or for ``consolidation_steps``, then loading along ``axial_axis`` at constant ``strain_rate`` with the lateral walls
servo'd to ``confining``. Strains are engineering strains from the start of loading
(compression positive): ``axial = (L0 - L) / L0``, ``volumetric = (V0 - V) / V0``
(dilation negative), from the inner wall faces. Stresses are wall forces over the
current face areas; ``deviator = sigma_axial - mean(lateral)``; ``confining`` the mean
lateral wall stress. Coordination (poregas's rule): contacts with a positive normal
force (grain-grain and grain-wall) per grain, over grains with at least
``rattler_below`` (default 3) of them.

Writes ``out_csv`` (``axial_strain, deviator_stress, volumetric_strain,
confining_stress, coordination, step, time, unbalanced_force``) and ``out_json``
(peak deviator, strains at the peak, friction angles, dt, steps, seconds of stepping).
"""

import json
import math
import os
import sys
import time

from yade import utils

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # _yade_common beside this script
from _yade_common import read_config, read_xyzr  # noqa: E402

AXES = "xyz"


def checked_config(path):
    """The configuration at ``path`` with its defaults, checked (SystemExit naming the key)."""
    defaults = {
        "wall_friction": 0.0,
        "local_damping": 0.7,
        "axial_axis": 2,
        "walls": None,
        "dt_safety": 0.5,
        "dt": None,
        "stress_tol": 0.01,
        "unbalanced_tol": 0.01,
        "record_every": 200,
        "rattler_below": 3,
        "max_steps": 50_000_000,
        "check_every": 100,
        "consolidation_friction": None,
        "avoid_ratcheting": True,
        "stiffness_update_interval": 10,
        "strain_damping": 0.99,
        "consolidation_steps": None,
        "max_vel": 1.0,
    }
    cfg = read_config(path, defaults)
    for k in ("young", "stiffness_ratio", "density", "confining", "strain_rate", "axial_strain_end", "max_vel"):
        if not (isinstance(cfg.get(k), (int, float)) and cfg[k] > 0):
            raise SystemExit(f"yade_triaxial: {k} must be a number > 0, got {cfg.get(k)!r}")
    if not (0 <= cfg["friction"] and 0 <= cfg["wall_friction"] and 0 <= cfg["local_damping"] < 1):
        raise SystemExit("yade_triaxial: friction >= 0, wall_friction >= 0, 0 <= local_damping < 1 required")
    if not (isinstance(cfg["stiffness_update_interval"], int) and cfg["stiffness_update_interval"] >= 1):
        raise SystemExit(f"yade_triaxial: stiffness_update_interval must be an integer >= 1, "
                         f"got {cfg['stiffness_update_interval']!r}")
    if not (isinstance(cfg["check_every"], int) and cfg["check_every"] >= 1):
        raise SystemExit(f"yade_triaxial: check_every must be an integer >= 1, got {cfg['check_every']!r}")
    n_iso = cfg["consolidation_steps"]
    if n_iso is not None and not (isinstance(n_iso, int) and n_iso >= 1):
        raise SystemExit(f"yade_triaxial: consolidation_steps must be an integer >= 1 or null, got {n_iso!r}")
    if not 0 <= cfg["strain_damping"] < 1:
        raise SystemExit(f"yade_triaxial: strain_damping must be in [0, 1), got {cfg['strain_damping']!r}")
    return cfg


cfg = checked_config(sys.argv[1])
spheres = [((x, y, z), r) for x, y, z, r in read_xyzr(cfg["packing"])[0]]
ax = int(cfg["axial_axis"])
lateral = [a for a in range(3) if a != ax]
S0 = float(cfg["confining"])

mu_c = cfg["friction"] if cfg["consolidation_friction"] is None else float(cfg["consolidation_friction"])
wall_mu_c = min(mu_c, cfg["wall_friction"])
grain_mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                        frictionAngle=math.atan(mu_c), density=cfg["density"], label="grains"))
wall_mat = O.materials.append(FrictMat(young=cfg["young"], poisson=cfg["stiffness_ratio"],
                                       frictionAngle=math.atan(wall_mu_c), density=cfg["density"], label="walls"))
if cfg["walls"] is None:
    lo = [min(c[a] - r for c, r in spheres) for a in range(3)]
    hi = [max(c[a] + r for c, r in spheres) for a in range(3)]
else:
    lo, hi = [list(map(float, v)) for v in cfg["walls"]]
thickness = 0.1 * min(h - l for h, l in zip(hi, lo))
walls = utils.aabbWalls([Vector3(*lo), Vector3(*hi)], thickness=thickness, oversizeFactor=1.5, material=wall_mat)
wall_ids = O.bodies.append(walls)  # x-, x+, y-, y+, z-, z+
grain_ids = O.bodies.append([sphere(c, r, material=grain_mat) for c, r in spheres])
n_grains = len(grain_ids)

triax = TriaxialStressController(
    thickness=thickness, stressMask=7, internalCompaction=False,
    goal1=-S0, goal2=-S0, goal3=-S0, computeStressStrainInterval=1,
    stiffnessUpdateInterval=int(cfg["stiffness_update_interval"]), max_vel=float(cfg["max_vel"]),
    wall_left_id=wall_ids[0], wall_right_id=wall_ids[1], wall_bottom_id=wall_ids[2],
    wall_top_id=wall_ids[3], wall_back_id=wall_ids[4], wall_front_id=wall_ids[5], label="triax",
)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=bool(cfg["avoid_ratcheting"])),
                     Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    triax,
    NewtonIntegrator(damping=cfg["local_damping"], gravity=(0, 0, 0)),
]
pwave = PWaveTimeStep()
O.dt = float(cfg["dt"]) if cfg["dt"] else cfg["dt_safety"] * pwave


def inner_box():
    """Lower and upper inner wall faces per axis (walls are boxes of half-thickness t/2)."""
    pos = [O.bodies[i].state.pos for i in wall_ids]
    half = 0.5 * thickness
    return [pos[2 * a][a] + half for a in range(3)], [pos[2 * a + 1][a] - half for a in range(3)]


def wall_stresses():
    """Compressive normal stress on each of the six walls (force / current face area)."""
    lo_, hi_ = inner_box()
    lengths = [h - l for h, l in zip(hi_, lo_)]
    out = []
    for a in range(3):
        area = lengths[(a + 1) % 3] * lengths[(a + 2) % 3]
        out.append(-O.forces.f(wall_ids[2 * a])[a] / area)
        out.append(O.forces.f(wall_ids[2 * a + 1])[a] / area)
    return out, lengths


def coordination():
    count = {}
    for i in O.interactions:
        if not i.isReal or i.phys.normalForce.norm() <= 0:
            continue
        for b in (i.id1, i.id2):
            count[b] = count.get(b, 0) + 1
    z = [count.get(b, 0) for b in grain_ids]
    kept = [c for c in z if c >= cfg["rattler_below"]]
    return sum(kept) / len(kept) if kept else 0.0


# ---- isotropic consolidation: until the criterion holds at a check, or for consolidation_steps
t0 = time.perf_counter()
iso_steps = 0
grain_volume = sum(4 / 3 * math.pi * r**3 for _, r in spheres)
iso_log = {"step": [], "max_stress_error": [], "unbalanced_force": [], "porosity": []}
while True:
    n_iso = cfg["consolidation_steps"]
    O.run(cfg["check_every"] if n_iso is None else min(cfg["check_every"], n_iso - iso_steps), True)
    iso_steps = O.iter
    s, L = wall_stresses()
    err = max(abs(v - S0) for v in s) / S0
    unbalanced = utils.unbalancedForce()
    for key, value in (("step", iso_steps), ("max_stress_error", err), ("unbalanced_force", unbalanced),
                       ("porosity", 1 - grain_volume / (L[0] * L[1] * L[2]))):
        iso_log[key].append(value)
    if (n_iso is None and err < cfg["stress_tol"] and unbalanced < cfg["unbalanced_tol"]) or iso_steps == n_iso:
        break
    if iso_steps > cfg["max_steps"]:
        raise SystemExit(f"yade_triaxial: consolidation did not converge in {iso_steps} steps (wall stresses {s})")
iso_seconds = time.perf_counter() - t0
_, L0 = wall_stresses()
V0 = L0[0] * L0[1] * L0[2]
iso_state = {"porosity": 1 - grain_volume / V0, "lengths": L0, "steps": iso_steps, "log": iso_log}

# ---- the friction of the test (Ip2_FrictMat_FrictMat_FrictPhys takes the lower of the two materials' angles)
O.materials[grain_mat].frictionAngle = math.atan(cfg["friction"])
O.materials[wall_mat].frictionAngle = math.atan(cfg["wall_friction"])
wall_set = set(wall_ids)
for inter in O.interactions:
    if inter.isReal:
        on_wall = inter.id1 in wall_set or inter.id2 in wall_set
        inter.phys.tangensOfFrictionAngle = min(cfg["friction"], cfg["wall_friction"]) if on_wall else cfg["friction"]

# ---- axial loading at constant confining stress
triax.stressMask = sum(1 << a for a in lateral)
setattr(triax, f"goal{ax + 1}", -cfg["strain_rate"])
triax.strainDamping = float(cfg["strain_damping"])
rows = {k: [] for k in ("axial_strain", "deviator_stress", "volumetric_strain", "confining_stress", "coordination",
                        "step", "time", "unbalanced_force")}


def record():
    s, L = wall_stresses()
    sa = 0.5 * (s[2 * ax] + s[2 * ax + 1])
    sl = sum(0.5 * (s[2 * a] + s[2 * a + 1]) for a in lateral) / 2
    rows["axial_strain"].append((L0[ax] - L[ax]) / L0[ax])
    rows["deviator_stress"].append(sa - sl)
    rows["volumetric_strain"].append((V0 - L[0] * L[1] * L[2]) / V0)
    rows["confining_stress"].append(sl)
    rows["coordination"].append(coordination())
    rows["step"].append(O.iter)
    rows["time"].append(O.time)
    rows["unbalanced_force"].append(utils.unbalancedForce())
    return rows["axial_strain"][-1]


t1 = time.perf_counter()
stepping = 0.0
record()
load_steps = 0
while rows["axial_strain"][-1] < cfg["axial_strain_end"]:
    t = time.perf_counter()
    O.run(cfg["record_every"], True)
    stepping += time.perf_counter() - t
    load_steps += cfg["record_every"]
    record()
    # constant wall speed rate * L0 / 2 (engineering strain rate, as poregas): the
    # controller moves the walls at goal * current length / 2
    _, L = wall_stresses()
    setattr(triax, f"goal{ax + 1}", -cfg["strain_rate"] * L0[ax] / L[ax])
    if iso_steps + load_steps > cfg["max_steps"]:
        raise SystemExit(f"yade_triaxial: loading did not reach axial strain {cfg['axial_strain_end']} in {load_steps} steps")

with open(cfg["out_csv"] + ".tmp", "w") as fh:
    names = list(rows)
    fh.write(",".join(names) + "\n")
    for vals in zip(*(rows[k] for k in names)):
        fh.write(",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in vals) + "\n")
os.replace(cfg["out_csv"] + ".tmp", cfg["out_csv"])

q = rows["deviator_stress"]
k = max(range(len(q)), key=q.__getitem__)
s3 = rows["confining_stress"][k]
summary = {
    "code": "yade",
    "yade_version": version,
    "n_grains": n_grains,
    "dt": O.dt,
    "pwave_time_step": pwave,
    "dt_safety": cfg["dt_safety"] if not cfg["dt"] else None,
    "peak_deviator_stress": q[k],
    "axial_strain_at_peak": rows["axial_strain"][k],
    "volumetric_strain_at_peak": rows["volumetric_strain"][k],
    "peak_friction_angle_deg": math.degrees(math.asin(q[k] / (q[k] + 2 * s3))),
    "consolidation": iso_state,
    "consolidation_steps": iso_steps,
    "loading_steps": load_steps,
    "steps": iso_steps + load_steps,
    "seconds": iso_seconds + stepping,
    "threads": O.numThreads,
    "servo": "TriaxialStressController (YADE)",
    "config": cfg,
}
with open(cfg["out_json"] + ".tmp", "w") as fh:
    json.dump(summary, fh, indent=2)
os.replace(cfg["out_json"] + ".tmp", cfg["out_json"])
print("yade_triaxial: peak deviator %.6g Pa at axial strain %.4g, volumetric strain %.4g; %d steps, dt %.4g s"
      % (q[k], rows["axial_strain"][k], rows["volumetric_strain"][k], iso_steps + load_steps, O.dt))
