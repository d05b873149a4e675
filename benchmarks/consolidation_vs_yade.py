"""Drained consolidation side by side: poregas (``dem consolidation``, 3D) and YADE's FlowEngine, the same test.

    python benchmarks/consolidation_vs_yade.py [--n 100] [--seed 2] [--steps 3000] [--rest-steps 60000] [--out DIR]

``--steps`` sets poregas's viscosity (T_v = 1.5 in that many DEM steps); the consolidation should be
slower than the damped sample's mechanical response to the load step (about 0.1 ms at 500 spheres
with the default damping 0.7), so give 20,000 or more for a comparison with Terzaghi at early times.

The same test in both codes: the grains of poregas's consolidated sample (one
``sample.xyzr`` file both read), the same contact law (linear springs ``kn = E r``,
``ks = 0.25 kn``, Coulomb friction, Cundall local damping), the same fluid (K_f,
viscosity), the same dry consolidation stress, total-stress load step on the top
wall, drainage (top wall at 0 Pa, the other boundaries impermeable), time step and
physical duration. What cannot be the same: poregas's sample is laterally periodic
(its fluid network closes against walls on one axis only), YADE's FlowEngine needs
walls on every side, so YADE's lateral walls just enclose the grains and a dry
re-consolidation to the same stress (``benchmarks/yade_consolidation.py``) closes them
(frictionless, impermeable walls: for 1D vertical drainage a no-flow side is the
mirror image a periodic side is); and each code keeps its own pore network and
conductance law: poregas Eq. 6/9 (``lubrication``: ``pi a^4 / (128 mu L)`` with ``a``
the face's inscribed-circle diameter), YADE Poiseuille through the throat's
hydraulic radius (``A R_h^2 / (2 mu L)``, R_h from the throat's void volume and solid
surface), which is larger. Each code's permeability is measured by a steady flow
between the two walls of the consolidated sample (poregas's
:func:`~poregas.dem.fluid_network.permeability`, YADE ``getBoundaryFlux``), so each
code's Terzaghi prediction (``c_v = k / (mu (1/M + n/K_f))``, M the drained
constrained modulus: poregas's measured on the dry sample, YADE's from its final
settlement) can be set beside its own curve, and YADE is run a second time with its
conductances scaled uniformly (``permeabilityFactor``) to poregas's permeability: that
run tests the coupling (the -dVp term, the fluid forces, the drainage) with the
conductance law taken out. Writes ``OUT/poregas.csv``, ``OUT/yade.csv``,
``OUT/yade_scaled.csv``, ``OUT/summary.json`` (per run: t50, t90, the final settlement,
k, M, c_v, the Terzaghi t50 and t90 of its own k and M; the ratios between the codes)
and ``OUT/consolidation_vs_yade.png`` (settlement and mean excess pressure of the three
runs on one time axis, each code's Terzaghi curve dashed).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from poregas.dem.consolidation import (
    ConsolidationConfig,
    consolidated_sample,
    consolidation_job,
    terzaghi_degree,
)
from poregas.dem.triaxial import sample_packing
from poregas.io.files import write_csv, write_json
from poregas.plots import save_figure
from poregas.plots.figure import new_figure

HERE = Path(__file__).resolve().parent


def _time_at(t: np.ndarray, s: np.ndarray, level: float) -> float:
    """Time at which ``s`` first reaches ``level`` (linear interpolation); NaN if it never does."""
    k = int(np.argmax(s >= level))
    if s[k] < level:
        return math.nan
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - s[k - 1]) * (t[k] - t[k - 1]) / (s[k] - s[k - 1]))


def terzaghi_settlement(t: np.ndarray, height: float, h_dr: float, load: float, k: float, modulus: float,
                        porosity: float, viscosity: float, bulk_modulus: float) -> np.ndarray:
    """Terzaghi's settlement ``s0 + (s_inf - s0) U(c_v t / H_dr^2)`` of a compressible-fluid sample."""
    cv = k / (viscosity * (1.0 / modulus + porosity / bulk_modulus))
    s0 = height * load / (modulus + bulk_modulus / porosity)
    s_inf = height * load / modulus
    return s0 + (s_inf - s0) * terzaghi_degree(cv * np.asarray(t) / h_dr**2)


def _terzaghi_time(fraction: float, height: float, h_dr: float, load: float, k: float, modulus: float,
                   porosity: float, viscosity: float, bulk_modulus: float) -> float:
    """Time at which Terzaghi's settlement reaches ``fraction`` of its final value (NaN if the undrained part
    already exceeds it)."""
    args = (height, h_dr, load, k, modulus, porosity, viscosity, bulk_modulus)
    s_inf = height * load / modulus
    cv = k / (viscosity * (1.0 / modulus + porosity / bulk_modulus))
    t_hi = 10.0 * h_dr**2 / cv
    if terzaghi_settlement(np.array([0.0]), *args)[0] >= fraction * s_inf:
        return math.nan
    return brentq(lambda t: terzaghi_settlement(np.array([t]), *args)[0] - fraction * s_inf, 0.0, t_hi, xtol=1e-14)


def _measures(t: np.ndarray, s: np.ndarray, p: np.ndarray, *, height: float, h_dr: float, load: float, k: float,
              modulus: float, porosity: float, viscosity: float, bulk_modulus: float) -> dict:
    """t50, t90 and the final settlement of a curve beside its Terzaghi times from ``k`` and ``modulus``."""
    args = (height, h_dr, load, k, modulus, porosity, viscosity, bulk_modulus)
    s_inf = height * load / modulus
    return {"t50": _time_at(t, s, 0.5 * s_inf), "t90": _time_at(t, s, 0.9 * s_inf),
            "final_settlement": float(s[-1]), "settlement_terzaghi_final": s_inf,
            "t50_terzaghi": _terzaghi_time(0.5, *args), "t90_terzaghi": _terzaghi_time(0.9, *args),
            "permeability": k, "constrained_modulus": modulus, "porosity": porosity, "height": height,
            "drainage_length": h_dr, "cv": k / (viscosity * (1.0 / modulus + porosity / bulk_modulus)),
            "peak_mean_pressure": float(np.max(p)),
            "pressure_half_time": _time_at(t, -np.asarray(p), -0.5 * float(np.max(p))) if np.argmax(p) == 0 else
            _time_at(t[np.argmax(p):], -np.asarray(p)[np.argmax(p):], -0.5 * float(np.max(p)))}


def _run_yade(out: Path, name: str, conf: dict) -> tuple[np.ndarray, dict]:
    conf = dict(conf, out_csv=str(out / f"{name}.csv"), out_json=str(out / f"{name}.json"))
    (out / f"{name}_config.json").write_text(json.dumps(conf, indent=2))
    subprocess.run(["yade", "-n", "-x", "-j1", str(HERE / "yade_consolidation.py"), str(out / f"{name}_config.json")],
                   check=True, cwd=out)
    return np.genfromtxt(out / f"{name}.csv", delimiter=",", names=True), json.loads((out / f"{name}.json").read_text())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--out", default="consolidation_vs_yade")
    ap.add_argument("--rest-steps", type=int, default=60_000, help="YADE's dry re-consolidation steps")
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
        fh.writelines(f"{float(p[0])!r} {float(p[1])!r} {float(p[2])!r} {float(rr)!r}\n" for p, rr in zip(y, r))
    dt = float(s["dt"])
    steps = round(float(t["time"][-1]) / dt)
    conf = {"packing": str(out / "sample.xyzr"), "walls": [lo.tolist(), hi.tolist()], "young": cfg.young,
            "stiffness_ratio": 0.25, "friction": cfg.friction, "density": cfg.density, "local_damping": cfg.damping,
            "confining": cfg.confining, "load": cfg.load, "bulk_modulus": cfg.bulk_modulus,
            "viscosity": s["viscosity"], "dt": dt, "rest_steps": args.rest_steps, "steps": steps,
            "preload": cfg.preload, "cycle_steps": args.rest_steps // 2,
            "record_every": max(1, steps // 60)}
    yd, yj = _run_yade(out, "yade", conf)
    factor = float(s["permeability_before"]) / float(yj["permeability"])
    ys, ysj = _run_yade(out, "yade_scaled", dict(conf, permeability_factor=factor))

    common = {"load": cfg.load, "viscosity": s["viscosity"], "bulk_modulus": cfg.bulk_modulus}
    solid = float(np.sum(4.0 / 3.0 * np.pi * r**3))
    m = {"poregas": _measures(t["time"], t["settlement"], t["mean_excess_pressure"], height=s["height"],
                              h_dr=s["drainage_length"], k=s["permeability"], modulus=s["constrained_modulus"],
                              porosity=s["porosity"], **common)}
    for name, d, j in (("yade", yd, yj), ("yade_scaled", ys, ysj)):
        height = float(j["height"])
        k = float(j["permeability"])  # measured with the run's own permeabilityFactor
        modulus = cfg.load * height / float(d["settlement"][-1])
        m[name] = _measures(d["time"], d["settlement"], d["mean_pressure"], height=height, h_dr=height, k=k,
                            modulus=modulus, porosity=1.0 - solid / (height * float(j["area"])), **common)
        m[name].update({"seconds": j["seconds"], "cells": j["n_cells"], "permeability_factor": j["permeability_factor"]})
    m["poregas"].update({"seconds": s["seconds"], "domains": s["n_domains"], "max_u_error": s["max_u_error"],
                         "permeability_before": s["permeability_before"], "cv_predicted": s["cv_predicted"]})

    fig, (a1, a2) = new_figure(2)
    styles = {"poregas": ("C0", "o", "poregas"), "yade": ("C1", "s", "YADE FlowEngine (own conductances)"),
              "yade_scaled": ("C2", "^", f"YADE, conductances x {factor:.3g} (poregas's k)")}
    curves = {"poregas": (t["time"], t["settlement"], t["mean_excess_pressure"]),
              "yade": (yd["time"], yd["settlement"], yd["mean_pressure"]),
              "yade_scaled": (ys["time"], ys["settlement"], ys["mean_pressure"])}
    for name, (tt, ss, pp) in curves.items():
        col, mk, label = styles[name]
        q = m[name]
        a1.semilogx(tt * 1e3, ss * 1e6, mk, ms=3, color=col, label=label)
        tz = np.geomspace(max(tt[tt > 0].min(), 1e-9), tt.max(), 200)
        a1.semilogx(tz * 1e3, 1e6 * terzaghi_settlement(tz, q["height"], q["drainage_length"], cfg.load,
                                                      q["permeability"], q["constrained_modulus"], q["porosity"],
                                                      s["viscosity"], cfg.bulk_modulus), "--", color=col, lw=0.8)
        a2.semilogx(tt * 1e3, pp / cfg.load, mk + "-", ms=3, lw=0.6, color=col, label=label)
    a1.set_xlabel("time since the load step (ms)")
    a1.set_ylabel("settlement (um); dashed: Terzaghi, own k and M")
    a1.legend(fontsize=7)
    a2.set_xlabel("time since the load step (ms)")
    a2.set_ylabel("mean excess pore pressure / load")
    a2.legend(fontsize=7)
    fig.suptitle(f"drained consolidation, {s['n_grains']} spheres, the same sample: t50 poregas "
                 f"{m['poregas']['t50'] * 1e3:.3g} ms, YADE {m['yade']['t50'] * 1e3:.3g} ms, YADE scaled "
                 f"{m['yade_scaled']['t50'] * 1e3:.3g} ms", fontsize=9)
    save_figure(fig, out / "consolidation_vs_yade.png")
    summary = {"n_grains": s["n_grains"], "steps": steps, "dt": dt, "load": cfg.load, "confining": cfg.confining,
               "viscosity": s["viscosity"], "bulk_modulus": cfg.bulk_modulus, "permeability_factor": factor,
               "runs": m,
               "ratios": {f"{q}_{a}_over_poregas": m[a][q] / m["poregas"][q]
                          for a in ("yade", "yade_scaled")
                          for q in ("t50", "t90", "final_settlement", "permeability", "constrained_modulus", "cv",
                                    "pressure_half_time")}}
    write_json(out / "summary.json", summary)
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
