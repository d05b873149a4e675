"""The boundary effect: the same pack drained as an infinite-acting (periodic) and as a finite network.

The periodic network lets water escape only through a cluster that wraps
the cell and gas enter only at a few source pores; the finite sub-box takes
gas in along a whole face and lets water out along the opposite one, so gas
breaks through along the easiest face-to-face path and the curve depends on
the box faces.

    python examples/drainage_boundary.py [--n 2000] [--out drainage-boundary] [--quick]

``--quick`` packs 300 grains instead (a few seconds once the kernels are
compiled); an explicit ``--n`` still wins.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing
from poregas.plots.drainage import plot_drainage_curve


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=None, help="grains per pack (default 2000, 300 with --quick)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="300 grains per pack: a smoke run")
    ap.add_argument("--out", default="drainage-boundary")
    args = ap.parse_args(argv)
    n = args.n if args.n is not None else (300 if args.quick else 2000)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pack = generate_packing(n=n, distribution="mono", seed=args.seed)
    L = pack.box.lengths
    periodic = drain(extract_network(pack), sources=5, seed=args.seed)
    finite = drain(extract_network(pack, sub_box=(0, L[0], 0, L[1], 0, L[2])), inlet="x-", outlet="x+")
    # a smaller central sub-box: a larger share of its pores touches the faces
    c, h = L / 2, L / 4
    small = drain(extract_network(pack, sub_box=(c[0] - h[0], c[0] + h[0], c[1] - h[1], c[1] + h[1],
                                                 c[2] - h[2], c[2] + h[2])), inlet="x-", outlet="x+")
    results = {"periodic": periodic, "finite (whole box)": finite, "finite (half-edge sub-box)": small}
    for k, r in results.items():
        print(f"{k:28s} threshold C = {r.threshold_curvature:5.2f}  wrap/breakthrough C = {r.wrap_curvature:5.2f}  "
              f"Sw_irr = {r.sw_irreducible:.3f}")
    plot_drainage_curve(results, out / "boundary_effect.png")
    return results


if __name__ == "__main__":
    main()
