"""Contact law side by side: free spheres colliding with friction and spin, poregas ``DEMSimulation`` vs YADE.

The triaxial comparison (``dem_vs_yade.py``) tests the whole model through a
noisy macroscopic curve; this one tests the contact law itself, deterministically.
A few spheres of different radii collide obliquely, with spin, at a speed where
friction slides part of the time; no damping, no gravity, no walls in reach. Both
codes integrate the same time step (poregas's ``0.2 sqrt(m/k)``) for the same
number of steps, after the last contact has ended, so the final linear and angular
velocities are constants of the motion in both (YADE's leap-frog velocities are
half-step values, equal to the full-step ones once no force acts). Printed: each
velocity component of each code and the largest difference relative to the
largest speed (``max |v_p - v_y| / max |v|``, and the same for ``r w``).

What may differ at O(overlap / r) (about 1e-3 here): YADE's
``Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=True)`` takes the sphere radii as
the lever arms of the contact-point velocity, poregas ``r - overlap / 2``; and where
each code puts the first contact step (YADE's collider sees a contact one step
after the overlap starts when the bounds were not yet overlapping). Run::

    NUMBA_THREADING_LAYER=omp NUMBA_NUM_THREADS=1 python benchmarks/dem_vs_yade_contact.py
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from yade_dem import yade_collision, yade_version  # noqa: E402

def _beside(center, distance, direction):
    """The point at ``distance`` from ``center`` along ``direction``."""
    d = np.asarray(direction, float)
    return np.asarray(center, float) + distance * d / np.linalg.norm(d)


#: Cases: rows ``x y z r vx vy vz wx wy wz`` (SI: metres, m/s, rad/s); every pair starts 1 % of
#: the radius sum apart and meets within the first quarter of the run.
CASES = {
    "oblique pair with spin": np.array([
        [0.0, 0.0, 0.0, 1.0e-3, 0.05, 0.01, -0.005, 0.0, 0.0, 80.0],
        [*_beside((0, 0, 0), 1.01 * 1.8e-3, (0.96, 0.25, 0.1)), 0.8e-3, -0.03, 0.0, 0.0, 30.0, -10.0, 0.0],
    ]),
    "head-on pair, spinning (friction slides)": np.array([
        [0.0, 0.0, 0.0, 1.0e-3, 0.04, 0.0, 0.0, 0.0, 200.0, 50.0],
        [2.01e-3, 0.0, 0.0, 1.0e-3, -0.04, 0.0, 0.0, 0.0, -200.0, 0.0],
    ]),
    "three spheres": np.array([
        [0.0, 0.0, 0.0, 1.0e-3, 0.06, 0.0, 0.0, 0.0, 0.0, 0.0],
        [*_beside((0, 0, 0), 1.01 * 1.9e-3, (0.95, 0.3, 0.0)), 0.9e-3, 0.0, 0.0, 0.0, 0.0, 0.0, 40.0],
        [*_beside((0, 0, 0), 1.01 * 1.7e-3, (0.6, -0.8, 0.15)), 0.7e-3, 0.0, 0.02, 0.0, -20.0, 0.0, 0.0],
    ]),
}


def poregas_collision(rows: np.ndarray, material, n_steps: int, dt: float | None = None):
    """poregas on the same spheres in a box whose walls are far out of reach: final x, v, w and dt."""
    from poregas.dem import DEMSimulation
    from poregas.packing import Box

    x, r, v, w = rows[:, :3], rows[:, 3], rows[:, 4:7], rows[:, 7:10]
    box = Box(np.full(3, 0.05), periodic=False, origin=np.full(3, -0.025))
    sim = DEMSimulation((x, r, box), material, dt=dt, velocities=v, angular_velocities=w,
                        steps_per_record=max(1, n_steps))
    sim.advance(n_steps)
    return np.array(sim.state.x), np.array(sim.state.v), np.array(sim.state.w), sim.dt


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--young", type=float, default=1e8)
    ap.add_argument("--stiffness-ratio", type=float, default=0.25)
    ap.add_argument("--density", type=float, default=2650.0)
    ap.add_argument("--time", type=float, default=4e-4, help="simulated seconds (all contacts over by then)")
    args = ap.parse_args(argv)

    from poregas.dem import Material

    mat = Material(density=args.density, young=args.young, stiffness_ratio=args.stiffness_ratio,
                   friction=args.friction)
    print(f"YADE {yade_version()} vs poregas; friction {args.friction}, E {args.young:g} Pa, "
          f"ks/kn {args.stiffness_ratio}, no damping")
    worst = 0.0
    for name, rows in CASES.items():
        probe = poregas_collision(rows, mat, 0)
        dt = probe[3]
        n_steps = int(np.ceil(args.time / dt))
        xp, vp, wp, _ = poregas_collision(rows, mat, n_steps, dt)
        y = yade_collision(rows, dt=dt, n_steps=n_steps, young=args.young, stiffness_ratio=args.stiffness_ratio,
                           friction=args.friction, density=args.density)
        r = rows[:, 3:4]
        vscale = max(np.abs(rows[:, 4:7]).max(), np.abs(vp).max())
        wscale = max(np.abs(r * rows[:, 7:10]).max(), np.abs(r * wp).max())
        dv = float(np.abs(vp - y["v"]).max() / vscale)
        dw = float(np.abs(r * (wp - y["w"])).max() / wscale)
        worst = max(worst, dv, dw)
        print(f"\n{name}: {len(rows)} spheres, dt {dt:.4g} s, {n_steps} steps, YADE contact steps "
              f"{y['contact_steps']}, max normal force {y['max_normal_force']:.4g} N")
        for k in range(len(rows)):
            print(f"  sphere {k}  v poregas {np.array2string(vp[k], precision=6)}  YADE {np.array2string(y['v'][k], precision=6)}")
            print(f"            w poregas {np.array2string(wp[k], precision=5)}  YADE {np.array2string(y['w'][k], precision=5)}")
        print(f"  max |dv| / max |v| = {dv:.3g}, max r |dw| / max r |w| = {dw:.3g}")
    print(f"\nlargest relative difference over the cases: {worst:.3g}")


if __name__ == "__main__":
    main()
