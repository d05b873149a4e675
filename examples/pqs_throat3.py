"""Entry curvature of three touching equal spheres by PQS, its convergence with dx, vs MS-P and Eq. 1.

Mayer-Stowe-Princen (a prism of three touching cylinders) gives C = 11.32, Eq. 1
11.33 and the inscribed circle alone 12.93. PQS runs in the real sphere geometry
(``throat3``: the triangular prism over the throat, pores either side) at
several resolutions; each value is the first curvature of a fine ladder at
which the non-wetting phase passes the throat, with the last one that did not
beside it.

    python examples/pqs_throat3.py [--cells 4 5 6] [--gap G] [--out DIR] [--quick]

``--cells`` are grid cells per inscribed radius (dx = r_inscribed / cells;
default 4 and 6). ``--quick`` runs the coarsest resolution that lets the phase
through, 4 cells, with a fine ladder of 2 % of the inscribed-circle curvature
instead of 1 % (about 8 s of CPU); an explicit ``--cells`` still wins (at 2 or 3
cells the level set closes the throat and no entry is found).
Writes ``throat3_convergence.csv`` and ``throat3_convergence.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from poregas.io.files import write_csv
from poregas.levelset.throats import throat3_entry_curvature
from poregas.plots import new_figure, save_figure

MSP = 11.32


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=float, nargs="+", default=None,
                    help="cells per inscribed radius (default 4 6; 4 with --quick)")
    ap.add_argument("--gap", type=float, default=0.0)
    ap.add_argument("--out", default="pqs_throat3_out")
    ap.add_argument("--quick", action="store_true", help="4 cells per inscribed radius, fine steps of 2 %%")
    args = ap.parse_args(argv)
    out = Path(args.out)
    cells_list = args.cells if args.cells is not None else ([4.0] if args.quick else [4.0, 6.0])
    fine = 0.02 if args.quick else 0.01
    rows = []
    for cells in cells_list:
        r_in = (2.0 + args.gap) / np.sqrt(3.0) - 1.0
        res = throat3_entry_curvature(args.gap, dx=r_in / cells, coarse=0.04, fine=fine, start=0.8,
                                      sw_tol=1e-4, max_iter=20000)
        rows.append(res | {"cells": cells})
        print(f"r_in/dx = {cells:g}: C in ({res['c_below']:.3f}, {res['c_pqs']:.3f}]  (Eq. 1 {res['c_eq1']:.2f}, "
              f"inscribed {res['c_inscribed']:.2f}{', MS-P 11.32' if args.gap == 0 else ''}) "
              f"grid {res['shape']}, {res['steps']} steps, {res['seconds']:.0f} s", flush=True)
    cols = {k: np.array([r[k] for r in rows], float) for k in ("cells", "dx", "c_below", "c_pqs", "c_eq1", "c_inscribed",
                                                               "steps", "seconds")}
    write_csv(out / "throat3_convergence.csv", cols)
    fig, ax = new_figure(1, size=(4.8, 3.8))
    ax.errorbar(cols["dx"], 0.5 * (cols["c_pqs"] + cols["c_below"]), yerr=0.5 * (cols["c_pqs"] - cols["c_below"]),
                fmt="o", label="PQS (bracket)")
    ax.axhline(cols["c_eq1"][0], color="k", ls="--", lw=0.8, label="Eq. 1")
    ax.axhline(cols["c_inscribed"][0], color="0.5", ls=":", lw=0.8, label="inscribed circle 2R/r")
    if args.gap == 0:
        ax.axhline(MSP, color="tab:red", lw=0.8, label="MS-P 11.32")
    ax.set_xlabel("dx / R")
    ax.set_ylabel("entry curvature C = κR")
    ax.set_xlim(0, None)
    ax.legend(fontsize=7)
    save_figure(fig, out / "throat3_convergence.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
