"""Drainage of model sediments of different sorting (the paper's Fig. 7, 8 and 9, small sizes).

Packs a monodisperse and two lognormal sediments, drains their infinite-acting
networks, and plots the C-Sw curves, the throat-size distributions with the
threshold throat marked, and the fraction of gas/water area on connected water.

    python examples/drainage_sorting.py [--n 1500] [--out drainage-sorting] [--quick]

``--quick`` packs 600 grains instead (the fewest for which the largest grains
of the wide lognormal fit the periodic cell; a few seconds once the kernels are
compiled); an explicit ``--n`` still wins.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing
from poregas.plots.drainage import plot_drainage_curve, plot_interfaces, plot_throat_cdf

SEDIMENTS = {"mono": {"distribution": "mono"}, "S0=1.2": {"distribution": "lognormal", "sorting": 1.2},
             "S0=1.4": {"distribution": "lognormal", "sorting": 1.4}}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=None, help="grains per pack (default 1500, 600 with --quick)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="600 grains per pack: a smoke run")
    ap.add_argument("--out", default="drainage-sorting")
    args = ap.parse_args(argv)
    n = args.n if args.n is not None else (600 if args.quick else 1500)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, nets = {}, {}
    for name, kw in SEDIMENTS.items():
        pack = generate_packing(n=n, mean_radius=1.0, seed=args.seed, **kw)
        net = extract_network(pack)
        res = drain(net, sources=5, seed=args.seed)
        label = f"{name} (S0={pack.trask_sorting:.2f})"
        results[label], nets[label] = res, net
        print(f"{label:22s} threshold C = {res.threshold_curvature:5.2f}  wrap C = {res.wrap_curvature:5.2f}  "
              f"throats open / invaded at threshold {res.throats_open_at_threshold:.2f} / "
              f"{res.throats_invaded_at_threshold:.2f}  Sw_irr = {res.sw_irreducible:.3f}")
    plot_drainage_curve(results, out / "fig7_drainage_curves.png")
    plot_throat_cdf(nets, {k: r.threshold_curvature for k, r in results.items()}, out / "fig8_throat_cdf.png")
    plot_interfaces(results, out / "fig9_interfaces.png")
    return results


if __name__ == "__main__":
    main()
