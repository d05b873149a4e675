"""The steady test of a PQS step: the interface's net motion, a pinned cycle against creep, and the motion kernel."""

import numpy as np
import pytest

from poregas.levelset import Grid, run_pqs
from poregas.levelset._kernels.speed import interface_motion
from poregas.levelset.steady import SteadyTest, VolumeTest


def _motion_numpy(phi, cells, before):
    """An independent interface motion: largest |change| over cells with a face neighbour of the other sign
    now, or a changed sign (mirror faces: a missing neighbour is the cell itself)."""
    neg = phi < 0
    other = np.zeros(phi.shape, bool)
    for ax in range(3):
        if phi.shape[ax] == 1:
            continue
        for s in (1, -1):
            shifted = np.roll(neg, s, axis=ax)
            edge = [slice(None)] * 3
            edge[ax] = 0 if s == 1 else -1
            shifted[tuple(edge)] = neg[tuple(edge)]
            other |= shifted != neg
    flat, oflat = phi.ravel()[cells], other.ravel()[cells]
    flipped = (flat < 0) != (before < 0)
    use = oflat | flipped
    return (np.abs(flat - before)[use].max() if use.any() else 0.0), int(flipped.sum())


@pytest.mark.parametrize("shape", [(9, 8, 7), (12, 10, 1)])
def test_interface_motion_matches_an_independent_numpy_pass(seed, shape):
    for s in range(3):
        rng = np.random.default_rng(seed(s))
        phi = rng.normal(size=shape)
        cells = np.sort(rng.choice(phi.size, phi.size // 2, replace=False)).astype(np.int64)
        before = phi.ravel()[cells] + rng.normal(scale=0.3, size=cells.size)
        got = interface_motion(phi, cells, before)
        want = _motion_numpy(phi, cells, before)
        assert got[0] == pytest.approx(want[0], abs=0.0) and got[1] == want[1]


def _plane(x0, n=16):
    """A planar interface at x = x0 (cells), phi a signed distance, on a 16 x 4 x 1 grid."""
    x = np.arange(n) + 0.5
    return np.ascontiguousarray(np.broadcast_to((x0 - x)[:, None, None], (n, 4, 1)))


def test_a_cycle_of_two_windows_is_steady_and_creep_is_not():
    band = np.arange(64, dtype=np.int64)
    # a front that swings by 0.3 cells and back every other window (a grid-pinned cycle): steady after two
    # windows whose lag-2 motion is zero
    cycle = SteadyTest(creep_tol=0.01, vol_tol=1.0)
    states = [_plane(7.9 + 0.3 * (w % 2)) for w in range(8)]
    cycle.start(states[0], band, 0.0)
    verdicts = [cycle.steady(s, band, 0.0, 1.0) for s in states[1:]]
    assert verdicts[:2] == [False, False] and verdicts[2] and cycle.motion == 0.0
    # a front creeping 0.02 cells a window (twice the tolerance) never is
    creep = SteadyTest(creep_tol=0.01, vol_tol=1.0)
    creep.start(_plane(7.9), band, 0.0)
    assert not any(creep.steady(_plane(7.9 + 0.02 * w), band, 0.0, 1.0) for w in range(1, 12))
    assert creep.motion == pytest.approx(0.02, rel=1e-9)
    # nor one creeping at 0.005 cells a window whose volume changes by more than vol_tol
    vol = SteadyTest(creep_tol=0.01, vol_tol=1.0)
    vol.start(_plane(7.9), band, 0.0)
    assert not any(vol.steady(_plane(7.9 + 0.005 * w), band, 1.5 * w, 1.0) for w in range(1, 12))


def test_a_cell_that_changed_sign_since_every_lag_is_never_steady():
    band = np.arange(64, dtype=np.int64)
    test = SteadyTest(creep_tol=0.5, vol_tol=10.0)
    test.start(_plane(7.9), band, 0.0)
    # the front crosses a cell centre each window: a sign change against every stored start
    assert not any(test.steady(_plane(7.9 + 1.0 * w), band, 0.0, 1.0) for w in range(1, 8))


def _slit(w=0.5, cells=12):
    dx = w / cells
    grid = Grid(shape=(36, cells + 4), dx=dx, origin=(0.0, -2 * dx))
    y = grid.coords()[1]
    return np.maximum(-y, y - w), grid


def test_adaptive_stride_enters_the_slit_at_the_fixed_ladder_s_rung_in_fewer_steps():
    psi, grid = _slit()
    fixed = run_pqs(psi, grid, curvature_start=2.0, dkappa=0.1)
    adaptive = run_pqs(psi, grid, curvature_start=2.0, dkappa=0.1, max_stride=8)
    assert 3.9 < fixed.entry_curvature < 4.3       # 2/w = 4
    assert adaptive.entry_curvature == pytest.approx(fixed.entry_curvature, abs=1e-9)
    assert adaptive.n_steps < fixed.n_steps
    # every rung the adaptive run took is a rung of the fixed ladder, with the same Sw to 2e-3
    sw = dict(zip(np.round(fixed.curve["curvature"], 9), fixed.curve["sw"]))
    for k, s in zip(np.round(adaptive.curve["curvature"], 9), adaptive.curve["sw"]):
        assert abs(sw[k] - s) < 2e-3


@pytest.mark.slow
def test_fracture_haines_jumps_land_within_two_rungs_above_two_over_g():
    # the README's Fig. 11 run (dx = 0.025, rungs of 0.267 from 2.67): the volume test of before stopped the
    # 6.93 and 7.20 steps while the third meniscus still crept (180 and 600 iterations) and found that jump at
    # 7.73, four rungs above 2/g = 6.67; the creep-aware test (creep_tol, not the default: it can run to max_iter
    # on finney75) finds each jump on the second rung above its 2/g
    from poregas.levelset.geometries import fracture2d
    from poregas.levelset.policy import default_ladder

    geo = fracture2d()
    k0, dk, k_max, _ = default_ladder(geo)
    res = run_pqs(geo.psi, geo.grid, curvature_start=k0, dkappa=dk, kappa_max=k_max, creep_tol=0.01,
                  **geo.pqs_kwargs())
    ev = np.asarray(res.curve["event"]).astype(str)
    jumps = np.asarray(res.curve["curvature"])[["haines" in e for e in ev]]
    exact = np.asarray(geo.params["throat_curvatures"])
    assert jumps.size == 3
    assert np.all(jumps > exact) and np.all(jumps <= exact + 2 * dk + 1e-9)


def test_the_volume_test_waits_for_a_geometric_creep_to_die_out():
    # changes of 8, 4, 2, 1, ... cells a window: what is still to come is the change itself (ratio 1/2), so the
    # window settles once twice its change is below vol_tol (2 * 0.25 < 1 at the sixth window, again at the seventh)
    test = VolumeTest(vol_tol=1.0)
    test.start(None, None, 0.0)
    cells, steady = 0.0, []
    for w in range(10):
        cells += 8.0 / 2**w
        steady.append(test.steady(None, None, cells, 1.0))
    assert steady.index(True) == 6
