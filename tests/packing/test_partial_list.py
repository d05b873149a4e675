"""The threaded FIRE's partial pair-list updates (``_kernels_fire.update_list``) are exact.

At every force evaluation of a walk far above jamming (rattlers running at the
move cap, the fast grains re-scanned, full builds only when too many), every
overlapping pair must be in the main list or among the extra pairs, against an
all-pairs search; a Python copy of the kernel's loop gives the kernel's bytes, so
the check is of the kernel's own lists; and the same bytes on 1 and 2 threads.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from numba import njit

from poregas.packing import _kernels as K
from poregas.packing import _kernels_fire as KF
from poregas.packing.box import Box


@njit(cache=True)
def _missing_overlaps(x, r, lengths, pi, pj, m, ei, ej, ne):
    """(overlapping pairs not listed, overlapping pairs) by an all-pairs search of a periodic box. O(n^2)."""
    n, d = x.shape
    listed = np.zeros((n, n), np.bool_)
    for p in range(m):
        listed[pi[p], pj[p]] = listed[pj[p], pi[p]] = True
    for p in range(ne):
        listed[ei[p], ej[p]] = listed[ej[p], ei[p]] = True
    missing = 0
    overlapping = 0
    for i in range(n):
        for j in range(i + 1, n):
            s = 0.0
            for k in range(d):
                t = x[j, k] - x[i, k]
                t -= lengths[k] * np.rint(t / lengths[k])
                s += t * t
            if s < (r[i] + r[j]) ** 2:
                overlapping += 1
                missing += not listed[i, j]
    return missing, overlapping


def _start(seed: int, n: int = 1500, phi: float = 0.8):
    rng = np.random.default_rng(seed)
    r = np.clip(rng.normal(1.0, 0.5, n), 0.05, None)
    r /= r.mean()
    edge = ((4.0 / 3.0 * np.pi * r**3).sum() / phi) ** (1.0 / 3.0)
    return rng.random((n, 3)) * edge, r, edge


def _walk(x, r, edge, steps, fraction, check=False):
    """The loop of ``KF.fire_minimize`` in Python over its kernels; returns the grains' positions and the
    largest number of overlapping pairs missing from the lists at any force evaluation (``check``)."""
    n = x.shape[0]
    lengths, periodic, origin = Box(np.full(3, edge), periodic=True).kernel_form()
    skin, cap, f_tol, inv_mass = 0.6, 0.02, 1.5e-2, 1.0 / np.maximum(1.0, r**2)
    pi, pj = K.new_pair_arrays(n, 3)
    scratch, counts, _ = KF.workspace(n, 3)
    fb, fw = np.empty((2, n, 3)), KF.fast_workspace(n, fraction)
    v, x0 = np.zeros_like(x), x.copy()
    dt, alpha, npos = 0.05, K.ALPHA0, 0
    m, need, grid = KF.full_build(x, x0, r, skin, lengths, periodic, origin, pi, pj, scratch, counts, fw)
    assert need == 0 and 0 < m <= pi.size
    u, nco, sov = KF.forces_split(x, r, lengths, periodic, pi, pj, m, fb)
    worst, with_extras = 0, 0
    for _ in range(steps):
        if check:
            worst = max(worst, _missing_overlaps(x, r, lengths, pi, pj, m, fw[3], fw[4], fw[8][1])[0])
        pw, vv, ff, fm = KF.sum_power(fb, v, inv_mass)
        if np.sqrt(fm / n) < f_tol * sov / nco:
            break
        a1, c, dt, alpha, npos = K.fire_mix(pw, vv, ff, dt, alpha, npos, 0.5)
        moved = KF.step(x, v, fb[0], x0, inv_mass, dt, a1, c, lengths, periodic, cap)
        ok = moved <= 0.25 * skin * skin
        if not ok and not KF.update_list(x, x0, r, r.max(), skin, lengths, periodic, origin, grid, pj, fw[7], fw):
            K.wrap(x, lengths, periodic, origin)
            m, need, grid = KF.full_build(x, x0, r, skin, lengths, periodic, origin, pi, pj, scratch, counts, fw)
            assert need == 0 and 0 < m <= pi.size
        u, nco, sov = KF.forces_split(x, r, lengths, periodic, pi, pj, m, fb)
        if fw[8][1] > 0:
            with_extras += 1
            du, dn, ds = KF.extra_forces(x, r, lengths, periodic, fw, fb[0])
            u, nco, sov = u + du, nco + dn, sov + ds
    K.wrap(x, lengths, periodic, origin)
    return x, worst, fw[8], with_extras


def test_every_overlapping_pair_is_listed_at_every_step_of_a_walk_with_fast_grains(seed):
    x, r, edge = _start(seed(81))
    _, worst, meta, with_extras = _walk(x, r, edge, 400, 0.05, check=True)
    full_only = _walk(*_start(seed(81)), 400, 0.0)[2]
    assert worst == 0
    # the partial updates ran (grains re-scanned, extra pairs in the force sweep) and saved full builds
    assert meta[3] > 0 and with_extras > 50 and meta[2] < full_only[2]


def test_the_python_loop_is_the_kernel(seed):
    x, r, edge = _start(seed(82))
    n = x.shape[0]
    lengths, periodic, origin = Box(np.full(3, edge), periodic=True).kernel_form()
    pi, pj = K.new_pair_arrays(n, 3)
    scratch, counts, _ = KF.workspace(n, 3)
    fw = KF.fast_workspace(n, 0.05)
    xk, v, state = x.copy(), np.zeros_like(x), np.array([0.05, K.ALPHA0, 0.0, 0.5])
    inv_mass = 1.0 / np.maximum(1.0, r**2)
    args = (xk, v, state, r, inv_mass, lengths, periodic, origin, 0.6, 300, 1e-14, 1.5e-2)
    out = KF.fire_minimize(*args, pi, pj, scratch, counts, np.empty((2, n, 3)), fw, 0.02)
    assert out[0] == K.MAX_STEPS and out[1] == 300
    xp, _, meta, _ = _walk(x.copy(), r, edge, 300, 0.05)
    assert np.array_equal(xk, xp) and np.array_equal(fw[8][2:], meta[2:])


@pytest.mark.slow  # two stage-0 chunks of 20,000 grains (~10 s)
def test_the_partial_updates_give_the_same_bytes_on_one_and_two_threads(seed):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    x, r, edge = _start(seed(83), n=KF.SPLIT_FROM)
    n = x.shape[0]
    lengths, periodic, origin = Box(np.full(3, edge), periodic=True).kernel_form()
    before, runs = numba.get_num_threads(), []
    try:
        for t in (1, 2):
            numba.set_num_threads(t)
            pi, pj = K.new_pair_arrays(n, 3)
            scratch, counts, fb = KF.workspace(n, 3)
            fw = KF.fast_workspace(n, 0.01)
            xk, v, state = x.copy(), np.zeros_like(x), np.array([0.05, K.ALPHA0, 0.0, 0.5])
            args = (xk, v, state, r, 1.0 / np.maximum(1.0, r**2), lengths, periodic, origin, 0.6, 400, 1e-14, 1.5e-2)
            out = KF.fire_minimize(*args, pi, pj, scratch, counts, fb, fw, 0.02)
            runs.append((out, xk, fw[8].copy()))
    finally:
        numba.set_num_threads(before)
    assert runs[0][2][3] > 0  # fast grains were re-scanned
    assert runs[0][0] == runs[1][0] and np.array_equal(runs[0][1], runs[1][1])
    assert np.array_equal(runs[0][2], runs[1][2])
