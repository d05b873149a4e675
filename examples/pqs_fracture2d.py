"""Fig. 11-12 of the paper: PQS drainage and imbibition of a 2D model fracture.

A row of disk pairs (A,B), (C,D), (E,F) leaves throats of apertures 0.6, 0.45 and
0.3 R between pores; the non-wetting phase enters from the left. Drainage shows
one Haines jump per throat (exact entry C = 2R/g = 3.33, 4.44, 6.67); imbibition
from the right withdraws the non-wetting phase pore by pore (Melrose events).

    python examples/pqs_fracture2d.py [--out DIR] [--dx DX] [--quick]

Writes ``fig11_drainage.png``, ``fig11_imbibition.png``, ``fig12_curve.png`` and
``pqs.csv`` into ``--out`` (default ``pqs_fracture2d_out``). ``--quick`` is a smoke
run: dx = 0.05 (``--dx`` is then ignored) and curvature steps of 0.5 instead of 0.1,
29 steps in a few seconds, still one Haines jump per throat.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from poregas.io.files import write_csv
from poregas.levelset import run_pqs
from poregas.levelset.geometries import fracture2d
from poregas.plots import save_figure
from poregas.plots.levelset import interfaces_2d_figure, pqs_curve_figure


def snapshots_around_events(res, kind: str) -> list[int]:
    """Steps to draw for one cycle: its first state and the states either side of each jump."""
    cyc = np.asarray(res.curve["cycle"]).astype(str)
    ev = np.asarray(res.curve["event"]).astype(str)
    steps = np.asarray(res.curve["step"]).astype(int)
    rows = np.flatnonzero(cyc == kind)
    if rows.size == 0:
        return []
    pick = {int(rows[0])}
    for i in rows:
        if "haines" in ev[i] or "melrose" in ev[i]:
            pick |= {int(i) - 1, int(i)}
    return [int(steps[i]) for i in sorted(pick) if int(steps[i]) in res.snapshots]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="pqs_fracture2d_out")
    ap.add_argument("--dx", type=float, default=0.025, help="grid spacing in units of R (default 0.025)")
    ap.add_argument("--quick", action="store_true", help="coarse grid and curvature steps (a smoke run)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    dx = 0.05 if args.quick else args.dx
    geo = fracture2d(dx=dx)
    ks = geo.params["throat_curvatures"]
    dk = 0.5 if args.quick else 0.1
    t0 = time.perf_counter()
    res = run_pqs(geo.psi, geo.grid, cycle="both", curvature_start=0.8 * min(ks), dkappa=dk,
                  kappa_max=1.3 * max(ks), kappa_min=0.3, snapshot_every=1, progress=not args.quick,
                  **geo.pqs_kwargs())
    seconds = time.perf_counter() - t0
    write_csv(out / "pqs.csv", {k: np.asarray(v) for k, v in res.curve.items() if k != "converged"})
    R = geo.length_scale
    k = np.asarray(res.curve["curvature"], float)
    steps = list(np.asarray(res.curve["step"]).astype(int))
    for kind in ("drainage", "imbibition"):
        pick = snapshots_around_events(res, kind)
        if not pick:
            continue
        labels = [f"C = {k[steps.index(s)] * R:.2f}" for s in pick]
        fig = interfaces_2d_figure(geo.psi, geo.grid, [res.snapshots[s] for s in pick], labels=labels,
                                   title=f"Fig. 11 ({kind}): before / after each {'Haines jump' if kind == 'drainage' else 'pore imbibition'}")
        save_figure(fig, out / f"fig11_{kind}.png")
    save_figure(pqs_curve_figure(res.curve, length_scale=R, title="Fig. 12: 2D model fracture, throats C = "
                                 + ", ".join(f"{c:.2f}" for c in ks)), out / "fig12_curve.png")
    ev = np.asarray(res.curve["event"]).astype(str)
    print(f"{res.n_steps} steps in {seconds:.1f} s on a {geo.grid.shape} grid; "
          f"Haines jumps at C = {[round(float(c), 2) for c in k[np.char.find(ev, 'haines') >= 0] * R]}, "
          f"Melrose at C = {[round(float(c), 2) for c in k[np.char.find(ev, 'melrose') >= 0] * R]} -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
