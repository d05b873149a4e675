"""Triaxial (3D) / biaxial (2D) friction angles against grain friction, and the run times.

    NUMBA_NUM_THREADS=1 NUMBA_THREADING_LAYER=omp python benchmarks/dem_triaxial_table.py [--n 500] [--dim 3]
        [--cell periodic walls] [--mu 0 0.1 0.3 0.5 1.0] [--seeds 1 2] [--axial-strain 0.1]

Each case is ``triaxial_job(TriaxialConfig(...))`` (jammed frictionless sample of equal spheres, or the 2D
bidisperse disks; s3 = 1e5 Pa, E = 1e8 Pa, inertial number 1e-3); prints a Markdown table.
"""

from __future__ import annotations

import argparse
from poregas.dem.job import TriaxialConfig, triaxial_job


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--cell", nargs="+", default=["periodic", "walls"])
    ap.add_argument("--mu", type=float, nargs="+", default=[0.0, 0.1, 0.3, 0.5, 1.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--axial-strain", type=float, default=0.1)
    args = ap.parse_args()
    print(f"n = {args.n}, dim = {args.dim}, axial strain {args.axial_strain}")
    print("| cell | mu | seed | porosity at start | peak phi (deg) | residual phi (deg) | peak q / s3 | axial strain at peak "
          "| volumetric strain at end | max s3 error | steps | stepping s | particle-steps/s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for cell in args.cell:
        for mu in args.mu:
            for seed in args.seeds:
                res = triaxial_job(TriaxialConfig(n=args.n, dim=args.dim, friction=mu, seed=seed, cell=cell,
                                                  axial_strain=args.axial_strain))
                s = res.summary()
                print(f"| {cell} | {mu:g} | {seed} | {s['porosity_start']:.4f} | {s['peak_friction_angle_deg']:.2f} | "
                      f"{s['residual_friction_angle_deg']:.2f} | {s['peak_deviator_stress'] / s['confining']:.3f} | "
                      f"{s['axial_strain_at_peak']:.4f} | {res.curve['volumetric_strain'][-1]:.4f} | "
                      f"{s['max_confining_error']:.4f} | {s['steps']} | {s['seconds']:.1f} | "
                      f"{s['n_grains'] * s['steps'] / s['seconds']:.3g} |", flush=True)


if __name__ == "__main__":
    main()
