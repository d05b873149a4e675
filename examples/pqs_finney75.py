"""Fig. 13-14 of the paper: PQS drainage and imbibition in 75 spheres of the Finney pack.

The 75 spheres nearest the centre of Finney's (1970) measured pack (R = 1) on a
100^3 grid at dx = 0.08, every face open to flow (Fig. 14's boundary condition).
Drainage starts from the x- face and runs past percolation towards pendular
rings; imbibition follows. Renders the pore-grain surface (Fig. 13a), the
non-wetting surface at percolation (13b), the wetting surface at the end of
drainage (13c), the C-Sw curves (Fig. 14), and writes VTK files for ParaView.

    python examples/pqs_finney75.py [--out DIR] [--quick] [--kappa-max C]

The full run has 136 steps (drainage C 1.5 -> 8, imbibition back to C 1):
percolation at C = 2.9 (180 s wall, 314 s CPU on 2 idle cores to there), Sw 0.12 at the end
of drainage and 0.83 back at C = 1 (an earlier session's whole run, about 45
minutes quiet); on the current code 55 steps, to C = 6.9, took 1,749 s CPU and
50 minutes wall on 2 cores at a load of 9 -> 4 (benchmarks/README.md). ``--quick`` is a smoke run of the pipeline:
dx = 0.32 (25^3, three cells per radius), curvature steps of 0.5 up to C = 4.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from poregas.io.files import write_csv, write_json
from poregas.io.vtk import write_vti
from poregas.levelset import run_pqs
from poregas.levelset.geometries import finney75
from poregas.plots import save_figure
from poregas.plots.levelset import interface_render_figure, pqs_curve_figure


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="pqs_finney75_out")
    ap.add_argument("--quick", action="store_true", help="25^3 grid, coarse steps (a smoke run)")
    ap.add_argument("--kappa-max", type=float, default=8.0, help="end of drainage, C = kappa R (default 8)")
    ap.add_argument("--dkappa", type=float, default=0.1, help="curvature step (default 0.1)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    geo = finney75(dx=0.32, cells=25) if args.quick else finney75()
    dk = 0.5 if args.quick else args.dkappa
    k_max = min(args.kappa_max, 4.0) if args.quick else args.kappa_max
    t0 = time.perf_counter()
    res = run_pqs(geo.psi, geo.grid, cycle="both", curvature_start=1.5, dkappa=dk, kappa_max=k_max,
                  kappa_min=1.0, snapshot_every=1, progress=True, **geo.pqs_kwargs())
    seconds = time.perf_counter() - t0
    write_csv(out / "pqs.csv", {k: np.asarray(v) for k, v in res.curve.items() if k != "converged"})
    steps = list(np.asarray(res.curve["step"]).astype(int))
    ev = np.asarray(res.curve["event"]).astype(str)
    cyc = np.asarray(res.curve["cycle"]).astype(str)
    bt = [i for i in range(len(steps)) if "breakthrough" in ev[i]]
    end_drain = max(i for i in range(len(steps)) if cyc[i] == "drainage")
    origin = [o + 0.5 * geo.grid.dx for o in geo.grid.origin]
    write_vti(out / "psi.vti", {"psi": geo.psi.astype(np.float32)}, spacing=geo.grid.dx, origin=origin)
    # Fig. 13a: the pore-grain surface is the wetting surface of a fully wetting state
    save_figure(interface_render_figure(geo.psi, np.ones_like(geo.psi), geo.grid, phase="w",
                                        title="Fig. 13a: pore-grain surface of 75 Finney spheres"), out / "fig13a.png")
    if bt:
        phi_b = res.snapshots[steps[bt[0]]]
        write_vti(out / "phi_percolation.vti", {"phi": phi_b}, spacing=geo.grid.dx, origin=origin)
        save_figure(interface_render_figure(geo.psi, phi_b, geo.grid, phase="nw",
                                            title=f"Fig. 13b: non-wetting surface at percolation, C = {res.entry_curvature:.2f}"),
                    out / "fig13b.png")
    phi_e = res.snapshots[steps[end_drain]]
    write_vti(out / "phi_end_drainage.vti", {"phi": phi_e}, spacing=geo.grid.dx, origin=origin)
    save_figure(interface_render_figure(geo.psi, phi_e, geo.grid, phase="w",
                                        title=f"Fig. 13c: wetting surface at C = {res.curve['curvature'][end_drain]:.2f}"),
                out / "fig13c.png")
    save_figure(pqs_curve_figure(res.curve, length_scale=geo.length_scale, entry_curvature=res.entry_curvature,
                                 title="Fig. 14: 75 Finney spheres, all faces open"), out / "fig14_curve.png")
    summary = {"entry_curvature": res.entry_curvature, "dx": geo.grid.dx, "grid": list(geo.grid.shape),
               "n_steps": res.n_steps, "seconds": seconds, "seconds_per_step": seconds / max(res.n_steps, 1),
               "sw_end_drainage": float(res.curve["sw"][end_drain]), "sw_final": float(res.curve["sw"][-1])}
    write_json(out / "summary.json", summary)
    print(f"{res.n_steps} steps in {seconds:.0f} s ({summary['seconds_per_step']:.1f} s/step), percolation at "
          f"C = {res.entry_curvature:.2f}, Sw at end of drainage {summary['sw_end_drainage']:.3f} -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
