"""Morphological drainage side by side with PoreSpy's ``simulations.drainage`` on the same voxel image.

Run: ``python benchmarks/bench_morphological.py [--porespy-python /tmp/porespy/bin/python]``.

The image is the Fig. 13 sample (``--geometry finney75``: 75 Finney spheres, R = 1, 100^3 voxels of
dx = 0.08), grain where the exact grain level set is positive. Both codes drain it from the x- face with
trapping of water cut off from the x+ face, at the curvatures C = 1.5, 1.6, ..., 8 (``--dc``), one thread.

Conventions. poregas: at curvature kappa (kappa = 1/r1 + 1/r2, a sphere 2/r) balls of radius r = 2/kappa
whose centres (voxel centres) lie at least r from the grain surface, which on an image sits half a voxel
from the grain voxel centres (``image_levelset``); Sw counts the voxels off the inlet and outlet layers.
PoreSpy: ``pc = 2/dt`` with ``dt`` the distance from a pore voxel centre to the nearest grain voxel centre,
so its ball of pressure P has radius r_ps = 2/P voxels reaching half a voxel into the grain: the same ball
as poregas's is r_ps = r + 1/2 voxel ("matched"); "nominal" runs PoreSpy at P = kappa dx (r_ps = r).
PoreSpy's Sw is taken over the same voxels from its ``im_pc`` and ``im_trapped``.

PoreSpy is an optional environment (never a poregas dependency): ``python3 -m venv /tmp/porespy &&
/tmp/porespy/bin/pip install porespy``; the PoreSpy side runs in that interpreter, in a subprocess.
Each code runs twice and the second run is timed (the first compiles its numba kernels).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PORESPY_SIDE = r"""
import json, sys, time
import numpy as np
import porespy as ps
ps.settings.tqdm["disable"] = True
ps.settings.ncores = 1
folder = sys.argv[1]
grain = np.load(folder + "/grain.npy")
P = {k: np.asarray(v) for k, v in json.load(open(folder + "/pressures.json")).items()}
im = ~grain
inlets = np.zeros_like(im); inlets[0] = True
outlets = np.zeros_like(im); outlets[-1] = True
inner = im.copy(); inner[0] = False; inner[-1] = False
out = {"version": ps.__version__}
for name, p in P.items():
    for repeat in range(2):
        t = time.perf_counter()
        r = ps.simulations.drainage(im, inlets=inlets, outlets=outlets, steps=p)
        t = time.perf_counter() - t
    invaded = lambda q: (r.im_pc[inner] <= q * (1 + 1e-12)) & ~r.im_trapped[inner]
    sw = [float(1 - np.mean(invaded(q))) for q in p]
    bt = [bool(((r.im_pc[-2] <= q * (1 + 1e-12)) & ~r.im_trapped[-2] & im[-2]).any()) for q in p]
    out[name] = {"seconds": t, "sw": sw, "breakthrough": bt}
json.dump(out, open(folder + "/porespy.json", "w"))
"""


def _load() -> str:
    try:
        return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    except OSError:
        return "load average unknown"


def main(argv: list[str] | None = None) -> int:
    """Run both codes on the Fig. 13 image and print the two curves, their differences and the times."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--porespy-python", default="/tmp/porespy/bin/python",
                    help="an interpreter with porespy installed (default /tmp/porespy/bin/python)")
    ap.add_argument("--dc", type=float, default=0.1, help="curvature step in C = kappa R (default 0.1)")
    ap.add_argument("--c-max", type=float, default=8.0, help="last curvature (default 8)")
    args = ap.parse_args(argv)

    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from poregas.levelset import Grid, image_levelset
    from poregas.levelset.geometries import finney75
    from poregas.levelset.morphological import MorphologicalDrainage

    geo = finney75()
    dx = geo.grid.dx
    grain = geo.psi > 0
    C = 1.5 + args.dc * np.arange(int(round((args.c_max - 1.5) / args.dc)) + 1)
    print(f"Fig. 13 image: {grain.shape} voxels, porosity {1 - grain.mean():.4f}, dx = {dx}; "
          f"{C.size} levels C = {C[0]:g} .. {C[-1]:g}; {_load()}")

    psi = image_levelset(grain, dx)
    grid = Grid(grain.shape, dx)
    ours = {}
    for areas in (False, True):
        for repeat in range(2):
            m = MorphologicalDrainage(psi, grid, inlet="x-", outlet="x+", curvature_start=float(C[0]),
                                      dkappa=args.dc, kappa_max=float(C[-1]) + 1e-9, areas=areas)
            t = time.perf_counter()
            res = m.run(max_steps=10_000).result
            t = time.perf_counter() - t
        ours[areas] = (res, t)
    res, t_bare = ours[False]
    t_full = ours[True][1]
    kappa = res.curve["curvature"]
    sw = res.curve["sw"]
    print(f"poregas morphological: {t_bare:.2f} s, {t_bare / kappa.size:.4f} s a level (Sw and trapping); "
          f"with PQS's areas and component counts {t_full:.2f} s, {t_full / kappa.size:.4f} s a level; "
          f"breakthrough C = {res.entry_curvature:.2f}")

    r_vox = 2.0 / kappa / dx
    pressures = {"matched": (2.0 / (r_vox + 0.5)).tolist(), "nominal": (2.0 / r_vox).tolist()}
    with tempfile.TemporaryDirectory() as folder:
        np.save(Path(folder) / "grain.npy", grain)
        (Path(folder) / "pressures.json").write_text(json.dumps(pressures))
        try:
            subprocess.run([args.porespy_python, "-c", PORESPY_SIDE, folder], check=True,
                           env={**os.environ, "NUMBA_NUM_THREADS": "1"})
        except (OSError, subprocess.CalledProcessError) as exc:
            print(f"PoreSpy side not run ({exc}); install it in {args.porespy_python}'s environment")
            return 1
        ps_out = json.loads((Path(folder) / "porespy.json").read_text())
    print(f"PoreSpy {ps_out['version']} simulations.drainage, one core:")
    for name in ("matched", "nominal"):
        o = ps_out[name]
        bt = [c for c, b in zip(C, o["breakthrough"]) if b]
        print(f"  {name:8s} {o['seconds']:.2f} s, {o['seconds'] / len(C):.4f} s a level; breakthrough C = "
              f"{bt[0] if bt else float('nan'):.2f}; max |Sw - poregas| = "
              f"{np.max(np.abs(np.array(o['sw']) - sw)):.4f}")
    print("\n   C    Sw poregas  PoreSpy matched  (diff)   PoreSpy nominal  (diff)")
    for i, c in enumerate(C):
        a, b = ps_out["matched"]["sw"][i], ps_out["nominal"]["sw"][i]
        print(f"{c:5.2f}   {sw[i]:.4f}     {a:.4f}  ({a - sw[i]:+.4f})    {b:.4f}  ({b - sw[i]:+.4f})")
    ratio = ps_out["matched"]["seconds"] / t_bare
    print(f"\ntime a level: poregas {t_bare / kappa.size:.4f} s (with areas {t_full / kappa.size:.4f} s), PoreSpy "
          f"{ps_out['matched']['seconds'] / len(C):.4f} s: poregas {ratio:.2f}x PoreSpy's speed ({_load()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
