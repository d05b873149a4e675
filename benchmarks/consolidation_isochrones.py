"""Drained consolidation: where and why U departs from Terzaghi's, over sample sizes and seeds.

For each sample (``--dim``, every ``--n``, every ``--seeds``) this runs ``poregas dem consolidation``'s job with
width-averaged pressure isochrones (``profile_bins``) and reports

* the largest ``|U - U_T|`` over the issue's window ``0.005 < T_v < 1.5`` and over ``T_v > 0.05``, the most
  positive and most negative ``U - U_T`` and where they fall;
* the load's wave period in ``T_v`` (the first transit is inertial: ``U`` lags Terzaghi until it has passed);
* Skempton's ``B = 1 - s_0 / s_inf`` of the job's compressible-fluid Terzaghi (the initial excess pressure over
  the load) beside the largest width-averaged excess pressure measured in the deepest slab;
* ``decay_ratio``: the late (``0.3 < T_v < 1.2``) decay rate of the mean excess pressure over Terzaghi's
  first-mode rate (1: the late consolidation runs at the predicted ``c_v``);
* ``drained_face_offset``: the depth ``delta`` (drainage lengths) below the drained layer of the effective drained
  face, the least-squares fit over the isochrones of ``0.05 <= T_v <= 0.5`` of Terzaghi's isochrones of a layer
  ``1 - delta`` deep drained at ``delta`` (zero above it), ``B`` fixed (a diagnostic, not the prediction);
* the isochrones at ``T_v = 0.01, 0.05, 0.1, 0.2, 0.5`` beside Terzaghi's series (``B`` times
  :func:`~poregas.dem.consolidation.terzaghi_excess_pressure`), written to
  ``OUT/isochrones_<dim>d_<n>_a<aspect>_<seed>.png`` (every record's in ``.npz``, the run's table in
  ``OUT/consolidation_<dim>d_<n>_a<aspect>_<seed>.csv``).

With ``--gauge G`` the interior gauge's figures too (:mod:`poregas.dem.consolidation_gauge`): its largest
``|U_g - U_g,T|`` over the window and over ``T_v > 0.05`` (the gauge's ``T_v``), ``M_g / M``, ``k_g / k``.

``summary.json`` holds every figure. Example (the slow-test settings of 2-D 64 disks)::

    NUMBA_NUM_THREADS=1 python benchmarks/consolidation_isochrones.py --dim 2 --n 64 --seeds 51 52 53 54 \\
        --steps 12000 --out /tmp/iso
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from poregas.dem.consolidation import ConsolidationConfig, consolidation_job, terzaghi_excess_pressure
from poregas.io.files import write_csv

TIMES = (0.01, 0.05, 0.1, 0.2, 0.5)


def drained_face_offset(iso: dict, b: float) -> float:
    """Least-squares depth of the effective drained face below the drained layer, in drainage lengths (see the
    module docstring). O(records bins) an evaluation."""
    from scipy.optimize import minimize_scalar

    sel = np.flatnonzero((iso["time_factor"] >= 0.05) & (iso["time_factor"] <= 0.5))

    def misfit(d: float) -> float:
        total = 0.0
        for i in sel:
            z = iso["depth"][i]
            ok = np.isfinite(z) & np.isfinite(iso["excess_pressure"][i])
            u = np.where(
                z[ok] > d,
                b
                * terzaghi_excess_pressure(
                    np.clip((z[ok] - d) / (1 - d), 0, 1), float(iso["time_factor"][i]) / (1 - d) ** 2
                ),
                0.0,
            )
            total += float(np.sum((u - iso["excess_pressure"][i][ok]) ** 2))
        return total

    return float(minimize_scalar(misfit, bounds=(-0.3, 0.5), method="bounded").x)


def decay_ratio(table: dict, low: float = 0.3, high: float = 1.2) -> float:
    """Measured decay rate of the mean excess pressure over ``low < T_v < high`` (least-squares slope of its log
    against ``T_v``) over Terzaghi's first-mode rate ``pi^2 / 4``: 1 when the late consolidation runs at the
    predicted ``c_v`` whatever happened early. O(records)."""
    tv, p = table["time_factor"], table["mean_excess_pressure"]
    sel = (tv > low) & (tv < high) & (p > 0)
    return float(-np.polyfit(tv[sel], np.log(p[sel]), 1)[0] / (np.pi**2 / 4))


def sample_report(res) -> dict:
    """The departure figures of one consolidation result (see the module docstring). O(records bins)."""
    s, t, iso = res.summary(), res.table, res.isochrones
    tv, du = t["time_factor"], t["degree_of_consolidation"] - t["terzaghi"]
    window, late = (tv > 0.005) & (tv < 1.5), (tv > 0.05) & (tv < 1.5)
    i_max, i_min = np.flatnonzero(window)[[np.argmax(du[window]), np.argmin(du[window])]]
    b = 1.0 - s["settlement_undrained"] / s["settlement_final"]
    deep = iso["excess_pressure"][:, -1]
    return {
        "n_grains": s["n_grains"],
        "max_u_error": s["max_u_error"],
        "max_u_error_late": float(np.max(np.abs(du[late]))),
        "most_ahead": float(du[i_max]),
        "most_ahead_tv": float(tv[i_max]),
        "most_behind": float(du[i_min]),
        "most_behind_tv": float(tv[i_min]),
        "wave_period_tv": s["wave_period"] * s["cv_predicted"] / s["drainage_length"] ** 2,
        "skempton_b": b,
        "deepest_peak_excess": float(np.nanmax(deep)),
        "drained_face_offset": drained_face_offset(iso, b),
        "decay_ratio": decay_ratio(t),
        "permeability_before": s["permeability_before"],
        "permeability_after": s["permeability_after"],
        "u_end_error": float(du[-1]),
        "constrained_modulus": s["constrained_modulus"],
        "porosity": s["porosity"],
        "height": s["height"],
        "drainage_length": s["drainage_length"],
        "steps": s["steps"],
        "seconds": s["seconds"],
        **gauge_report(res),
    }


def gauge_report(res) -> dict:
    """The interior gauge's figures (``gauge_*``: the summary's, and the largest ``|U_g - U_g,T|`` over
    ``T_v > 0.05``); empty without a gauge. O(records)."""
    s, t = res.summary(), res.table
    if "gauge_degree" not in t:
        return {}
    tv, du = t["gauge_time_factor"], t["gauge_degree"] - t["gauge_terzaghi"]
    late = (tv > 0.05) & (tv < 1.5)
    keys = (
        "gauge",
        "gauge_grains",
        "gauge_depth",
        "gauge_modulus",
        "gauge_permeability",
        "gauge_porosity",
        "gauge_cv",
        "gauge_max_u_error",
    )
    return {
        **{k: s[k] for k in keys},
        "gauge_max_u_error_late": float(np.max(np.abs(du[late]))),
        "gauge_u_end_error": float(du[-1]),
        "gauge_modulus_over_sample": s["gauge_modulus"] / s["constrained_modulus"],
        "gauge_permeability_over_sample": s["gauge_permeability"] / s["permeability"],
    }


def isochrone_figure(res, path: Path, title: str) -> None:
    """Isochrones at :data:`TIMES` beside Terzaghi's (``B`` times the series), written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, iso = res.summary(), res.isochrones
    b = 1.0 - s["settlement_undrained"] / s["settlement_final"]
    fig, ax = plt.subplots(figsize=(5, 5))
    zz = np.linspace(0, 1, 201)
    for k, target in enumerate(TIMES):
        i = int(np.argmin(np.abs(np.log(iso["time_factor"] / target))))
        colour = f"C{k}"
        ax.plot(b * terzaghi_excess_pressure(zz, float(iso["time_factor"][i])), zz, "-", color=colour)
        ax.plot(
            iso["excess_pressure"][i], iso["depth"][i], "o", color=colour, label=f"T_v = {iso['time_factor'][i]:.3g}"
        )
    ax.invert_yaxis()
    ax.set_xlabel("excess pressure / load")
    ax.set_ylabel("depth below the drained layer / drainage length")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dim", type=int, default=2)
    p.add_argument("--n", type=int, nargs="+", default=[64])
    p.add_argument("--seeds", type=int, nargs="+", default=[51, 52, 53, 54])
    p.add_argument("--steps", type=int, nargs="+", default=[12_000], help="DEM steps to T_v = 1.5, one per --n")
    p.add_argument("--records", type=int, default=40)
    p.add_argument("--bins", type=int, default=10)
    p.add_argument("--bulk-modulus", type=float, default=2e7)
    p.add_argument("--aspect", type=float, default=1.0, help="height over width of the generated pack (1: cube)")
    p.add_argument(
        "--gauge", type=float, default=0.0, help="interior strain gauge (ConsolidationConfig.gauge; 0: none)"
    )
    p.add_argument("--out", default="consolidation_isochrones")
    a = p.parse_args(argv)
    if len(a.steps) not in (1, len(a.n)):
        p.error("--steps: give one value or one per --n")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    import numba

    rows = []
    for n, steps in zip(a.n, a.steps * len(a.n) if len(a.steps) == 1 else a.steps):
        for seed in a.seeds:
            cpu = time.process_time()
            res = consolidation_job(
                ConsolidationConfig(
                    dim=a.dim,
                    n=n,
                    seed=seed,
                    steps=steps,
                    records=a.records,
                    grain_steps=10,
                    bulk_modulus=a.bulk_modulus,
                    profile_bins=a.bins,
                    aspect=a.aspect,
                    gauge=a.gauge,
                )
            )
            row = {
                "dim": a.dim,
                "n": n,
                "seed": seed,
                "aspect": a.aspect,
                **sample_report(res),
                "cpu_seconds": time.process_time() - cpu,
            }
            rows.append(row)
            tag = f"{a.dim}d_{n}_a{a.aspect:g}_{seed}"
            write_csv(out / f"consolidation_{tag}.csv", res.table)
            np.savez(out / f"isochrones_{tag}.npz", **res.isochrones)
            isochrone_figure(
                res,
                out / f"isochrones_{tag}.png",
                f"{a.dim}-D, {n} grains, aspect {a.aspect:g}, seed {seed}, {steps} steps",
            )
            print(
                f"n {n} seed {seed}: max |U-U_T| {row['max_u_error']:.3f} (T_v > 0.05: {row['max_u_error_late']:.3f})"
                f", ahead {row['most_ahead']:+.3f} at T_v {row['most_ahead_tv']:.3g}, behind {row['most_behind']:+.3f}"
                f" at {row['most_behind_tv']:.3g}, wave period T_v {row['wave_period_tv']:.3g}, B {row['skempton_b']:.3f},"
                f" drained face {row['drained_face_offset']:+.3f} H_dr, U(1.5) - U_T {row['u_end_error']:+.3f},"
                f" {row['cpu_seconds']:.0f} CPU s",
                flush=True,
            )
            if a.gauge:
                print(
                    f"  gauge {a.gauge:g}: max |U_g - U_g,T| {row['gauge_max_u_error']:.3f} (T_v > 0.05: "
                    f"{row['gauge_max_u_error_late']:.3f}), M_g / M {row['gauge_modulus_over_sample']:.2f}, "
                    f"k_g / k {row['gauge_permeability_over_sample']:.2f}, depths {row['gauge_depth']}",
                    flush=True,
                )
    meta = {
        "threading_layer": numba.threading_layer(),
        "threads": numba.get_num_threads(),
        "load": os.getloadavg(),
        "bulk_modulus": a.bulk_modulus,
    }
    (out / "summary.json").write_text(json.dumps({"meta": meta, "runs": rows}, indent=1))
    print(json.dumps(meta))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
