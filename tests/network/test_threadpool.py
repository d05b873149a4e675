"""The geometry kernels and the banded sorts in threads give the same bits for any thread count."""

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


def _numpy_formulas(pos, r):
    """The NumPy formulas the geometry kernels follow operation for operation."""
    a, b, c = (pos[:, k] - pos[:, 0] for k in (1, 2, 3))
    vol = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6.0
    face = pos[:, :3]
    u, v = face[:, 1] - face[:, 0], face[:, 2] - face[:, 0]
    sectors = np.zeros(len(pos))
    for k in range(3):
        e, f = face[:, (k + 1) % 3] - face[:, k], face[:, (k + 2) % 3] - face[:, k]
        cos = np.einsum("ij,ij->i", e, f) / (np.linalg.norm(e, axis=1) * np.linalg.norm(f, axis=1))
        sectors += 0.5 * np.arccos(np.clip(cos, -1.0, 1.0)) * r[:, k] ** 2
    area = 0.5 * np.linalg.norm(np.cross(u, v), axis=1) - sectors
    return {
        "tetra_volume": vol,
        "pore_volume": vol - (geometry.solid_angles(pos) * r**3).sum(axis=1) / 3.0,
        "face_open_area": np.maximum(area, 0.0),
    }


@pytest.mark.parametrize("name", ["tetra_volume", "pore_volume", "face_open_area", "centres", "orthocentres"])
def test_geometry_kernels_same_bits_for_any_thread_count(cells, name):
    """Each row is one cell, so 1 and 2 threads agree bit for bit, and with the NumPy formulas too."""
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
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = fn(*args)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = fn(*args)
    finally:
        numba.set_num_threads(before)
    one = one if isinstance(one, tuple) else (one,)
    two = two if isinstance(two, tuple) else (two,)
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a, b)
    if name in ("tetra_volume", "pore_volume", "face_open_area"):
        np.testing.assert_array_equal(one[0], _numpy_formulas(pos, r)[name])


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
