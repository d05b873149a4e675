"""Ring connectivity: residual water with and without partial pendular rings (Behseresht et al.).

    python examples/drainage_rings.py [--n 1500] [--out drainage-rings] [--quick]

``--quick`` packs 300 grains instead (a few seconds once the kernels are
compiled); an explicit ``--n`` still wins.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing
from poregas.plots.drainage import plot_drainage_curve, plot_interfaces


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=None, help="grains per pack (default 1500, 300 with --quick)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="300 grains per pack: a smoke run")
    ap.add_argument("--out", default="drainage-rings")
    args = ap.parse_args(argv)
    n = args.n if args.n is not None else (300 if args.quick else 1500)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    net = extract_network(generate_packing(n=n, distribution="mono", seed=args.seed))
    results = {"throats and rings": drain(net, sources=5, seed=args.seed, rings=True),
               "throats only": drain(net, sources=5, seed=args.seed, rings=False)}
    for k, r in results.items():
        print(f"{k:18s} Sw_irr = {r.sw_irreducible:.3f} (ring water {r.curve['sw_rings'][-1]:.3f}), "
              f"threshold C = {r.threshold_curvature:.2f}")
    plot_drainage_curve(results, out / "rings_drainage.png")
    plot_interfaces(results, out / "rings_interfaces.png")
    return results


if __name__ == "__main__":
    main()
