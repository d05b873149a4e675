"""Tests of the threaded FIRE kernels (poregas.packing._kernels_fire) against the serial ones.

The threaded build must give the serial build's pairs in the same order (exact);
with one force array the threaded minimisation must give the serial one's bytes,
with two the same forces to round-off; and any thread count the same bytes. Systems
are a few thousand grains (one block of ``BLOCK``: the blocks' order is what the
10^5-grain benchmark runs check, ``benchmarks/bench_packing.py --scaling --threads``).
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from poregas.packing import _kernels as K
from poregas.packing import _kernels_fire as KF
from poregas.packing import generate as G
from poregas.packing import jamming as J
from poregas.packing.box import Box


def _grains(rng, n: int, dim: int, spread: float, phi: float):
    r = rng.lognormal(0.0, spread, n) if spread > 0 else np.ones(n)
    r /= r.mean()
    vol = (4.0 / 3.0 * np.pi * r**3).sum() if dim == 3 else (np.pi * r**2).sum()
    edge = (vol / phi) ** (1.0 / dim)
    return rng.random((n, dim)) * edge, r, np.full(dim, edge)


@pytest.mark.parametrize(("dim", "spread", "walls"), [(3, 0.0, False), (3, 0.3, True), (2, 0.2, False)])
def test_threaded_build_lists_the_serial_pairs_in_the_serial_order(dim, spread, walls, seed):
    rng = np.random.default_rng(seed(51 + dim))
    x, r, edge = _grains(rng, 3000, dim, spread, 0.6)
    periodic = np.ones(dim, bool)
    periodic[0] = not walls
    lengths, origin = edge.copy(), np.zeros(dim)
    pi, pj = K.new_pair_arrays(x.shape[0], dim)
    m = K.build_pairs(x, r, 0.4, lengths, periodic, origin, pi, pj)
    qi, qj = K.new_pair_arrays(x.shape[0], dim)
    scratch, counts = np.empty(3000, np.int64), np.empty(3000, np.int64)  # one slot a grain: too small
    got, need = KF.build_pairs_threaded(x, r, 0.4, lengths, periodic, origin, qi, qj, scratch, counts)
    assert need > 0 and got == 0
    scratch = KF.grow_scratch(3000, need)
    got, need = KF.build_pairs_threaded(x, r, 0.4, lengths, periodic, origin, qi, qj, scratch, counts)
    assert need == 0 and got == m > x.shape[0]
    assert np.array_equal(pi[:m], qi[:m]) and np.array_equal(pj[:m], qj[:m])


def _minimise(x, r, edge, kernel, nf=1, inv_mass=None):
    dim = x.shape[1]
    lengths, periodic, origin = Box(edge, periodic=True).kernel_form()
    x, v = x.copy(), np.zeros_like(x)
    state = np.array([J.DT0, K.ALPHA0, 0.0, 10.0 * J.DT0])
    pi, pj = K.new_pair_arrays(x.shape[0], dim)
    w = np.ones(r.size) if inv_mass is None else inv_mass
    args = (x, v, state, r, w, lengths, periodic, origin, 0.3, 5000, 1e-14, 3e-2, pi, pj)
    if kernel == "serial":
        out = K.fire_minimize(*args)
    else:
        scratch, counts, _ = KF.workspace(x.shape[0], dim)
        out = KF.fire_minimize(*args, scratch, counts, np.empty((nf, x.shape[0], dim)))
    return out, x


def test_threaded_fire_with_one_force_array_gives_the_serial_bytes(seed):
    rng = np.random.default_rng(seed(61))
    x, r, edge = _grains(rng, 2000, 3, 0.2, 0.75)
    serial, xs = _minimise(x, r, edge, "serial")
    threaded, xt = _minimise(x, r, edge, "threaded")
    assert serial[0] == K.JAMMED and serial[1] > 50
    assert serial == threaded and np.array_equal(xs, xt)


def test_a_jammed_stop_has_the_inertia_weighted_rms_force_below_the_tolerance_in_both_kernels(seed):
    # the stopping test weights each grain's |F|^2 by its inverse inertia (the generator's 1 / max(1, r^2))
    rng = np.random.default_rng(seed(63))
    x, r, edge = _grains(rng, 2000, 3, 0.4, 0.75)
    w = 1.0 / np.maximum(1.0, r**2)
    (status, steps, _u, nco, mean_ov, m), xs = _minimise(x, r, edge, "serial", inv_mass=w)
    threaded, xt = _minimise(x, r, edge, "threaded", inv_mass=w)
    assert status == K.JAMMED and steps > 50 and threaded == (status, steps, _u, nco, mean_ov, m)
    assert np.array_equal(xs, xt)
    lengths, periodic, origin = Box(edge, periodic=True).kernel_form()
    pi, pj = K.new_pair_arrays(2000, 3)
    m = K.build_pairs(xs, r, 0.3, lengths, periodic, origin, pi, pj)
    f = np.zeros_like(xs)
    _, nco2, sov = K.forces(xs, r, lengths, periodic, pi, pj, m, f)
    assert nco2 == nco and sov / nco == pytest.approx(mean_ov, rel=1e-12)
    assert np.sqrt(((f * f).sum(axis=1) * w).sum() / 2000) < 3e-2 * mean_ov


def test_two_force_arrays_give_the_serial_forces_to_round_off(seed):
    # the split sums differ from the serial ones in the last bits only
    rng = np.random.default_rng(seed(62))
    x, r, edge = _grains(rng, 2000, 3, 0.0, 0.75)
    lengths, periodic, origin = Box(edge, periodic=True).kernel_form()
    pi, pj = K.new_pair_arrays(2000, 3)
    m = K.build_pairs(x, r, 0.3, lengths, periodic, origin, pi, pj)
    f = np.zeros_like(x)
    u, nco, sov = K.forces(x, r, lengths, periodic, pi, pj, m, f)
    fb = np.empty((2, 2000, 3))
    u2, nco2, sov2 = KF.forces_split(x, r, lengths, periodic, pi, pj, m, fb)
    w = rng.uniform(0.2, 1.0, 2000)
    pw, vv, ff, fm = KF.sum_power(fb, np.ones_like(x), w)
    assert nco2 == nco > 2000
    assert u2 == pytest.approx(u, rel=1e-13) and sov2 == pytest.approx(sov, rel=1e-13)
    np.testing.assert_allclose(fb[0], f, rtol=0, atol=1e-13)
    assert ff == pytest.approx((f * f).sum(), rel=1e-12) and pw == pytest.approx(f.sum(), rel=1e-9, abs=1e-9)
    assert vv == 6000.0
    assert fm == pytest.approx(((f * f).sum(axis=1) * w).sum(), rel=1e-12)


def test_threaded_packs_do_not_depend_on_the_number_of_threads(seed, monkeypatch):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    monkeypatch.setattr(KF, "SPLIT_FROM", 100)  # the two-array path at a test's size
    before = numba.get_num_threads()
    packs = []
    try:
        for t in (1, 2):
            numba.set_num_threads(t)
            packs.append(G.generate_packing(800, distribution="normal", std=0.5, seed=seed(63)))
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(packs[0].centers, packs[1].centers)
    assert np.array_equal(packs[0].box.lengths, packs[1].box.lengths)


def test_a_capped_step_moves_no_grain_further_than_the_cap_and_the_rest_as_uncapped(seed):
    rng = np.random.default_rng(seed(64))
    n, dim, dt, cap = 3000, 3, 0.1, 0.02
    x0 = rng.random((n, dim)) * 20.0
    v0, f = rng.normal(size=(n, dim)) * 0.1, rng.normal(size=(n, dim))
    lengths, periodic, _ = Box(np.full(dim, 20.0), periodic=True).kernel_form()
    inv_mass = np.ones(n)
    free = (x0.copy(), v0.copy())
    KF.step(free[0], free[1], f, x0, inv_mass, dt, 0.9, 0.05, lengths, periodic, np.inf)
    capped = (x0.copy(), v0.copy())
    moved2 = KF.step(capped[0], capped[1], f, x0, inv_mass, dt, 0.9, 0.05, lengths, periodic, cap)
    step_free = np.linalg.norm(free[0] - x0, axis=1)
    step_capped = np.linalg.norm(capped[0] - x0, axis=1)
    over = step_free > cap
    assert 0 < over.sum() < n  # both kinds of grain are present
    assert np.sqrt(moved2) == pytest.approx(cap, rel=1e-12) and step_capped.max() <= cap * (1 + 1e-12)
    np.testing.assert_allclose(step_capped[over], cap, rtol=1e-12)
    assert np.array_equal(capped[0][~over], free[0][~over]) and np.array_equal(capped[1][~over], free[1][~over])
    # a capped grain keeps its direction: velocity scaled by cap / (dt |v|)
    q = cap / (dt * np.linalg.norm(free[1][over], axis=1))
    np.testing.assert_allclose(capped[1][over], free[1][over] * q[:, None], rtol=1e-12)


@pytest.mark.slow  # 16 packs of 3,000 grains
@pytest.mark.parametrize(("kw", "limit"), [({}, 0.37), ({"distribution": "normal", "std": 0.5}, 0.34)])
def test_the_threaded_walk_packs_as_dense_as_the_serial_one(kw, limit, seed, monkeypatch):
    # the threaded path (stage-0 cap, re-sorts between chunks) against the serial kernels on the same grains
    # and starts: over 4 seeds the mean porosity within 0.002 (about 2 standard errors of a 3,000-grain
    # pack's spread, 0.001-0.002) and every pack overlap-free and below the porosity bound
    serial = [G.generate_packing(3000, seed=seed(70 + k), **kw) for k in range(4)]
    monkeypatch.setattr(KF, "SPLIT_FROM", 100)
    threaded = [G.generate_packing(3000, seed=seed(70 + k), **kw) for k in range(4)]
    a, b = np.array([p.porosity for p in serial]), np.array([p.porosity for p in threaded])
    assert abs(a.mean() - b.mean()) < 2e-3
    assert all(p.max_overlap < 1e-9 and p.porosity < limit for p in threaded)
