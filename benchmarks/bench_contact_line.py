"""Resolution of the level-set PQS entry curvature (issue 17.4): a convergence table against exact answers.

Cases (``--cases``):

- ``gapN``: the ``gap2d`` geometry (two unit disks, surface gap g = 0.5, exact entry ``2/g``) with N cells
  across the gap (``dx = g / N``), drained from x- on a ladder of ``--step`` times the exact entry from
  ``--start`` times it. The entry is reported as the bracket ``(last rung not entered, first rung entered]``
  relative to ``2/g``, so the ladder's own resolution is visible beside the error.
- ``throatN``: three touching unit spheres (``throat3``) with N cells per inscribed radius, against
  Mayer-Stowe-Princen's C = 11.32 (:func:`~poregas.levelset.throats.throat3_entry_curvature`, steps of
  0.5 % of the inscribed-circle curvature near entry).
- ``cliN``: ``poregas pqs --geometry gap2d --dx g/N --cycle drainage --no-vtk`` as a user runs it (the default
  ladder, or ``--cli-start F``: ``--curvature-start F * 2/g``): wall and CPU seconds, steps, the entry.

Each case runs in its own process with one numba thread and the omp layer (CPU seconds are the child's
rusage; the load is stated before and after). ``--compare OLD_SRC`` runs every case with the old source as
well, side by side in the same invocation (e.g. the ``src`` of ``git archive <commit> src``); ``--src`` measures
another source instead of this checkout's; ``--pqs-option KEY=VALUE`` (repeatable) sets a PQS parameter of the
gapN and throatN cases (``window=600`` gives the volume test a window long enough to see the contact line creep
at 16 cells across the gap).

Run: ``python benchmarks/bench_contact_line.py --cases gap8 gap16 gap32 throat4 --compare /tmp/old/src``.
Measured (issue 17.4, old = new = 4f80fdc, load 8-21 on 2 cores): the entry is late by +6.25 / +5.25 / +4.25 /
+2.25 % at 8 / 16 / 32 / 64 cells and depends on the ladder's start (16 cells: +2.75 to +7.25 % from 0.90-0.96
of 2/g); with ``window=600`` it is +2.75 % from every start at 16 cells (and +1.75 % at 32 with ``window=2400``).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

GAP = 0.5  # surface gap of the gap2d cases (the CLI default)
MSP = 11.32  # Mayer-Stowe-Princen, three touching equal spheres

_CHILD = r"""
import json, sys, time, resource
import numpy as np
import numba
import poregas
case, arg = sys.argv[1], json.loads(sys.argv[2])
t0 = time.perf_counter()
if case.startswith("gap"):
    from poregas.levelset import run_pqs
    from poregas.levelset.geometries import gap2d
    n = int(case[3:])
    geo = gap2d(arg["gap"], dx=arg["gap"] / n)
    k = geo.exact_entry_curvature
    res = run_pqs(geo.psi, geo.grid, curvature_start=arg["start"] * k, dkappa=arg["step"] * k, **geo.pqs_kwargs(),
                  **arg["pqs"])
    entered = float(res.entry_curvature)
    below = entered - arg["step"] * k if res.n_steps > 1 else float("nan")
    out = {"below": below / k - 1.0, "entered": entered / k - 1.0, "steps": int(res.n_steps),
           "iterations": int(np.sum(res.curve["iterations"])), "shape": list(geo.grid.shape)}
else:
    from poregas.levelset.throats import throat3_entry_curvature
    n = int(case[6:])
    r_in = 2 / np.sqrt(3.0) - 1
    o = throat3_entry_curvature(0.0, dx=r_in / n, fine=0.005, start=0.8, **{"sw_tol": 1e-4, "max_iter": 20000, **arg["pqs"]})
    out = {"below": o["c_below"] / arg["msp"] - 1.0, "entered": o["c_pqs"] / arg["msp"] - 1.0,
           "c_below": o["c_below"], "c_pqs": o["c_pqs"], "steps": int(o["steps"]), "shape": list(o["shape"])}
ru = resource.getrusage(resource.RUSAGE_SELF)
out.update(wall=time.perf_counter() - t0, cpu=ru.ru_utime + ru.ru_stime, layer=numba.threading_layer(),
           src=poregas.__file__)
print(json.dumps(out))
"""


def _load() -> float:
    return os.getloadavg()[0]


def _env(src: str) -> dict:
    return dict(os.environ, PYTHONPATH=src, NUMBA_NUM_THREADS="1", NUMBA_THREADING_LAYER="omp")


def run_case(src: str, case: str, arg: dict) -> dict:
    """One entry-curvature case in a fresh process with ``src`` first on the path."""
    load0 = _load()
    res = subprocess.run(
        [sys.executable, "-c", _CHILD, case, json.dumps(arg)],
        check=False,
        env=_env(src),
        capture_output=True,
        text=True,
    )
    if res.returncode != 0:
        return {"error": (res.stderr.strip().splitlines() or ["no output"])[-1], "load0": load0}
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["load0"], out["load1"] = load0, _load()
    return out


def run_cli(src: str, cells: int, start: float | None = None) -> dict:
    """``poregas pqs --geometry gap2d --dx g/cells`` in its own process: the default ladder, or from ``start``
    times the exact entry (``--curvature-start``, the default step)."""
    with tempfile.TemporaryDirectory() as out:
        argv = [
            sys.executable,
            "-c",
            "import sys; from poregas.cli.main import main; sys.exit(main(sys.argv[1:]))",
            "--threads",
            "1",
            "pqs",
            "--geometry",
            "gap2d",
            "--dx",
            repr(GAP / cells),
            "--cycle",
            "drainage",
            "--no-vtk",
            "--quiet",
            "--out",
            out,
        ]
        if start is not None:
            argv += ["--curvature-start", repr(start * 2.0 / GAP)]
        load0, t0 = _load(), time.perf_counter()
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        res = subprocess.run(argv, check=False, env=_env(src), capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        wall = time.perf_counter() - t0
        if res.returncode != 0:
            return {"error": (res.stderr.strip().splitlines() or ["no output"])[-1], "load0": load0}
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(out, "pqs.csv")) as f:
            rows = f.read().strip().splitlines()[1:]
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    k = 2.0 / GAP
    return {
        "entered": summary["entry_curvature"] / k - 1.0,
        "steps": len(rows),
        "wall": wall,
        "cpu": cpu,
        "load0": load0,
        "load1": _load(),
        "layer": "omp (forced)",
    }


def _row(name: str, code: str, r: dict) -> str:
    if "error" in r:
        return f"| {name} | {code} | error: {r['error']} |"
    bracket = (
        f"({100 * r['below']:+.1f} %, {100 * r['entered']:+.1f} %]" if "below" in r else f"{100 * r['entered']:+.1f} %"
    )
    return (
        f"| {name} | {code} | {bracket} | {r['steps']} | {r['cpu']:.1f} | {r['wall']:.1f} | "
        f"{r['load0']:.1f} -> {r['load1']:.1f} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["gap8", "gap16", "gap32", "throat4"])
    ap.add_argument("--src", help="the source to measure (default: this checkout's src)")
    ap.add_argument("--compare", metavar="OLD_SRC", help="also run every case with this source")
    ap.add_argument("--start", type=float, default=0.94, help="first rung, a fraction of the exact entry")
    ap.add_argument("--cli-start", type=float, help="cliN cases: --curvature-start as a fraction of 2/g")
    ap.add_argument("--step", type=float, default=0.005, help="ladder step, a fraction of the exact entry")
    ap.add_argument(
        "--pqs-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a PQSParams field for the gapN and throatN cases (repeatable), e.g. window=600",
    )
    a = ap.parse_args()
    here = a.src or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    srcs = [("new", os.path.abspath(here))] + ([("old", os.path.abspath(a.compare))] if a.compare else [])
    pqs = {k: float(v) if "." in v or "e" in v else int(v) for k, v in (o.split("=", 1) for o in a.pqs_option)}
    arg = {"gap": GAP, "start": a.start, "step": a.step, "msp": MSP, "pqs": pqs}
    print(
        f"load {_load():.1f} on {os.cpu_count()} cores; one numba thread, omp layer; gap2d g = {GAP}, ladder "
        f"from {a.start} in steps of {a.step} of 2/g; throat3 against MS-P {MSP}; PQS options {pqs or 'default'}"
    )
    print("| case | code | entry error: (not entered, entered] | steps | CPU s | wall s | load |")
    print("|---|---|---|---|---|---|---|")
    for case in a.cases:
        for code, src in srcs:
            r = run_cli(src, int(case[3:]), a.cli_start) if case.startswith("cli") else run_case(src, case, arg)
            print(_row(case, code, r), flush=True)


if __name__ == "__main__":
    main()
