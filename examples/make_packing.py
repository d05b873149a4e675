"""Make two small dense random packs and a figure of them.

A 2D bidisperse disk pack (the 2D default: radii 1 : 1.4, 50:50) drawn with its
periodic images, and a 3D lognormal sphere pack (std/mean 0.3) whose grain-size
histogram is drawn; both packs' Table-1 columns (N, mean radius, standard
deviation, porosity, Trask S0) go to ``stats.json`` and the packs to text files.

Run::

    python examples/make_packing.py [--out DIR] [--n2d 400] [--n3d 1000] [--seed 0] [--quick]

``--quick`` makes 150 disks and 200 spheres instead (about a second once the
kernels are compiled); ``--n2d`` / ``--n3d`` given explicitly still win.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from poregas.io.files import write_json  # noqa: E402
from poregas.packing.generate import generate_packing  # noqa: E402
from poregas.packing.io import write_packing  # noqa: E402


def draw_disks(ax, pack) -> None:
    """Disks of a periodic 2D pack, with the images of those cut by the box edges."""
    lx, ly = pack.box.lengths
    patches, colors = [], []
    small = pack.radii.min()
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            c = pack.centers + np.array([sx * lx, sy * ly])
            near = np.all((c + pack.radii[:, None] > 0) & (c - pack.radii[:, None] < [lx, ly]), axis=1)
            for (x, y), r in zip(c[near], pack.radii[near], strict=True):
                patches.append(Circle((x, y), r))
                colors.append("#4c72b0" if np.isclose(r, small) else "#dd8452")
    ax.add_collection(PatchCollection(patches, facecolors=colors, edgecolors="k", linewidths=0.3))
    ax.plot([0, lx, lx, 0, 0], [0, 0, ly, ly, 0], "k--", lw=0.8)
    ax.set_xlim(-0.05 * lx, 1.05 * lx)
    ax.set_ylim(-0.05 * ly, 1.05 * ly)
    ax.set_aspect("equal")


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description="Make a 2D and a 3D dense random pack and plot them.")
    ap.add_argument("--out", default="packing_example", help="output folder")
    ap.add_argument("--n2d", type=int, default=None, help="disks in the 2D pack (default 400, 150 with --quick)")
    ap.add_argument("--n3d", type=int, default=None, help="spheres in the 3D pack (default 1000, 200 with --quick)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="small packs (150 disks, 200 spheres): a smoke run")
    args = ap.parse_args(argv)
    n2d = args.n2d if args.n2d is not None else (150 if args.quick else 400)
    n3d = args.n3d if args.n3d is not None else (200 if args.quick else 1000)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    disks = generate_packing(n2d, dim=2, seed=args.seed)
    spheres = generate_packing(n3d, distribution="lognormal", std=0.3, seed=args.seed)
    write_packing(out / "disks.xyr", disks)
    write_packing(out / "spheres.xyzr", spheres)
    stats = {"disks_2d": disks.stats(), "spheres_3d": spheres.stats()}
    write_json(out / "stats.json", stats)

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5))
    draw_disks(a, disks)
    a.set_title(f"{disks.n} disks, packing fraction {1 - disks.porosity:.3f}")
    b.hist(2 * spheres.radii, bins=30, color="#4c72b0", edgecolor="k")
    b.set_xlabel("grain diameter")
    b.set_ylabel("count")
    b.set_title(f"{spheres.n} spheres: porosity {spheres.porosity:.3f}, S0 = {spheres.trask_sorting:.3f}")
    fig.tight_layout()
    fig.savefig(out / "packing.png", dpi=120)
    plt.close(fig)
    for name, st in stats.items():
        print(f"{name}: N={st['n']} R_avg={st['mean_radius']:.3f} std={st['std_radius']:.3f} "
              f"porosity={st['porosity']:.4f} S0={st['trask_sorting']:.3f} max_overlap={st['max_overlap']:.1e}")
    return stats


if __name__ == "__main__":
    main()
