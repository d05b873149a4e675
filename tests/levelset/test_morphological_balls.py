"""The morphological balls kernel against a brute-force union of whole balls (numpy), walls and wrapped axes."""

import numpy as np

from poregas.levelset._kernels.balls import (
    centre_sides,
    insert_balls,
    insert_balls_serial,
)


def _whole_balls(phi, psi, centres, r, reach, dx, periodic):
    """``max(min(phi, min_s |x - s| dx - r), psi)`` over the cells within ``reach`` of each centre (every ball whole)."""
    shape = np.array(phi.shape)
    grid = np.indices(phi.shape).reshape(3, -1).T
    out = phi.ravel().copy()
    for s in centres:
        d = grid - s
        for ax in range(3):
            if periodic[ax]:
                d[:, ax] = (d[:, ax] + shape[ax] // 2) % shape[ax] - shape[ax] // 2
        d2 = (d * d).sum(axis=1)
        near = d2 * dx * dx <= reach * reach * (1 + 1e-12)
        out[near] = np.minimum(out[near], np.sqrt(d2[near].astype(float)) * dx - r)
    return np.maximum(out, psi.ravel()).reshape(phi.shape)


def test_balls_on_their_free_sides_give_the_whole_balls_bits_in_3d_and_2d(seed):
    rng = np.random.default_rng(seed(3))
    cases = (((16, 14, 12), (0, 0, 0), 0.5), ((16, 14, 12), (0, 1, 1), 0.5), ((24, 20, 1), (1, 0, 0), 1.0),
             ((15, 13, 11), (1, 1, 1), 0.25))
    for shape, periodic, dx in cases:
        periodic = np.array(periodic, np.uint8)
        # a blob of centres (old ones, then this call's), so that many have centre neighbours on some sides
        old = rng.random(shape) < 0.15
        for _ in range(2):
            old |= np.roll(old, 1, axis=0) & (rng.random(shape) < 0.5)
        new = (rng.random(shape) < 0.25) & ~old
        centred = old | new
        psi = -rng.random(shape) * 3 * dx
        phi = np.maximum(rng.random(shape) * 2 - 0.5, psi)
        cells = np.flatnonzero(new.ravel())
        idx = np.column_stack(np.unravel_index(cells, shape)).astype(np.int64)
        r, reach = 2.6 * dx, 3.1 * dx
        # the old centres' balls first (as at an earlier level, with their own larger radius), whole
        ref = _whole_balls(phi, psi, np.argwhere(old), r + dx, reach + dx, dx, periodic)
        got = ref.copy()
        ref = _whole_balls(ref, psi, idx, r, reach, dx, periodic)
        first = np.searchsorted(idx[:, 0], np.arange(shape[0] + 1)).astype(np.int64)
        sides = centre_sides(centred.ravel().view(np.uint8), cells, np.array(shape, np.int64), periodic)
        assert np.count_nonzero(sides) > cells.size // 2
        before = got.copy()
        for kernel in (insert_balls, insert_balls_serial):
            got = before.copy()
            lost = np.zeros(got.size, np.uint8)
            kernel(got, psi, idx, sides, first, r, reach, dx, periodic, lost)
            np.testing.assert_array_equal(got, ref)
            np.testing.assert_array_equal(lost.view(bool), ((before >= 0) & (got < 0)).ravel())


def test_a_morphological_run_is_the_same_bytes_for_one_thread_and_two(seed):
    import numba

    from poregas.levelset import Grid, MorphologicalDrainage, image_levelset

    rng = np.random.default_rng(seed(9))
    n = 28
    x = np.arange(n) + 0.5
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    grain = np.zeros((n, n, n), bool)
    for cx, cy, cz, r in zip(*rng.uniform(0, n, (3, 30)), rng.uniform(3, 6, 30)):
        grain |= (X - cx) ** 2 + (Y - cy) ** 2 + (Z - cz) ** 2 <= r * r
    psi = image_levelset(grain)
    runs = []
    before = numba.get_num_threads()
    try:
        for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(threads)
            m = MorphologicalDrainage(psi, Grid(grain.shape, 1.0), curvature_start=0.1, dkappa=0.05, kappa_max=1.5,
                                      areas=False).run()
            runs.append((m.result.curve["sw"].tobytes(), m.state.phi.tobytes(), m.state.trapped.tobytes()))
    finally:
        numba.set_num_threads(before)
    assert runs[0] == runs[1]
    assert np.frombuffer(runs[0][2], bool).any()   # some water was trapped on the way
