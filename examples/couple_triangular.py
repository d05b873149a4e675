"""Fig. 22-23 of the paper: drainage of a triangular disk pack with one offset disk, grains stationary and coupled.

Unit disks on a triangular lattice with surface gap 0.18 R (every lattice throat is
entered at the exact 2-D curvature C = 2R/g = 11.1); the disk in the first column of
the middle row is offset by 0.1 R towards the row above, which widens its two throats
to the row below to g = 0.267 R (C = 2R/g = 7.49) and narrows the two above to 0.094 R. The
stationary pack drains in one jump near C = 11-12; with grain displacement (C_move
per step, s = 4 r (1 - r) C_move f) the curve is smoother and the irreducible
saturation larger.

    python examples/couple_triangular.py [--out DIR] [--c-move C] [--dkappa DK] [--quick]

Writes ``stationary/`` and ``coupled/`` (the files of ``poregas couple``: couple.csv,
grains.csv, summary.json; the coupled run's plots and couple.gif), ``fig22_snapshots.png`` (the coupled run at the
steps nearest C = 2.36, 6.36, 8.56 and at its breakthrough), ``fig23_curves.png`` and
``comparison.json`` into ``--out`` (default ``couple_triangular_out``). ``--quick``: a
4 x 5 pack at dx = 0.06, C = 2 to 24 in steps of 1.5 (seconds;
the 3-cell gaps enter late, by up to the level set's one-cell narrowing).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from poregas.cli.couple import write
from poregas.coupled import couple_job
from poregas.io.files import write_json
from poregas.plots import save_figure
from poregas.plots.coupled import couple_curves_figure, grains_snapshot_figure

PAPER_STEPS = (2.36, 6.36, 8.56)


def nearest_steps(curve, values) -> list[int]:
    """The steps whose curvature is nearest each value (once each, in order)."""
    k = np.asarray(curve["curvature"], float)
    return sorted({int(np.argmin(np.abs(k - v))) for v in values})


def compare(out: Path, options: dict, c_move: float, paper_steps, title: str, prefix: str) -> dict:
    """Run stationary and coupled, write both, the curves and the snapshots; return the two summaries."""
    runs, summaries = {}, {}
    for name, extra in (("stationary", {"stationary": True}), ("coupled", {"c_move": c_move})):
        job = couple_job({**options, **extra})
        summaries[name] = write(job, out / name, plots=name == "coupled", write_vtk=False)
        runs["stationary" if name == "stationary" else f"coupled, C_move = {c_move:g} R"] = job.result
        if name == "coupled":
            res, grid = job.result, job.geometry.grid
    save_figure(couple_curves_figure(runs, title=title), out / f"{prefix[1]}_curves.png")
    bt = np.flatnonzero(np.char.find(np.asarray(res.pqs.curve["event"]).astype(str), "breakthrough") >= 0)
    steps = nearest_steps(res.pqs.curve, paper_steps) + ([int(bt[0])] if bt.size else [])
    save_figure(grains_snapshot_figure(res, grid, sorted(set(steps))), out / f"{prefix[0]}_snapshots.png")
    keys = ("entry_c", "sw_irreducible", "grains_moved", "mean_displacement", "max_displacement",
            "gap_initial_front", "gap_final_front", "narrowed_front", "widened_front", "pairs_edge",
            "gap_initial_edge", "gap_final_edge", "narrowed_edge", "widened_edge", "seconds")
    table = {name: {k: s[k] for k in keys} for name, s in summaries.items()}
    write_json(out / "comparison.json", table)
    return table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="couple_triangular_out")
    ap.add_argument("--c-move", type=float, default=0.2, help="C of the move per step, in units of R (default 0.2)")
    ap.add_argument("--dkappa", type=float, default=0.25, help="curvature step (default 0.25)")
    ap.add_argument("--quick", action="store_true", help="a small pack, coarse grid and steps (a smoke run)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.quick:
        options = {"geometry": "triangular-offset", "nx": 4, "ny": 5, "dx": 0.06, "curvature_start": 2.0,
                   "dkappa": 1.5, "kappa_max": 24.0}
    else:
        options = {"geometry": "triangular-offset", "curvature_start": 2.0, "dkappa": args.dkappa, "kappa_max": 14.0}
    table = compare(out, options, args.c_move, PAPER_STEPS, "Fig. 23: triangular pack, one disk offset",
                    ("fig22", "fig23"))
    print(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
