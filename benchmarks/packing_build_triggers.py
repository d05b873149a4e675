"""Which grains trigger the pair-list builds of the jamming walk's first stage (threaded FIRE kernels).

A Python copy of :func:`poregas.packing._kernels_fire.fire_minimize`'s loop for stage 0 (the random start at
``PHI0``, the early skin and tolerance, the ``MAX_MOVE_EARLY`` cap), calling the same kernels; at each build it
records the radius and displacement of the grain that crossed ``skin / 2``, how many grains had moved more
than ``skin / 4`` and the median displacement of each radius class. It answers whether the builds follow the
pack's flow (most grains far) or a few fast grains (rattlers at the cap), which decides what a cheaper
rebuild rule could gain. Run::

    NUMBA_THREADING_LAYER=omp python benchmarks/packing_build_triggers.py 30000 [--std 0.5] [--seed 0]

Cost: about one stage 0 of ``generate_packing(n)`` (30,000 grains: ~10 s CPU).
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from poregas import threads
from poregas.packing import _kernels as K
from poregas.packing import _kernels_fire as KF
from poregas.packing.box import Box
from poregas.packing.distributions import make_distribution
from poregas.packing.jamming import DT0, EARLY_FTOL_FACTOR, MAX_MOVE_EARLY, PHI0, SKIN_EARLY, place_grains

_CLASSES = (0.0, 0.5, 0.8, 1.2, 2.0, np.inf)  # radius classes (mean radii) of the median displacements


def stage0_builds(n: int, std: float, seed: int, force_tol: float = 3e-2, max_steps: int = 5000) -> dict:
    """Run stage 0 of the walk for ``n`` grains and describe every list build (see the module docstring)."""
    rng = np.random.default_rng(seed)
    dist = make_distribution("normal", mean_radius=1.0, std=std) if std > 0 else make_distribution("mono")
    radii = dist.sample(n, rng)
    g = place_grains(radii / radii.mean(), 3, PHI0[3], rng.random((n, 3)), float(radii.mean()))
    lengths, periodic, origin = Box(g.box, periodic=True).kernel_form()
    pi, pj = K.new_pair_arrays(n, 3)
    scratch, counts, fb = KF.workspace(n, 3)
    x, r, inv_mass, skin = g.x, g.r, g.inv_mass, SKIN_EARLY

    def build() -> int:
        m, need = KF.build_pairs_threaded(x, r, skin, lengths, periodic, origin, pi, pj, scratch, counts)
        if need or not 0 <= m <= pi.size:
            raise RuntimeError("pair arrays too small for this sketch; use a smaller n")
        return m

    v = np.zeros_like(x)
    dt, alpha, npos = DT0, K.ALPHA0, 0
    m = build()
    x0 = x.copy()
    _, nco, sov = KF.forces_split(x, r, lengths, periodic, pi, pj, m, fb)
    builds, steps, last = [], 0, 0
    cpu = time.process_time()
    while steps < max_steps:
        pw, vv, ff, fm = KF.sum_power(fb, v, inv_mass)
        if nco and np.sqrt(fm / n) < force_tol * EARLY_FTOL_FACTOR * sov / nco:
            break
        a1, c, dt, alpha, npos = K.fire_mix(pw, vv, ff, dt, alpha, npos, 10.0 * DT0)
        moved = KF.step(x, v, fb[0], x0, inv_mass, dt, a1, c, lengths, periodic, MAX_MOVE_EARLY)
        steps += 1
        if moved > 0.25 * skin * skin:
            dx = x - x0
            dx -= lengths * np.rint(dx / lengths)
            dist_moved = np.sqrt((dx**2).sum(axis=1))
            k = int(np.argmax(dist_moved))
            medians = [float(np.median(dist_moved[(r >= a) & (r < b)])) for a, b in itertools.pairwise(_CLASSES)]
            builds.append(
                {
                    "step": steps,
                    "after": steps - last,
                    "radius": float(r[k]),
                    "moved": float(dist_moved[k]),
                    "q90": float(np.quantile(dist_moved, 0.9)),
                    "past_quarter_skin": int((dist_moved > 0.25 * skin).sum()),
                    "medians": medians,
                }
            )
            last = steps
            K.wrap(x, lengths, periodic, origin)
            m = build()
            x0[:] = x
        _, nco, sov = KF.forces_split(x, r, lengths, periodic, pi, pj, m, fb)
    return {"steps": steps, "builds": builds, "mean_overlap": sov / nco, "cpu": time.process_time() - cpu, "r": r}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("n", type=int)
    parser.add_argument("--std", type=float, default=0.5, help="std/mean of the truncated normal (0: equal spheres)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    out = stage0_builds(args.n, args.std, args.seed)
    b, r = out["builds"], out["r"]
    print(
        f"n {args.n}, std {args.std}, seed {args.seed}: stage 0 {out['steps']} steps, {len(b)} builds, "
        f"mean overlap {out['mean_overlap']:.3g}, {out['cpu']:.1f} s CPU ({threads.threading_layer()})"
    )
    trig = np.array([x["radius"] for x in b])
    print("trigger radii, quantiles 0/25/50/75/100 %:", np.quantile(trig, [0, 0.25, 0.5, 0.75, 1]).round(2))
    print("all radii, quantiles 5/25/50/75/95 %:", np.quantile(r, [0.05, 0.25, 0.5, 0.75, 0.95]).round(2))
    for x in b[:: max(1, len(b) // 12)]:
        print(
            f"step {x['step']} (+{x['after']}): trigger r {x['radius']:.2f} moved {x['moved']:.3f}; 90 % of grains "
            f"< {x['q90']:.3f}; {x['past_quarter_skin']} past skin/4; median move by radius class "
            f"{[round(v, 3) for v in x['medians']]}"
        )


if __name__ == "__main__":
    main()
