"""Ring connectivity: residual water with and without partial pendular rings (Behseresht et al.).

    python examples/drainage_rings.py [--n 1500] [--out drainage-rings]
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
    ap.add_argument("--n", type=int, default=1500)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="drainage-rings")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    net = extract_network(generate_packing(n=args.n, distribution="mono", seed=args.seed))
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
