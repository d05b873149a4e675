"""Row-blocked numpy and banded sorts in threads give the bits of one call, for any thread count."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from poregas.network import geometry, threadpool
from poregas.network.tessellation import _sphere_centres


@pytest.fixture
def two_workers(monkeypatch):
    """Small blocks and two workers, so the threaded paths run on test-sized arrays."""
    monkeypatch.setattr(threadpool, "ROW_BLOCK", 1000)
    monkeypatch.setattr(threadpool, "workers", lambda: 2)


@pytest.fixture
def cells(seed):
    rng = np.random.default_rng(seed(3))
    return rng.uniform(0, 5, (9_500, 4, 3)), rng.uniform(0.2, 0.7, (9_500, 4))


@pytest.mark.parametrize(
    "name", ["tetra_volume", "pore_volume", "face_open_area", "centres", "orthocentres"]
)
def test_map_rows_is_bit_identical(two_workers, cells, name):
    pos, r = cells
    fn, args = {
        "tetra_volume": (geometry.tetra_volume, (pos,)),
        "pore_volume": (geometry.pore_volume, (pos, r)),
        "face_open_area": (
            geometry.face_open_area,
            (np.ascontiguousarray(pos[:, :3]), np.ascontiguousarray(r[:, :3])),
        ),
        "centres": (_sphere_centres, (pos,)),
        "orthocentres": (_sphere_centres, (pos, r)),
    }[name]
    whole, blocked = fn(*args), threadpool.map_rows(fn, *args)
    whole = whole if isinstance(whole, tuple) else (whole,)
    blocked = blocked if isinstance(blocked, tuple) else (blocked,)
    for a, b in zip(whole, blocked, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("span", [3, 50, 10**6])
def test_stable_lexsort_is_lexsort(two_workers, seed, span):
    rng = np.random.default_rng(seed(4))
    k = rng.integers(0, span, (5_000, 3))
    for keys in [
        (k[:, 2], k[:, 0] * span + k[:, 1]),
        (k[:, 0],),
        (k[:, 1], np.zeros(len(k), np.int64)),
    ]:
        np.testing.assert_array_equal(threadpool.stable_lexsort(keys), np.lexsort(keys))


def test_map_threads_keeps_the_order(two_workers):
    assert threadpool.map_threads(lambda x: x * x, list(range(7))) == [
        0,
        1,
        4,
        9,
        16,
        25,
        36,
    ]


def test_workers_follow_numba():
    assert threadpool.workers() == numba.get_num_threads()
