"""Speed of ``drain``: a full periodic curve (200 steps, rings on, all observables) and its scaling.

1. ``generate_packing`` (7,000 spheres) -> ``extract_network`` (periodic, ~43,000
   pores) -> ``drain`` with 200 curvature steps: warm time, best of several.
2. Scaling: the same periodic network tiled k x k x k (the network of the tiled
   pack: every throat and contact ring is re-indexed into its image cell), for
   three sizes up to about 10^6 pores; the fitted slope of log(time) against
   log(N) (1 = linear; N log N over this range reads as about 1.05-1.1).

Times are reported as wall clock and as process CPU time (the machine may be
shared: CPU time is the figure that does not depend on other load).

    python benchmarks/bench_drainage.py [--n 7000] [--seed 1] [--pack FILE] [--tiles 1 2 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def tile_network(net, k: int):
    """The periodic network of the pack tiled ``k`` times along each axis."""
    from poregas.network.network import PoreNetwork, compact_index
    from poregas.packing.box import Box

    if k == 1:
        return net
    cells = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    nc = cells.shape[0]
    cid = lambda c: (c[..., 0] * k + c[..., 1]) * k + c[..., 2]  # noqa: E731
    n, ng = net.n_pores, net.grain_radii.size
    L = net.box.lengths

    def rep(a):
        return np.concatenate([a] * nc)

    conns, shift = net.throat_conns, net.throat_shift
    far = cells[:, None, :] + shift[None, :, :]  # image cell of the second pore, per cell
    t_conns = np.stack([(cid(cells)[:, None] * n + conns[None, :, 0]).ravel(),
                        (cid(far % k) * n + conns[None, :, 1]).ravel()], axis=1)
    t_shift = (far // k).reshape(-1, 3)
    cp, cs = net.contact_pores, net.contact_pore_shift
    cimg = cells[:, None, :] + cs[None, :, :]
    c_pores = (cid(cimg % k) * n + cp[None, :]).ravel()
    c_shift = (cimg // k - (cells[:, None, :] // k)).reshape(-1, 3)
    sizes = np.diff(net.contact_pore_ptr)
    c_ptr = np.zeros(nc * net.n_contacts + 1, np.int64)
    c_ptr[1:] = np.cumsum(np.tile(sizes, nc))
    coords = (net.pore_coords[None, :, :] + cells[:, None, :] * L).reshape(-1, 3)
    ci = compact_index  # int32 indices, as extract_network gives them
    return PoreNetwork(
        box=Box(L * k, periodic=True), periodic=True, r_avg=net.r_avg, grain_radii=rep(net.grain_radii),
        pore_coords=coords, pore_grains=ci((net.pore_grains[None] + (np.arange(nc) * ng)[:, None, None]).reshape(-1, 4)),
        pore_volume=rep(net.pore_volume), pore_r_inscribed=rep(net.pore_r_inscribed),
        throat_conns=ci(t_conns), throat_shift=ci(t_shift),
        throat_grains=ci((net.throat_grains[None] + (np.arange(nc) * ng)[:, None, None]).reshape(-1, 3)),
        throat_r_inscribed=rep(net.throat_r_inscribed), throat_c_crit=rep(net.throat_c_crit),
        throat_area=rep(net.throat_area),
        contact_grains=ci((net.contact_grains[None] + (np.arange(nc) * ng)[:, None, None]).reshape(-1, 2)),
        contact_gap=rep(net.contact_gap), contact_pore_ptr=ci(c_ptr), contact_pores=ci(c_pores),
        contact_pore_shift=ci(c_shift),
    )


def timed(fn, repeat: int):
    wall, cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        wall = min(wall, time.perf_counter() - t)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=7000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--pack", help="packing file instead of generating one")
    ap.add_argument("--tiles", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    from poregas.drainage import drain
    from poregas.network import extract_network
    from poregas.packing import generate_packing, read_packing

    t = time.perf_counter()
    pack = read_packing(args.pack) if args.pack else generate_packing(n=args.n, distribution="mono", seed=args.seed)
    t_pack = time.perf_counter() - t
    t = time.perf_counter()
    net = extract_network(pack)
    t_net = time.perf_counter() - t
    print(f"pack: {pack.n} grains ({t_pack:.1f} s), periodic network: {net.n_pores} pores, {net.n_throats} throats, "
          f"{net.n_contacts} contacts ({t_net:.1f} s); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    probe = drain(net, sources=5, seed=0)
    schedule = np.linspace(probe.curve["curvature"][0], probe.curve["curvature"][-1], 200)
    wall, cpu, res = timed(lambda: drain(net, sources=5, seed=0, schedule=schedule, rings=True), args.repeat)
    print(f"full periodic curve, 200 steps, rings on, all observables: {wall:.3f} s wall, {cpu:.3f} s CPU "
          f"(warm, best of {args.repeat}); threshold C = {res.threshold_curvature:.2f}, Sw_irr = {res.sw_irreducible:.3f}")

    sizes, walls, cpus = [], [], []
    for k in args.tiles:
        big = tile_network(net, k)
        drain(big, sources=5 * k**3, seed=0, schedule=schedule)
        rep = max(1, args.repeat if k <= 2 else 2)
        wall, cpu, r = timed(lambda: drain(big, sources=5 * k**3, seed=0, schedule=schedule), rep)
        sizes.append(big.n_pores)
        walls.append(wall)
        cpus.append(cpu)
        print(f"  tiled {k}x{k}x{k}: {big.n_pores:>9d} pores  {wall:7.3f} s wall  {cpu:7.3f} s CPU   "
              f"threshold C = {r.threshold_curvature:.2f}")
    if len(sizes) >= 2:
        lw = np.polyfit(np.log(sizes), np.log(walls), 1)[0]
        lc = np.polyfit(np.log(sizes), np.log(cpus), 1)[0]
        print(f"scaling slope d log t / d log N: {lw:.2f} (wall), {lc:.2f} (CPU); N log N alone gives "
              f"{1 + 1 / np.log(np.sqrt(sizes[0] * sizes[-1])):.2f} here")


if __name__ == "__main__":
    main()
