"""Wall samples: porosity at the start of loading and friction angles against the consolidation and platen friction.

A wall sample is a jammed periodic pack cut out and put in six rigid walls
(``poregas.dem.triaxial.wall_sample``): its layers at the walls are loose. For
each seed and size this runs ``triaxial_job`` (mu = 0.5, s3 = 1e5 Pa, E = 1e8 Pa,
inertial number 1e-3) with

* ``consolidation_friction`` 0 (the job's default for walls: frictionless
  consolidation, then the test with mu) or 0.5 (friction throughout, the old way);
* ``wall_friction`` 0 (frictionless platens and lateral walls) or 0.5,

and prints a Markdown table (porosity at the start of loading, peak and residual
angles, axial and volumetric strain at the peak, the largest departure of s3).

    NUMBA_NUM_THREADS=1 NUMBA_THREADING_LAYER=omp python benchmarks/dem_wall_samples.py [--n 100 500] [--seeds 1 2 3]
"""

from __future__ import annotations

import argparse

import numpy as np

from poregas.dem.job import TriaxialConfig, triaxial_job


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[100, 500])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--consolidation-friction", type=float, nargs="+", default=[0.0, 0.5])
    ap.add_argument("--wall-friction", type=float, nargs="+", default=[0.0, 0.5])
    ap.add_argument("--axial-strain", type=float, default=0.1)
    args = ap.parse_args()
    print(f"mu = {args.friction}, axial strain {args.axial_strain}")
    print("| n | consolidation mu | wall mu | seed | porosity at start | peak phi (deg) | residual phi (deg) | "
          "axial strain at peak | volumetric strain at peak | max s3 error |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in args.n:
        for mu_c in args.consolidation_friction:
            for mu_w in args.wall_friction:
                rows = []
                for seed in args.seeds:
                    res = triaxial_job(TriaxialConfig(n=n, friction=args.friction, consolidation_friction=mu_c,
                                                      wall_friction=mu_w, seed=seed, cell="walls",
                                                      axial_strain=args.axial_strain))
                    s = res.summary()
                    vals = (s["porosity_start"], s["peak_friction_angle_deg"], s["residual_friction_angle_deg"],
                            s["axial_strain_at_peak"], s["volumetric_strain_at_peak"], s["max_confining_error"])
                    rows.append(vals)
                    print(f"| {n} | {mu_c:g} | {mu_w:g} | {seed} | {vals[0]:.4f} | {vals[1]:.2f} | {vals[2]:.2f} | "
                          f"{vals[3]:.4f} | {vals[4]:.4f} | {vals[5]:.4f} |", flush=True)
                a = np.array(rows)
                m, sd = a.mean(axis=0), a.std(axis=0)
                print(f"| {n} | {mu_c:g} | {mu_w:g} | mean ± sd | {m[0]:.4f} ± {sd[0]:.4f} | {m[1]:.2f} ± {sd[1]:.2f} | "
                      f"{m[2]:.2f} ± {sd[2]:.2f} | {m[3]:.4f} | {m[4]:.4f} | {m[5]:.4f} |", flush=True)


if __name__ == "__main__":
    main()
