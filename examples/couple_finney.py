"""Fig. 24-25 of the paper: drainage of a Finney-pack cross-section with three disks removed at the entrance.

The mid-plane (z = 0) cross-section of Finney's pack gives disks of radius <= 1; a
16 x 12 window around its centre is drained from x- with grains stationary and
coupled (s = 4 r (1 - r) C_move f per step); the three disks nearest the middle of
the inlet face are removed, a preferred region for the onset of grain displacement.

    python examples/couple_finney.py [--out DIR] [--c-move C] [--quick]

Writes ``stationary/``, ``coupled/`` (``poregas couple``'s files), ``fig24_snapshots.png``
(the coupled run near C = 2.48, 3.68, 6.08 and at its breakthrough),
``fig25_curves.png`` and ``comparison.json`` into ``--out`` (default
``couple_finney_out``). ``--quick``: dx = 0.16, steps of 1 up to C = 5.5 (seconds).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path

PAPER_STEPS = (2.48, 3.68, 6.08)


def _compare():
    spec = importlib.util.spec_from_file_location("couple_triangular", Path(__file__).with_name("couple_triangular.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.compare


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="couple_finney_out")
    ap.add_argument("--c-move", type=float, default=0.1, help="C of the move per step, in units of R (default 0.1)")
    ap.add_argument("--dkappa", type=float, default=0.1, help="curvature step (default 0.1)")
    ap.add_argument("--quick", action="store_true", help="coarse grid and steps (a smoke run)")
    args = ap.parse_args(argv)
    options = {"geometry": "finney-section", "curvature_start": 1.5, "kappa_max": 5.5 if args.quick else 14.0,
               "dx": 0.16 if args.quick else 0.08, "dkappa": 1.0 if args.quick else args.dkappa}
    table = _compare()(Path(args.out), options, args.c_move, PAPER_STEPS,
                       "Fig. 25: Finney cross-section, three disks removed", ("fig24", "fig25"))
    print(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
