"""drain(): exactness against the literal reference, hand-drawn graphs, percolation, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.drainage import DrainageResult, drain
from poregas.drainage.testing import cubic_lattice, lattice_network

from ._reference import reference_drain


def random_network(seed: int, n: int = 40, periodic: bool = True) -> object:
    """An irregular graph: a ring backbone, random chords with random shifts, random contacts."""
    rng = np.random.default_rng(seed)
    conns, shifts = [], []
    for i in range(n):  # backbone: a loop around the cell along x (wraps once when periodic)
        conns.append((i, (i + 1) % n))
        shifts.append((1, 0, 0) if (periodic and i == n - 1) else (0, 0, 0))
    if not periodic:
        conns.pop()
        shifts.pop()
    for _ in range(int(1.2 * n)):
        a, b = rng.integers(0, n, 2)
        if a == b:
            continue
        conns.append((a, b))
        shifts.append(tuple(rng.integers(-1, 2, 3)) if periodic else (0, 0, 0))
    m = len(conns)
    c = rng.uniform(1.0, 8.0, m)
    cps, css = [], []
    for _ in range(n // 2):
        k = int(rng.integers(3, 6))
        ps = rng.choice(n, k, replace=False)
        cps.append([int(p) for p in ps])
        css.append([(0, 0, 0)] + [tuple(int(v) for v in rng.integers(-1, 2, 3)) if periodic else (0, 0, 0)
                                  for _ in range(k - 1)])
    faces = {}
    if not periodic:
        faces = {"x-": np.arange(n) < 3, "x+": np.arange(n) >= n - 3}
    return lattice_network(np.array(conns), np.array(shifts), c, n_pores=n, periodic=periodic,
                           contact_pores=cps, contact_shifts=css, pore_faces=faces,
                           pore_volume=rng.uniform(0.5, 1.5, n))


def _compare(net, res, schedule, sources, rings, outlet=None):
    ref_d, ref_c = reference_drain(net, sources, schedule, rings=rings, outlet=outlet)
    for s in range(len(schedule)):
        np.testing.assert_array_equal(res.drained_at(s), ref_d[s], err_msg=f"drained set differs at step {s}")
        np.testing.assert_array_equal(res.connected_until > s, ref_c[s], err_msg=f"connected water differs at step {s}")


@pytest.mark.parametrize("rings", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_periodic_random_graphs_match_literal_reference_at_every_step(seed, rings, seed_shift):
    seed += seed_shift
    net = random_network(seed, n=36)
    schedule = np.arange(0.5, 8.6, 0.7)
    res = drain(net, sources=2, seed=seed, schedule=schedule, rings=rings)
    _compare(net, res, schedule, res.sources, rings)


@pytest.mark.parametrize("rings", [True, False])
@pytest.mark.parametrize("seed", range(3))
def test_cubic_torus_matches_literal_reference_at_every_step(seed, rings, seed_shift):
    seed += seed_shift
    net = cubic_lattice(4, seed=seed)
    schedule = np.linspace(1.0, 10.0, 13)
    res = drain(net, sources=3, seed=seed, schedule=schedule, rings=rings)
    _compare(net, res, schedule, res.sources, rings)


@pytest.mark.parametrize("seed", range(4))
def test_finite_network_matches_literal_reference_with_outlet_escape(seed, seed_shift):
    net = random_network(seed + seed_shift, n=36, periodic=False)
    schedule = np.arange(0.5, 8.6, 0.9)
    res = drain(net, schedule=schedule, inlet="x-", outlet="x+", rings=bool(seed % 2))
    outlet = net.pore_faces["x+"] & ~np.isin(np.arange(net.n_pores), res.sources)
    _compare(net, res, schedule, res.sources, bool(seed % 2), outlet=outlet)


def test_infinitesimal_steps_equal_reference_at_every_throat_curvature(seed):
    net = random_network(seed(11), n=30)
    res = drain(net, sources=[0], dc=0)
    fine = np.unique(net.throat_c_crit)
    ref_d, _ = reference_drain(net, [0], fine, rings=True)
    # the curvature at which each pore drains in the reference's finest schedule
    first = np.full(net.n_pores, np.inf)
    for s in range(len(fine) - 1, -1, -1):
        first[ref_d[s]] = fine[s]
    first[0] = -np.inf
    np.testing.assert_array_equal(res.invasion_curvature, first)
    # dc = 0 has one row per distinct drainage curvature
    np.testing.assert_array_equal(res.curve["curvature"], np.unique(first[np.isfinite(first)]))


def test_two_pore_loop_with_shift_wraps_and_its_last_pore_is_trapped():
    # pore 2 is the source; 0 and 1 form a loop 0-1-0 of net shift +x; 0 is reached first
    conns = [(0, 1), (0, 1), (2, 0)]
    shift = [(0, 0, 0), (1, 0, 0), (0, 0, 0)]
    net = lattice_network(conns, shift, [3.0, 5.0, 2.0], n_pores=3)
    res = drain(net, sources=[2], schedule=[1.0, 2.5, 4.0, 6.0], rings=False)
    np.testing.assert_array_equal(res.drain_step, [1, 4, -1])
    assert res.trapped.tolist() == [False, True, False]
    assert res.invasion_curvature[0] == 2.0 and np.isinf(res.invasion_curvature[1])


def test_self_loop_with_shift_lets_its_pore_drain():
    net = lattice_network([(0, 1), (1, 1)], [(0, 0, 0), (0, 0, 1)], [2.0, 9.0], n_pores=2)
    res = drain(net, sources=[0], schedule=[1.0, 3.0], rings=False)
    np.testing.assert_array_equal(res.drain_step, [-1, 1])


def test_partial_ring_connects_water_that_throats_alone_would_trap():
    # loop P=1, Q=2 (wraps); A=3 hangs off the source S=0; a contact surrounds S, A and P
    conns = [(1, 2), (1, 2), (0, 3), (0, 1)]
    shift = [(0, 0, 0), (0, 1, 0), (0, 0, 0), (0, 0, 0)]
    c = [9.0, 9.0, 2.0, 8.0]
    kw = {"n_pores": 4, "contact_pores": [[0, 3, 1]]}
    net = lattice_network(conns, shift, c, **kw)
    with_rings = drain(net, sources=[0], schedule=[1.0, 3.0], rings=True)
    throats_only = drain(net, sources=[0], schedule=[1.0, 3.0], rings=False)
    assert with_rings.drain_step[3] == 1
    assert throats_only.drain_step[3] == 2 and throats_only.trapped[3]


def test_tree_without_wrapping_cluster_is_refused():
    net = lattice_network([(0, 1), (1, 2), (1, 3)], np.zeros((3, 3)), [2.0, 3.0, 4.0], n_pores=4)
    with pytest.raises(ValueError, match="no wetting cluster wraps"):
        drain(net, sources=[0])


def test_bad_input_gives_clear_errors():
    net = cubic_lattice(3, seed=0)
    with pytest.raises(ValueError, match="sources"):
        drain(net, sources=0)
    with pytest.raises(ValueError, match="sources is empty"):
        drain(net, sources=[])
    with pytest.raises(ValueError, match="strictly increasing"):
        drain(net, schedule=[1.0, 3.0, 2.0])
    with pytest.raises(ValueError, match="periodic"):
        drain(net, inlet="x-")
    bad = cubic_lattice(3, seed=0)
    bad.throat_r_inscribed[5] = np.nan
    with pytest.raises(ValueError, match="throat_r_inscribed is NaN .* throat 5"):
        drain(bad)
    with pytest.raises(ValueError, match="outlet must be one of"):
        drain(cubic_lattice(3, seed=0, periodic=False), outlet="w+")


def test_sc_lattice_drains_at_the_bond_percolation_threshold(seed):
    # uniform C_crit on [1, 10]: bond percolation of the simple-cubic lattice, p_c = 0.2488 -> C = 1 + 9 p_c = 3.24.
    # One 24^3 torus (60 runs: 20 lattices x 3 source sets, dc = 0.05) gives threshold 3.290 +- 0.077
    # (mean +- sd), open fraction 0.2544 +- 0.0084, wrap 3.289 +- 0.073: the curvature read on the
    # schedule's grid and the finite cell put it 0.05 above p_c. The mean of 8 lattices has standard
    # errors 0.027, 0.0030 and 0.026; each tolerance is that offset + 4 standard errors.
    runs = [drain(cubic_lattice(24, seed=seed(3 + k), rings=False), sources=5, seed=seed(1 + k), dc=0.05, rings=False)
            for k in range(8)]
    mean = {key: np.mean([getattr(r, key) for r in runs])
            for key in ("threshold_curvature", "throats_open_at_threshold", "wrap_curvature")}
    assert abs(mean["threshold_curvature"] - 3.24) < 0.16
    assert abs(mean["throats_open_at_threshold"] - 0.2488) < 0.02
    # gas first wraps the torus at the threshold too
    assert abs(mean["wrap_curvature"] - 3.24) < 0.16


def test_result_round_trips_through_save_and_load(tmp_path):
    res = drain(cubic_lattice(4, seed=2), sources=2, dc=0.5)
    path = res.save(tmp_path / "res.npz")
    back = DrainageResult.load(path)
    assert back.summary() == res.summary()
    for k, v in res.curve.items():
        np.testing.assert_array_equal(back.curve[k], v)
    np.testing.assert_array_equal(back.drain_step, res.drain_step)


@pytest.mark.parametrize("seed", range(40))  # 4 s for all 40: the reference drainage runs by default
def test_many_random_graphs_match_literal_reference(seed, seed_shift):
    seed += seed_shift
    periodic = seed % 3 != 0
    net = random_network(100 + seed, n=48, periodic=periodic)
    schedule = np.sort(np.random.default_rng(seed).uniform(0.5, 8.5, 9))
    rings = seed % 2 == 0
    if periodic:
        res = drain(net, sources=1 + seed % 3, seed=seed, schedule=schedule, rings=rings)
        _compare(net, res, schedule, res.sources, rings)
    else:
        res = drain(net, schedule=schedule, rings=rings)
        outlet = net.pore_faces["x+"] & ~np.isin(np.arange(net.n_pores), res.sources)
        _compare(net, res, schedule, res.sources, rings, outlet=outlet)


def test_result_does_not_depend_on_pore_numbering(seed):
    import dataclasses

    net = cubic_lattice(7, seed=seed(5))
    perm = np.random.default_rng(seed(0)).permutation(net.n_pores)
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    kw = {f.name: getattr(net, f.name) for f in dataclasses.fields(net)}
    for k in ("pore_coords", "pore_grains", "pore_volume", "pore_r_inscribed"):
        kw[k] = kw[k][perm]
    kw["throat_conns"] = inv[net.throat_conns]
    kw["contact_pores"] = inv[net.contact_pores]
    renumbered = type(net)(**kw)
    a = drain(net, sources=[3, 50], dc=0.25)
    b = drain(renumbered, sources=inv[[3, 50]], dc=0.25)
    np.testing.assert_array_equal(a.drain_step, b.drain_step[inv])
    np.testing.assert_array_equal(a.connected_until, b.connected_until[inv])
    np.testing.assert_allclose(a.curve["sw"], b.curve["sw"], rtol=1e-12)


def test_irreducible_saturation_is_reported_in_pores_and_with_rings_at_a_stated_curvature():
    from poregas.analysis import ring_water

    net = cubic_lattice(6, seed=3)
    res = drain(net, sources=2, seed=0, dc=0.1)
    wet = res.drain_step >= res.n_steps
    assert res.sw_irreducible_pores == pytest.approx(net.pore_volume[wet].sum() / net.pore_volume.sum(), rel=1e-14)
    assert res.c_irreducible == 15.0  # the default, past the end of drainage (here C < 10)
    ring = ring_water(net, np.array([15.0]), np.where(wet, 1, 0), np.zeros(net.n_pores, np.int64))["volume"][0]
    assert res.sw_irreducible_with_rings == pytest.approx(res.sw_irreducible_pores + ring / net.pore_volume.sum(),
                                                          rel=1e-14)
    assert res.sw_irreducible == res.sw_irreducible_with_rings  # the contract's name is the alias
    # independent of where the schedule ends; equal to the curve when the schedule ends at c_irreducible
    longer = drain(net, sources=2, seed=0, schedule=np.append(res.curve["curvature"], 15.0))
    assert longer.sw_irreducible_with_rings == res.sw_irreducible_with_rings
    ring_sw = res.sw_irreducible_with_rings - res.sw_irreducible_pores  # the curve interpolates the rings:
    assert longer.curve["sw"][-1] == pytest.approx(res.sw_irreducible_with_rings, abs=2e-4 * ring_sw)  # 2e-4
    # rings shrink as the stated curvature rises, towards the pore water alone
    at = [drain(net, sources=2, seed=0, dc=0.1, c_irreducible=c).sw_irreducible_with_rings for c in (10, 15, 20, 1e4)]
    assert at[0] > at[1] > at[2] > at[3] > res.sw_irreducible_pores
    assert at[3] == pytest.approx(res.sw_irreducible_pores, abs=1e-5)
    summary = res.summary()
    for key in ("sw_irreducible", "sw_irreducible_pores", "sw_irreducible_with_rings", "c_irreducible"):
        assert summary[key] == getattr(res, key)


def test_pores_draining_past_c_irreducible_are_warned_about():
    net = cubic_lattice(6, seed=3)
    with pytest.warns(UserWarning, match=r"pores drain up to C = [\d.]+, past c_irreducible = 2"):
        res = drain(net, sources=2, seed=0, dc=0.1, c_irreducible=2.0)
    assert res.sw_irreducible_with_rings >= res.sw_irreducible_pores


@pytest.mark.parametrize("periodic", [True, False])
def test_invade_and_trap_is_the_core_drain_reports(periodic):
    from poregas.drainage import invade_and_trap

    net = cubic_lattice(5, seed=4, periodic=periodic)
    kw = {"sources": 2, "seed": 0} if periodic else {"inlet": "x-", "outlet": "x+"}
    res = drain(net, dc=0.1, **kw)
    source = np.zeros(net.n_pores, bool)
    source[res.sources] = True
    outlet = np.zeros(net.n_pores, bool) if periodic else np.asarray(net.pore_faces["x+"], bool) & ~source
    inv = invade_and_trap(net, source, outlet, True)
    assert inv.initial and np.array_equal(np.sort(np.concatenate([inv.order, res.sources])), np.arange(net.n_pores))
    trapped = np.zeros(net.n_pores, bool)
    trapped[inv.order[~inv.escapes]] = True
    assert np.array_equal(trapped, res.trapped)
    drained = inv.order[inv.escapes]
    assert np.array_equal(inv.c_inv[drained], res.invasion_curvature[drained])
