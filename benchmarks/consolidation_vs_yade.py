"""Drained consolidation side by side: poregas (``dem consolidation``, 3D) and YADE's FlowEngine on the same spheres.

    python benchmarks/consolidation_vs_yade.py [--n 100] [--seed 2] [--steps 3000] [--out DIR]

poregas: :func:`poregas.dem.consolidation_job` (periodic lateral cell, walls on z,
its own fluid network and Eq. 6/9 conductances). YADE (``benchmarks/yade_consolidation.py``):
the grains of poregas's consolidated sample, wrapped into the lateral cell, between six
frictionless walls (the lateral ones just enclosing them), consolidated dry to the same
stress, then the same total-stress step with ``FlowEngine`` (its own triangulation and
Poiseuille conductances), the same fluid (K_f, viscosity), the same dt and physical
duration. The two pore networks differ (YADE's conductance law, its lateral walls), so
their c_v differ; the plot puts both settlement curves and pressure decays on one time
axis and, normalised by each run's final settlement and largest mean pressure, side by
side with Terzaghi's curve at each code's measured t_50. Writes ``OUT/poregas.csv``,
``OUT/yade.csv``, ``OUT/summary.json`` (poregas c_v predicted and max |U - U_T|, both codes'
t_50, stepping seconds) and ``OUT/consolidation_vs_yade.png``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from poregas.dem.consolidation import ConsolidationConfig, consolidated_sample, consolidation_job, terzaghi_degree
from poregas.dem.triaxial import sample_packing
from poregas.io.files import write_csv, write_json
from poregas.plots import save_figure
from poregas.plots.figure import new_figure

HERE = Path(__file__).resolve().parent


def _t50(t: np.ndarray, s: np.ndarray) -> float:
    """Time at which the settlement first reaches half its final value (linear interpolation)."""
    half = 0.5 * s[-1]
    k = int(np.argmax(s >= half))
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (half - s[k - 1]) * (t[k] - t[k - 1]) / (s[k] - s[k - 1]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--out", default="consolidation_vs_yade")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = ConsolidationConfig(dim=3, n=args.n, seed=args.seed, steps=args.steps, records=30, grain_steps=10)
    res = consolidation_job(cfg)
    s = res.summary()
    t = res.table
    write_csv(out / "poregas.csv", t)

    (x, r, box), _ = consolidated_sample(cfg, sample_packing(cfg))  # the same sample (deterministic)
    lengths = box.lengths
    xw = x.copy()
    for a in (0, 1):
        xw[:, a] = np.mod(x[:, a] - box.origin[a], lengths[a]) + box.origin[a]
    y = xw[:, [0, 2, 1]]  # poregas's loaded axis z is YADE's "vertical" y
    lo = (y - r[:, None]).min(axis=0)
    hi = (y + r[:, None]).max(axis=0)
    lo[1], hi[1] = box.origin[2], box.origin[2] + lengths[2]
    with open(out / "sample.xyzr", "w") as fh:
        for p, rr in zip(y, r):
            fh.write(f"{float(p[0])!r} {float(p[1])!r} {float(p[2])!r} {float(rr)!r}\n")
    dt = float(s["dt"])
    steps = int(round(float(t["time"][-1]) / dt))
    conf = {"packing": str(out / "sample.xyzr"), "walls": [lo.tolist(), hi.tolist()],
            "out_csv": str(out / "yade.csv"), "out_json": str(out / "yade.json"), "young": cfg.young,
            "stiffness_ratio": 0.25, "friction": cfg.friction, "density": cfg.density, "local_damping": cfg.damping,
            "confining": cfg.confining, "load": cfg.load, "bulk_modulus": cfg.bulk_modulus,
            "viscosity": s["viscosity"], "dt": dt, "rest_steps": 20 * steps, "steps": steps,
            "record_every": max(1, steps // 60)}
    (out / "yade_config.json").write_text(json.dumps(conf, indent=2))
    subprocess.run(["yade", "-n", "-x", "-j1", str(HERE / "yade_consolidation.py"), str(out / "yade_config.json")],
                   check=True, cwd=out)
    yd = np.genfromtxt(out / "yade.csv", delimiter=",", names=True)
    yj = json.loads((out / "yade.json").read_text())

    pt, ps, pp = t["time"], t["settlement"], t["mean_excess_pressure"]
    t50_p, t50_y = _t50(pt, ps), _t50(yd["time"], yd["settlement"])
    fig, (a1, a2) = new_figure(2)
    a1.plot(pt * 1e3, ps * 1e6, "o-", ms=3, label="poregas")
    a1.plot(yd["time"] * 1e3, yd["settlement"] * 1e6, "s-", ms=3, label="YADE FlowEngine")
    a1.set_xlabel("time (ms)")
    a1.set_ylabel("settlement (um)")
    a1b = a1.twinx()
    a1b.plot(pt * 1e3, pp, "--", color="C0", lw=0.8)
    a1b.plot(yd["time"] * 1e3, yd["mean_pressure"], "--", color="C1", lw=0.8)
    a1b.set_ylabel("mean pore pressure (Pa, dashed)")
    a1.legend(fontsize=8)
    tau = np.geomspace(1e-2, 10, 200)
    a2.semilogx(tau, terzaghi_degree(tau * 0.197), "k-", lw=0.8, label="Terzaghi (T_v = 0.197 t / t_50)")
    a2.semilogx(pt / t50_p, ps / ps[-1], "o", ms=3, label="poregas, s / s_end")
    a2.semilogx(yd["time"] / t50_y, yd["settlement"] / yd["settlement"][-1], "s", ms=3, label="YADE, s / s_end")
    a2.semilogx(pt / t50_p, 1 - pp / pp.max(), "+", color="C0", label="poregas, 1 - p / p_max")
    a2.semilogx(yd["time"] / t50_y, 1 - yd["mean_pressure"] / yd["mean_pressure"].max(), "x", color="C1",
                label="YADE, 1 - p / p_max")
    a2.set_xlabel("t / t_50")
    a2.set_ylabel("degree of consolidation")
    a2.legend(fontsize=7)
    fig.suptitle(f"drained consolidation, {s['n_grains']} spheres: t_50 poregas {t50_p * 1e3:.3g} ms, "
                 f"YADE {t50_y * 1e3:.3g} ms", fontsize=9)
    save_figure(fig, out / "consolidation_vs_yade.png")
    summary = {"n_grains": s["n_grains"], "poregas_cv_predicted": s["cv_predicted"],
               "poregas_max_u_error": s["max_u_error"], "poregas_t50": t50_p, "yade_t50": t50_y,
               "poregas_final_settlement": float(ps[-1]), "yade_final_settlement": float(yd["settlement"][-1]),
               "poregas_seconds": s["seconds"], "yade_seconds": yj["seconds"], "steps": steps, "dt": dt,
               "poregas_domains": s["n_domains"], "yade_cells": yj["n_cells"]}
    write_json(out / "summary.json", summary)
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
