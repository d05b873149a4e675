"""Cost of a coupled PQS step against a stationary PQS step on the same grid, and of the incremental psi rebuild.

    NUMBA_NUM_THREADS=1 python benchmarks/couple_speed.py [--dx 0.04] [--c-move 0.1] [--dkappa 0.25]

Runs the Fig. 22 pack (``triangular-offset``, 8 x 7 unit disks) from C = 2 to 14
stationary (C_move = 0) and coupled, timing every step (``CoupledPQS.iterate``), and
then, on the coupled run's last configuration, the parts of the move: steps 1-3
(``gas_forces``), step 4 (``apply_moves``), the incremental psi
(``grain_levelset_update``) against the full ``grain_levelset``, and the workspace
rebuild. Prints one table; nothing is written.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from poregas.coupled import CoupledPQS, apply_moves, gas_forces, triangular_offset
from poregas.levelset.relax import start_workspace
from poregas.levelset.solid import grain_levelset, grain_levelset_update
from poregas.packing.packing import Packing


def timed_run(geo, c_move: float, dkappa: float) -> tuple[CoupledPQS, np.ndarray]:
    """A run's model and the wall time of each step."""
    m = CoupledPQS(geo.packing, geo.grid, c_move=c_move, psi=geo.psi, curvature_start=2.0, dkappa=dkappa,
                   kappa_max=14.0, **geo.pqs_kwargs())
    times, t = [], time.perf_counter()
    for _ in m.iterate():
        now = time.perf_counter()
        times.append(now - t)
        t = now
    return m, np.array(times)


def best_of(f, n: int = 5) -> float:
    """Shortest of ``n`` wall times of ``f()``."""
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return min(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.04)
    ap.add_argument("--c-move", type=float, default=0.1)
    ap.add_argument("--dkappa", type=float, default=0.25)
    args = ap.parse_args(argv)
    geo = triangular_offset(dx=args.dx)
    # warm the kernels
    CoupledPQS(geo.packing, geo.grid, c_move=args.c_move, psi=geo.psi, curvature_start=2.0, dkappa=1.0,
               kappa_max=3.0, **geo.pqs_kwargs()).run()
    still, ts = timed_run(geo, 0.0, args.dkappa)
    moving, tc = timed_run(geo, args.c_move, args.dkappa)
    iters_s = np.array([r["iterations"] for r in still.rows])
    iters_c = np.array([r["iterations"] for r in moving.rows])
    print(f"grid {geo.grid.shape} ({np.prod(geo.grid.shape)} cells), {geo.packing.n} grains")
    print(f"stationary: {ts.size} steps, {ts.mean():.3f} s/step, {iters_s.mean():.0f} iterations/step, "
          f"{1e3 * ts.sum() / iters_s.sum():.3f} ms/iteration")
    print(f"coupled   : {tc.size} steps, {tc.mean():.3f} s/step, {iters_c.mean():.0f} iterations/step, "
          f"{1e3 * tc.sum() / iters_c.sum():.3f} ms/iteration")
    st = moving.state
    x = st.positions[-2]
    r = geo.packing.radii
    t_forces = best_of(lambda: gas_forces(st.phi, geo.grid, x, r, args.c_move))
    f = gas_forces(st.phi, geo.grid, x, r, args.c_move)
    t_moves = best_of(lambda: apply_moves(x, r, f.displacement, geo.packing.box))
    new, moved = apply_moves(x, r, f.displacement, geo.packing.box)
    old_pack, new_pack = Packing(x, r, geo.packing.box), Packing(new, r, geo.packing.box)
    psi_old = grain_levelset(old_pack, geo.grid)
    t_full = best_of(lambda: grain_levelset(new_pack, geo.grid))
    t_inc = best_of(lambda: grain_levelset_update(psi_old, old_pack, new_pack, moved, geo.grid))
    assert np.array_equal(grain_levelset_update(psi_old, old_pack, new_pack, moved, geo.grid),
                          grain_levelset(new_pack, geo.grid))
    t_replace = best_of(lambda: moving.solid.replace_psi(moving.solid.psi))
    t_ws = best_of(lambda: start_workspace(st, moving.solid, moving.params, fresh=False))
    print(f"move of the last step ({int(moved.sum())} of {r.size} grains moved):")
    print(f"  steps 1-3 gas_forces      {1e3 * t_forces:8.2f} ms")
    print(f"  step 4 apply_moves        {1e3 * t_moves:8.2f} ms")
    print(f"  psi incremental / full    {1e3 * t_inc:8.2f} / {1e3 * t_full:.2f} ms  ({t_full / t_inc:.1f}x)")
    print(f"  Solid.replace_psi         {1e3 * t_replace:8.2f} ms")
    print(f"  workspace (trapping)      {1e3 * t_ws:8.2f} ms")
    over = t_forces + t_moves + t_inc + t_replace + t_ws
    print(f"  overhead per coupled step {1e3 * over:8.2f} ms = {100 * over / ts.mean():.1f} % of a stationary step")
    large_pack_psi(args.dx)
    return 0


def large_pack_psi(dx: float) -> None:
    """Incremental against full psi on a 30 x 25 triangular pack (750 disks) for 1, 5, 20 moved grains."""
    from poregas.levelset.geometries import packing_subbox
    from poregas.packing.known import triangular_disks

    p = triangular_disks(30, 25)
    h = 2.18 * np.sqrt(3) / 2
    geo = packing_subbox(p, [p.box.origin[0], p.box.origin[0] + p.box.lengths[0], 0.0, 24 * h], dx=dx)
    pack, grid = geo.packing, geo.grid
    psi = geo.psi
    print(f"psi on {grid.shape} ({np.prod(grid.shape)} cells), {pack.n} grains: moved, full ms, incremental ms")
    for k in (1, 5, 20):
        moved = np.zeros(pack.n, bool)
        moved[np.random.default_rng(0).choice(pack.n, k, replace=False)] = True
        c = pack.centers.copy()
        c[moved] += 0.05
        new = Packing(c, pack.radii, pack.box)
        t_full = best_of(lambda: grain_levelset(new, grid), 3)
        t_inc = best_of(lambda: grain_levelset_update(psi, pack, new, moved, grid), 3)
        print(f"  {k:3d} {1e3 * t_full:8.1f} {1e3 * t_inc:8.1f}")


if __name__ == "__main__":
    raise SystemExit(main())
