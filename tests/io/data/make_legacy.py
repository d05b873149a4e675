"""Make the result files of poregas before result files: ``legacy_*.npz`` for tests/io/test_results.py.

Run with the poregas of commit a20bba4 (the last before result files)::

    git worktree add /tmp/wt-table a20bba4
    PYTHONPATH=/tmp/wt-table/src python tests/io/data/make_legacy.py tests/io/data
"""
import sys
from pathlib import Path

import numpy as np

import poregas
from poregas.drainage import drain
from poregas.levelset import run_pqs
from poregas.levelset.geometries import gap2d
from poregas.network import extract_network
from poregas.packing import generate_packing, write_packing


def main() -> None:
    out = Path(sys.argv[1])
    assert "wt-table" in poregas.__file__, f"run with the old poregas on PYTHONPATH, not {poregas.__file__}"
    pack = generate_packing(n=40, dim=3, seed=7)
    write_packing(out / "legacy_packing.npz", pack)
    net = extract_network(pack)
    net.save(out / "legacy_network.npz")
    fin = extract_network(pack, sub_box=tuple(np.ravel([[0.25 * L, 0.75 * L] for L in pack.box.lengths])))
    fin.save(out / "legacy_network_finite.npz")
    res = drain(net, sources=2, seed=0, dc=0.1)
    res.save(out / "legacy_drainage.npz")
    geo = gap2d(0.5, 1.0, dx=0.0625)
    pqs = run_pqs(geo.psi, geo.grid, curvature_start=3.4, dkappa=0.1, kappa_min=1.6, snapshot_every=4, max_steps=400,
                  **geo.pqs_kwargs())
    pqs.save(out / "legacy_pqs.npz")
    # the values the test compares against, written with HEAD's own objects
    np.savez(out / "legacy_expected.npz",
             pack_centers=pack.centers, pack_box=pack.box.lengths, net_throat_c_crit=net.throat_c_crit,
             net_n_pores=net.n_pores, fin_n_pores=fin.n_pores, fin_faces=np.array(sorted(fin.pore_faces)),
             res_sw=res.curve["sw"], res_regime=res.curve["regime"], res_sw_irreducible=res.sw_irreducible,
             res_wrap=res.wrap_curvature, pqs_sw=pqs.curve["sw"], pqs_event=np.asarray(pqs.curve["event"]).astype(str),
             pqs_converged=pqs.curve["converged"], pqs_phi=pqs.phi, pqs_entry=pqs.entry_curvature,
             pqs_snapshot_steps=np.array(sorted(pqs.snapshots)))
    print(pack, net, fin, res.n_steps, pqs.n_steps, pqs.entry_curvature, sorted(pqs.snapshots))


if __name__ == "__main__":
    main()
