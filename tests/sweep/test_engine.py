"""poregas.sweep.engine: Dask tasks on a local cluster or a running scheduler, errors per task."""

from __future__ import annotations

import warnings

import pytest

from poregas.sweep import Engine


def _square_or_fail(x: int) -> int:
    if x % 3 == 0:
        raise ValueError(f"no multiples of 3: {x}")
    return x * x


def test_engine_refuses_bad_workers_and_workers_with_a_scheduler():
    with pytest.raises(ValueError, match="--workers: must be >= 1, got 0"):
        Engine(workers=0)
    with pytest.raises(TypeError, match="--workers: must be an integer"):
        Engine(workers=1.5)
    with pytest.raises(ValueError, match="--workers applies to the embedded local cluster only"):
        Engine("tcp://127.0.0.1:8786", workers=2)


def test_engine_on_a_running_scheduler_yields_every_task_with_its_value_or_its_own_error():
    from distributed import LocalCluster

    with warnings.catch_warnings():  # another cluster on this machine may hold the default HTTP port
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None)
    with cluster, Engine(cluster.scheduler_address) as engine:
        assert engine.n_workers == 2
        got = {i: (v, e) for i, v, e in engine.map(_square_or_fail, range(1, 8))}
    assert sorted(got) == list(range(7))
    for i, (value, error) in got.items():
        x = i + 1
        if x % 3:
            assert value == x * x and error is None
        else:
            assert value is None and isinstance(error, ValueError) and str(error) == f"no multiples of 3: {x}"


def test_engine_map_needs_a_started_engine():
    with pytest.raises(RuntimeError, match="use the engine as a context manager"):
        next(Engine().map(_square_or_fail, [1]))
