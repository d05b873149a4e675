"""Side by side: OpenPNM 3 ``InvasionPercolation`` + ``apply_trapping`` vs ``poregas.drainage.drain``.

Same finite network (a sub-box of a periodic pack, handed to OpenPNM as the
file ``poregas network --openpnm`` writes, :func:`poregas.io.write_openpnm`,
and loaded with OpenPNM's own ``Network`` + ``update``), throat-only
connectivity, inlet face ``x-``,
outlet face ``x+``. Checks that both find the same trapped pores and times
both warm (best of several runs).

OpenPNM treats outlet pores as the water reservoir during its trapping pass
(their invasion sequence is set after every other pore). To pose the same
problem to both codes, the throats into outlet pores get a critical curvature
above every other throat, so outlet pores are invaded last in both. The one
remaining difference is by design: a dead-end pore reachable only through an
outlet pore is invaded through that outlet pore by OpenPNM while OpenPNM still
counts the outlet pore as water reservoir; here an invaded outlet pore holds
gas, so the dead end's water is trapped (the script reports those pores).

OpenPNM is an optional benchmark dependency (about 1.5 GB installed)::

    pip install openpnm
    python benchmarks/bench_openpnm.py [--n 7000] [--seed 1] [--pack FILE]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np


def neighbours(conns: np.ndarray, p: int) -> np.ndarray:
    """The pores sharing a throat with pore ``p`` (``conns`` the throats' pore pairs)."""
    rows = conns[(conns == p).any(axis=1)]
    return rows[rows != p]


def best_of(fn, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=7000, help="grains of the generated periodic pack (default 7000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--pack", help="use this packing file instead of generating one")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    import openpnm as op

    from poregas.drainage import drain
    from poregas.drainage import quasistatic as Q
    from poregas.io import write_openpnm
    from poregas.network import extract_network
    from poregas.packing import generate_packing, read_packing

    pack = read_packing(args.pack) if args.pack else generate_packing(n=args.n, distribution="mono", seed=args.seed)
    L = pack.box.lengths
    net = extract_network(pack, sub_box=(0, L[0], 0, L[1], 0, L[2]))
    outlet = net.pore_faces["x+"]
    inlet = net.pore_faces["x-"] & ~outlet
    c = np.array(net.throat_c_crit, dtype=float)
    finite_c = c[np.isfinite(c)]
    c_top = finite_c.max() + 1.0
    c[~np.isfinite(c)] = c_top + 1.0  # closed faces: invaded last of all (OpenPNM needs finite pressures)
    into_outlet = outlet[net.throat_conns].any(axis=1)
    c[into_outlet] = c_top + 0.5 + 1e-9 * np.arange(into_outlet.sum())
    net.throat_c_crit = c
    print(f"finite network: {net.n_pores} pores, {net.n_throats} throats, inlet {inlet.sum()}, outlet {outlet.sum()}")

    # ---- OpenPNM, from the file poregas writes
    with tempfile.TemporaryDirectory() as tmp:
        d = dict(np.load(write_openpnm(Path(tmp) / "openpnm.npz", net, inlet="x-", outlet="x+")))
    pn = op.network.Network(conns=d["throat.conns"], coords=d["pore.coords"])
    pn.update(d)
    phase = op.phase.Phase(network=pn)
    phase["throat.entry_pressure"] = c

    def run_openpnm():
        ip = op.algorithms.InvasionPercolation(network=pn, phase=phase)
        ip.set_inlet_BC(pores=np.flatnonzero(inlet))
        t0 = time.perf_counter()
        ip.run()
        t1 = time.perf_counter()
        ip.set_outlet_BC(pores=np.flatnonzero(outlet))
        ip.apply_trapping()
        t2 = time.perf_counter()
        return ip, t1 - t0, t2 - t1

    run_openpnm()  # warm the numba kernels
    runs = [run_openpnm() for _ in range(args.repeat)]
    ip = runs[-1][0]
    t_run = min(r[1] for r in runs)
    t_trap = min(r[2] for r in runs)
    op_trapped = np.asarray(ip["pore.trapped"], bool)

    # ---- poregas: the trapping core (invasion order + reverse union-find, the graph build included), and drain()
    is_src = inlet.copy()
    outlet_flag = outlet & ~is_src

    def core():
        return Q.invade_and_trap(net, is_src, outlet_flag, False)

    core()
    t_core, inv = best_of(core, args.repeat)
    core_trapped = np.zeros(net.n_pores, bool)
    core_trapped[inv.order[~inv.escapes]] = True
    schedule = np.append(np.arange(np.floor(finite_c.min()), c_top, 0.05), [c_top + 0.75, c_top + 2.0])
    drain(net, inlet="x-", outlet="x+", rings=False, schedule=schedule)
    t_full, res = best_of(lambda: drain(net, inlet="x-", outlet="x+", rings=False, schedule=schedule), args.repeat)
    if not np.array_equal(core_trapped, res.trapped):
        raise SystemExit("bench_openpnm: the trapping core and drain() disagree")

    ours = res.trapped
    compare = ~inlet
    same = np.array_equal(ours[compare], op_trapped[compare])
    differ = np.flatnonzero(compare & (ours != op_trapped))
    # pores whose every neighbour is an outlet pore: OpenPNM lets gas reach them through an outlet pore while
    # still counting that outlet pore as the water reservoir; here an invaded outlet pore holds gas
    conns = np.asarray(net.throat_conns)
    behind_outlet = [p for p in differ if np.all(outlet[neighbours(conns, p)])]
    print(f"trapped pores: poregas {ours[compare].sum()}, OpenPNM {op_trapped[compare].sum()}, "
          f"identical sets: {same} (differ at {differ.size} pores, {len(behind_outlet)} of them reachable only "
          f"through outlet pores; identical elsewhere: {differ.size == len(behind_outlet)})")
    print(f"OpenPNM 3.{op.__version__.split('.', 1)[1]}: InvasionPercolation.run {t_run:.4f} s + apply_trapping "
          f"{t_trap:.4f} s = {t_run + t_trap:.4f} s (warm, best of {args.repeat})")
    print(f"poregas: invasion + trapping (invade_and_trap, graph build included) {t_core:.4f} s; full drain() with "
          f"{schedule.size} steps and all observables {t_full:.4f} s (warm, best of {args.repeat})")


if __name__ == "__main__":
    main()
