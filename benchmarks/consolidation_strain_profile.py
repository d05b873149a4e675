"""Drained consolidation: where the dry load step's settlement comes from, slab by slab.

Terzaghi's theory takes the layer as homogeneous: ``M`` the same at every depth. This takes the consolidation
test's sample (``poregas dem consolidation``'s preparation: the walled, overconsolidated dry sample) through the
dry load step that measures ``M`` (:func:`~poregas.dem.consolidation.constrained_modulus`) and reports, for
``--bins`` equal slabs of the height (slab 0 at the impermeable lower wall), the grains' mean downward
displacement as a fraction of the gauge's (the grains touching the upper wall) and the slab's strain over the
sample's mean strain, and the shares of the gauge's settlement taken by the ``--edge`` slabs next to each wall and
by the interior. ``summary.json`` holds every figure. Example (the slow 3-D test's tall samples)::

    NUMBA_NUM_THREADS=1 python benchmarks/consolidation_strain_profile.py --n 300 --aspect 4 --seeds 1 2 3 4 \\
        --out /tmp/profile
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np

from poregas.dem.consolidation import (
    ConsolidationConfig,
    consolidated_sample,
    consolidation_packing,
    constrained_modulus,
)


def strain_profile(config: ConsolidationConfig, bins: int, edge: int) -> dict:
    """The dry load step's displacement and strain by slab, and the edge and interior shares (module docstring).

    The step runs at the dry time step (the coupled run lowers it to the fluid's limit; at rest the state is the
    same). Cost: the test's dry preparation and modulus step (DEM rests).
    """
    grains, dt = consolidated_sample(config, consolidation_packing(config))
    x0, _, box0 = grains
    modulus, _, (x1, _, box1), ids, _ = constrained_modulus(config, grains, dt)
    ax = x0.shape[1] - 1
    z0 = x0[:, ax] - box0.origin[ax]
    down = z0 - (x1[:, ax] - box1.origin[ax])
    height = box0.lengths[ax]
    slab = np.minimum((z0 / height * bins).astype(np.int64), bins - 1)
    gauge, level = float(down[ids].mean()), float(z0[ids].mean())
    disp = np.array([down[slab == b].mean() for b in range(bins)]) / gauge
    centre = np.array([z0[slab == b].mean() for b in range(bins)])
    strain = np.diff(np.concatenate([[0.0], disp])) / np.diff(np.concatenate([[0.0], centre])) * level
    return {
        "constrained_modulus": modulus,
        "gauge_settlement": gauge,
        "gauge_level": level,
        "slab_height": (centre / height).tolist(),
        "displacement_over_gauge": disp.tolist(),
        "strain_over_mean": strain.tolist(),
        "bottom_share": float(disp[edge - 1]),
        "interior_share": float(disp[bins - edge - 1] - disp[edge - 1]),
        "top_share": float(1.0 - disp[bins - edge - 1]),
        "interior_strain_over_mean": float(
            (disp[bins - edge - 1] - disp[edge - 1]) * level / (centre[bins - edge - 1] - centre[edge - 1])
        ),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--n", type=int, default=300)
    p.add_argument("--aspect", type=float, default=4.0)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    p.add_argument("--bins", type=int, default=16)
    p.add_argument("--edge", type=int, default=3, help="slabs counted as each wall's zone")
    p.add_argument("--out", default="consolidation_strain_profile")
    a = p.parse_args(argv)
    if not 1 <= a.edge < a.bins // 2:
        p.error(f"--edge: must be at least 1 and less than half --bins, got {a.edge}")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for seed in a.seeds:
        cfg = ConsolidationConfig(dim=a.dim, n=a.n, aspect=a.aspect, seed=seed)
        row = {"seed": seed, **strain_profile(cfg, a.bins, a.edge)}
        rows.append(row)
        print(
            f"seed {seed}: M {row['constrained_modulus']:.4g} Pa; shares of the gauge's settlement: bottom "
            f"{row['bottom_share']:.3f}, interior {row['interior_share']:.3f}, top {row['top_share']:.3f}; "
            f"interior strain {row['interior_strain_over_mean']:.2f} of the mean",
            flush=True,
        )
    meta = {"dim": a.dim, "n": a.n, "aspect": a.aspect, "bins": a.bins, "edge": a.edge, "load": os.getloadavg()}
    (out / "summary.json").write_text(json.dumps({"meta": meta, "runs": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
