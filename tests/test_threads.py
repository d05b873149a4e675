"""poregas.set_num_threads: numba's thread count for the calling thread, validated; results independent of it."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numba
import pytest

import poregas


def test_set_num_threads_sets_numba_s_count_and_returns_the_previous_one():
    before = numba.get_num_threads()
    try:
        assert poregas.set_num_threads(1) == before
        assert numba.get_num_threads() == 1
        assert poregas.set_num_threads(numba.config.NUMBA_NUM_THREADS) == 1
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    finally:
        numba.set_num_threads(before)


@pytest.mark.parametrize("n", [0, -1, "too many"])
def test_set_num_threads_refuses_a_count_outside_numba_s_pool_naming_its_size(n):
    high = numba.config.NUMBA_NUM_THREADS
    n = high + 1 if n == "too many" else n
    before = numba.get_num_threads()
    with pytest.raises(ValueError, match=rf"^set_num_threads: n must be between 1 and {high} .*NUMBA_NUM_THREADS.*got {n}$"):
        poregas.set_num_threads(n)
    assert numba.get_num_threads() == before  # nothing changed


@pytest.mark.parametrize("n", [1.0, True, "2", None])
def test_set_num_threads_refuses_a_non_integer(n):
    with pytest.raises(TypeError, match="set_num_threads: n must be an integer number of threads"):
        poregas.set_num_threads(n)


_SAME_PACK = textwrap.dedent("""
    import numpy as np, poregas
    from poregas.packing import pack_job, PackConfig
    config = PackConfig(n=1000, distribution="lognormal", std=0.3, seed={seed})
    packs = []
    for t in (1, 2):
        poregas.set_num_threads(t)
        packs.append(pack_job(config).packing)
    a, b = packs
    same = np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii) and \\
        np.array_equal(a.box.lengths, b.box.lengths)
    print("same" if same else "differ", a.n)
""")


def test_a_pack_made_with_one_and_with_two_threads_is_identical(seed):
    # a fresh interpreter with a pool of two threads, whatever NUMBA_NUM_THREADS the suite runs under
    env = os.environ | {"NUMBA_NUM_THREADS": "2"}
    run = subprocess.run([sys.executable, "-c", _SAME_PACK.format(seed=seed(8))], env=env, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["same", "1000"]
