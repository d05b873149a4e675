"""Morphological drainage side by side with PoreSpy's ``simulations.drainage`` on the same voxel images.

Run: ``python benchmarks/bench_morphological.py [--porespy-python /tmp/porespy/bin/python] [--threads 1 2]
[--repeats 3] [--curves] [--baseline OLD/src]`` (``--baseline``: another poregas source, e.g. of an older commit,
timed in the same run, its curves checked to be the same bits).

Images: the Fig. 13 sample (``finney75``: 75 Finney spheres, R = 1) voxelised at dx = 0.08 (100^3) and
dx = 0.16 (50^3), and a 2-D pack of 60 random disks (radii 0.03..0.07 of the side, seed 7) at 200^2 and
400^2 pixels. Each is drained from x- with trapping of water cut off from x+, at the curvatures
C = kappa R = 1.5, 1.6, ..., 8 (R = 1 for finney75; R = 0.05 of the side for the disks).

One definition for both codes (what poregas computes). At curvature kappa (1/r1 + 1/r2; a sphere 2/r, a
disk 1/r) the non-wetting phase is the union of the balls of radius r = (d - 1)/kappa whose centres are
voxel centres at least r from the grain surface, placed half a voxel from the grain voxel centres
(poregas's ``image_levelset``: depth = dt - 1/2 voxel with dt PoreSpy's distance to the nearest grain voxel
centre), connected through face neighbours of such centres to an inlet-layer centre, and not in the
outlet layer, which is a water-wet membrane as in PQS. PoreSpy is run with that definition through its
own arguments: ``pc = 1/(dt - 1/2)`` (so ``pc <= P`` is ``depth >= 1/P``), ``steps = 1/r`` in voxels, and
``pc = inf`` on the outlet layer (no centre there). Without the last, PoreSpy lets the invading phase run
along the outlet face and re-enter the sample from it (after breakthrough on finney75 that drains 14 % of
the pore space at C = 4.3, which poregas drains at C = 5.1); without the first its balls are half a voxel
larger than the pore they fit (``--nominal`` adds PoreSpy's defaults, ``pc = 2/dt``). What still differs:
PoreSpy dilates each centre by its own maximal ball (radius floor(dt), open) where poregas uses radius r
(the same union in the continuum, not on voxels), traps after the invasion (water cut off through face
neighbours) where poregas traps level by level (through all neighbours; trapped water holds no centre),
and counts a voxel invaded when its centre is, where poregas uses sub-cell volume fractions.

Sw is counted over the same voxels (off the inlet and outlet layers), breakthrough is non-wetting phase
in the layer before the outlet. Times: each code runs 1 + ``--repeats`` times (default 3) in one process per thread
count and all but the first are timed (the first compiles numba kernels), CPU seconds (``time.process_time``, the
median and the range) and wall seconds (median); the
PoreSpy side runs in its own interpreter (an optional environment, never a poregas dependency:
``python3 -m venv /tmp/porespy && /tmp/porespy/bin/pip install -e . porespy``); without it the PoreSpy
columns are skipped with a message.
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
import json, os, sys, time
import numpy as np
import porespy as ps
from edt import edt
ps.settings.tqdm["disable"] = True
folder, threads, nominal, repeats = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1", int(sys.argv[4])
ps.settings.ncores = threads
out = {"version": ps.__version__}
for name in json.load(open(folder + "/names.json")):
    grain = np.load(f"{folder}/{name}.npy")
    r_vox = np.load(f"{folder}/{name}_r.npy")
    im = ~grain
    inlets = np.zeros_like(im); inlets[0] = True
    outlets = np.zeros_like(im); outlets[-1] = True
    inner = im.copy(); inner[0] = False; inner[-1] = False
    dt = edt(im)
    runs = {"matched": None}
    if nominal:
        runs["nominal"] = None
    for run in runs:
        cpu, wall = [], []
        for repeat in range(1 + repeats):
            c, w = time.process_time(), time.perf_counter()
            if run == "matched":
                pc = 1.0 / np.maximum(dt - 0.5, 1e-300)
                pc[-1] = np.inf
                P = 1.0 / r_vox
            else:
                pc, P = None, (2.0 if grain.ndim == 3 else 1.0) / r_vox
            res = ps.simulations.drainage(im, pc=pc, inlets=inlets, outlets=outlets, steps=P)
            if repeat:
                cpu.append(time.process_time() - c)
                wall.append(time.perf_counter() - w)
        inv = lambda q: (res.im_pc <= q * (1 + 1e-12)) & ~res.im_trapped
        sw = [float(1 - inv(q)[inner].sum() / inner.sum()) for q in P]
        bt = [bool((inv(q)[-2] & im[-2]).any()) for q in P]
        out[f"{name}/{run}"] = {"cpu": cpu, "wall": wall, "sw": sw, "breakthrough": bt}
json.dump(out, open(f"{folder}/porespy_{threads}.json", "w"))
"""


def _load() -> str:
    return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def disk_pack(n: int, *, count: int = 60, seed: int = 7) -> np.ndarray:
    """A 2-D image (n x n, True = grain) of ``count`` random disks with radii 0.03..0.07 of the side."""
    rng = np.random.default_rng(seed)
    cx, cy, r = rng.uniform(0, 1, count), rng.uniform(0, 1, count), rng.uniform(0.03, 0.07, count)
    x = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    grain = np.zeros((n, n), bool)
    for a, b, c in zip(cx, cy, r):
        grain |= (X - a) ** 2 + (Y - b) ** 2 <= c * c
    return grain


def images() -> dict[str, tuple[np.ndarray, float, float]]:
    """Name -> (grain image, voxel size, length scale R of C = kappa R)."""
    from poregas.levelset.geometries import finney75

    out = {}
    for cells, dx in ((100, 0.08), (50, 0.16)):
        out[f"finney75_{cells}"] = (finney75(cells=cells, dx=dx).psi > 0, dx, 1.0)
    for n in (200, 400):
        out[f"disks2d_{n}"] = (disk_pack(n), 1.0 / n, 0.05)
    return out


def run_ours(grain: np.ndarray, dx: float, kappa: np.ndarray, areas: bool,
             repeats: int) -> tuple[dict, list[float], list[float]]:
    """poregas's curve (areas off or on); the ``repeats`` runs after a first (compiling) one timed (CPU s, wall s)."""
    from poregas.levelset import Grid, MorphologicalDrainage, image_levelset

    psi = image_levelset(grain, dx)
    dk = float(kappa[1] - kappa[0])
    cpu, wall = [], []
    for repeat in range(1 + repeats):
        m = MorphologicalDrainage(psi, Grid(grain.shape, dx), inlet="x-", outlet="x+", curvature_start=float(kappa[0]),
                                  dkappa=dk, kappa_max=float(kappa[-1]) + 1e-9 * dk, areas=areas)
        c, w = time.process_time(), time.perf_counter()
        res = m.run(max_steps=10_000).result
        if repeat:
            cpu.append(time.process_time() - c)
            wall.append(time.perf_counter() - w)
    return res.curve, cpu, wall


def main(argv: list[str] | None = None) -> int:
    """Run both codes on each image and thread count; print the curves' differences and the times."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--porespy-python", default="/tmp/porespy/bin/python",
                    help="an interpreter with porespy installed (default /tmp/porespy/bin/python)")
    ap.add_argument("--dc", type=float, default=0.1, help="curvature step in C = kappa R (default 0.1)")
    ap.add_argument("--c-max", type=float, default=8.0, help="last curvature C (default 8)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    ap.add_argument("--only", nargs="+", help="image names (default all)")
    ap.add_argument("--nominal", action="store_true", help="also PoreSpy with its default pc = 2/dt")
    ap.add_argument("--curves", action="store_true", help="print the curves")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each code after a first one (default 3)")
    ap.add_argument("--baseline", metavar="SRC",
                    help="also time the poregas of this source folder (e.g. `git archive REV src | tar -x -C DIR`, "
                         "then DIR/src) in the same run, and check that its curves are the same bits")
    args = ap.parse_args(argv)
    C = 1.5 + args.dc * np.arange(round((args.c_max - 1.5) / args.dc) + 1)
    imgs = {k: v for k, v in images().items() if not args.only or k in args.only}
    print(f"{len(C)} levels C = {C[0]:g} .. {C[-1]:g}; {_load()}")
    ps_out: dict[int, dict] = {}
    ours: dict[int, dict] = {}
    base: dict[int, dict] = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, (grain, dx, R) in imgs.items():
            kappa = C / R
            np.save(Path(folder) / f"{name}.npy", grain)
            np.save(Path(folder) / f"{name}_r.npy", (grain.ndim - 1) / kappa / dx)
        (Path(folder) / "names.json").write_text(json.dumps(list(imgs)))
        for threads in args.threads:
            env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
            code = ("import sys, json, runpy; sys.argv = ['b'] + sys.argv[1:]; "
                    "m = runpy.run_path(sys.argv[1], run_name='side'); "
                    "m['ours_side'](sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5])")
            sides = [("ours", env, ours)]
            if args.baseline:
                path = os.pathsep.join([str(Path(args.baseline).resolve()), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
                sides.append(("base", {**env, "PYTHONPATH": path}, base))
            for tag, side_env, store in sides:
                subprocess.run([sys.executable, "-c", code, __file__, folder, str(threads), str(args.repeats), tag],
                               check=True, env=side_env)
                store[threads] = json.loads((Path(folder) / f"{tag}_{threads}.json").read_text())
            try:
                subprocess.run([args.porespy_python, "-c", PORESPY_SIDE, folder, str(threads),
                                "1" if args.nominal else "0", str(args.repeats)], check=True, env=env)
                ps_out[threads] = json.loads((Path(folder) / f"porespy_{threads}.json").read_text())
            except (OSError, subprocess.CalledProcessError) as exc:
                print(f"PoreSpy side skipped ({exc}): install porespy in {args.porespy_python}'s environment")
    _report(imgs, C, ours, ps_out, args)
    if base:
        _report_baseline(imgs, ours, base)
    print(_load())
    return 0


def ours_side(folder: str, threads: int, repeats: int, tag: str = "ours") -> None:
    """The poregas side in a fresh process with ``threads`` numba threads: curves and times to TAG_N.json."""
    import numba

    import poregas

    names = json.loads((Path(folder) / "names.json").read_text())
    out = {"layer": None, "source": str(Path(poregas.__file__).parent)}
    for name, (grain, dx, R) in images().items():
        if name not in names:
            continue
        kappa = np.load(Path(folder) / f"{name}_r.npy")
        kappa = (grain.ndim - 1) / kappa / dx
        for areas in (False, True):
            curve, c, w = run_ours(grain, dx, kappa, areas, repeats)
            bt = [("breakthrough" in e) for e in curve["event"]]
            out[f"{name}/{areas}"] = {"cpu": c, "wall": w, "sw": curve["sw"].tolist(), "breakthrough": bt}
    out["layer"] = numba.threading_layer()
    (Path(folder) / f"{tag}_{threads}.json").write_text(json.dumps(out))


def _first(c: np.ndarray, flags: list[bool]) -> float:
    """The first curvature of a breakthrough flag (the flags stay set after it in PoreSpy's)."""
    hit = [x for x, f in zip(c, flags) if f]
    return float(hit[0]) if hit else float("nan")


def _report(imgs: dict, C: np.ndarray, ours: dict, ps_out: dict, args) -> None:
    """Differences of the curves (one thread) and the times (every thread count)."""
    t0 = min(ours)
    print(f"\nporegas numba threading layer: {ours[t0]['layer']}")
    if ps_out:
        print(f"PoreSpy {next(iter(ps_out.values()))['version']}, matched settings (see the notes)")
    print("\nimage          Sw rms   Sw max   C_bt poregas  C_bt PoreSpy")
    for name in imgs:
        o = ours[t0][f"{name}/False"]
        line = f"{name:13s}"
        if ps_out:
            for run in ("matched", "nominal") if args.nominal else ("matched",):
                p = ps_out[t0][f"{name}/{run}"]
                d = np.array(p["sw"]) - np.array(o["sw"])
                line += (f"  {np.sqrt(np.mean(d * d)):.4f}   {np.max(np.abs(d)):.4f}   "
                         f"{_first(C, o['breakthrough']):8.2f}      {_first(C, p['breakthrough']):8.2f}  ({run})")
        print(line)
        if args.curves and ps_out:
            for i, c in enumerate(C):
                print(f"    {c:5.2f}  {o['sw'][i]:.4f}  {ps_out[t0][f'{name}/matched']['sw'][i]:.4f}")
    n = len(C)
    print(f"\ntimes, whole curve ({args.repeats} runs after a first): median CPU s (min-max) / median wall s; "
          f"per level = / {n} levels")
    print("image          threads  poregas                    poregas+areas        PoreSpy                    "
          "PoreSpy/poregas CPU  per level poregas / PoreSpy")
    for name in imgs:
        for t in sorted(ours):
            a, b = ours[t][f"{name}/False"], ours[t][f"{name}/True"]
            line = f"{name:13s}  {t:5d}    {_times(a)}    {np.median(b['cpu']):6.2f} / {np.median(b['wall']):6.2f}"
            if t in ps_out:
                p = ps_out[t][f"{name}/matched"]
                line += (f"    {_times(p)}    {np.median(p['cpu']) / np.median(a['cpu']):5.2f}"
                         f"                {np.median(a['cpu']) / n * 1e3:6.2f} ms / {np.median(p['cpu']) / n * 1e3:6.2f} ms")
            print(line)


def _report_baseline(imgs: dict, ours: dict, base: dict) -> None:
    """The baseline source beside the current one: the same curve bits, and the CPU ratio (median of the repeats)."""
    t0 = min(ours)
    print(f"\nbaseline {base[t0]['source']} beside {ours[t0]['source']}")
    print("image          threads  areas  same Sw bits  same breakthrough  baseline CPU s  current CPU s  ratio")
    for name in imgs:
        for t in sorted(ours):
            for areas in ("False", "True"):
                a, b = ours[t][f"{name}/{areas}"], base[t][f"{name}/{areas}"]
                ca, cb = np.median(a["cpu"]), np.median(b["cpu"])
                print(f"{name:13s}  {t:5d}  {areas:5s}  {a['sw'] == b['sw']!s:12s}  "
                      f"{a['breakthrough'] == b['breakthrough']!s:17s}  {cb:14.3f}  {ca:13.3f}  {cb / ca:5.2f}")


def _times(run: dict) -> str:
    """Median CPU s (min-max) / median wall s of a run's repeats."""
    c = np.asarray(run["cpu"])
    return f"{np.median(c):6.3f} ({c.min():.3f}-{c.max():.3f}) / {np.median(run['wall']):6.2f}"

if __name__ == "__main__":
    sys.exit(main())
