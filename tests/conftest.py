"""Seeds for every test that makes a random pack, random sources or a random graph.

Run the suite under other realisations by shifting every such seed by the same
integer (default 0, the seeds written in the tests)::

    POREGAS_TEST_SEED_SHIFT=17 NUMBA_NUM_THREADS=1 python -m pytest -q tests/drainage

A test takes its seeds through the ``seed`` fixture (``seed(11)`` is ``11 + shift``)
or adds ``seed_shift`` to a parametrized seed. Statistical assertions are meant to
hold under any shift: each is an average over several realisations with a tolerance
from the measured spread (stated beside it), or a bound that holds for any
realisation. A failure under one shift is a defect of the test or of the code, not
bad luck; report it with the shift (pytest prints it in its header). Exact-answer
tests on hand-made geometry take no seed.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping

import pytest

SEED_SHIFT_VARIABLE = "POREGAS_TEST_SEED_SHIFT"

# numba's threading layer: ``import poregas`` puts OpenMP first in numba's order unless
# NUMBA_THREADING_LAYER[_PRIORITY] names another (numba's own order puts TBB first whenever a
# TBB runtime is installed, e.g. by ``apt-get install yade``, and TBB runs poregas's prange
# kernels many times slower; see poregas.threads). Importing it here makes that choice before
# any test starts a kernel; CLI subprocesses of the tests import poregas and make the same one.
import poregas  # noqa: F401


def read_seed_shift(environ: Mapping[str, str] = os.environ) -> int:
    """The seed shift named by ``POREGAS_TEST_SEED_SHIFT`` (0 when unset or empty).

    Parameters
    ----------
    environ : mapping
        Where to look the variable up (the process environment by default).

    Returns
    -------
    int
        An integer >= 0 (numpy seeds are non-negative).

    Raises
    ------
    pytest.UsageError
        If the value is not an integer >= 0; the message names the variable.
    """
    text = environ.get(SEED_SHIFT_VARIABLE, "").strip()
    if not text:
        return 0
    try:
        shift = int(text)
    except ValueError:
        raise pytest.UsageError(f"{SEED_SHIFT_VARIABLE} must be an integer >= 0, got {text!r}") from None
    if shift < 0:
        raise pytest.UsageError(f"{SEED_SHIFT_VARIABLE} must be an integer >= 0, got {shift}")
    return shift


def pytest_report_header(config: pytest.Config) -> str:
    """Print the seed shift and numba's threading-layer order in pytest's header, so a failing run can be repeated."""
    import numba

    layers = " ".join(numba.config.THREADING_LAYER_PRIORITY)
    return f"{SEED_SHIFT_VARIABLE}={read_seed_shift()}; numba threading layer {numba.config.THREADING_LAYER} ({layers})"


@pytest.fixture(scope="session")
def seed_shift() -> int:
    """The integer added to every test seed (``POREGAS_TEST_SEED_SHIFT``, default 0)."""
    return read_seed_shift()


@pytest.fixture(scope="session")
def seed(seed_shift: int) -> Callable[[int], int]:
    """``seed(k)`` is the test's seed ``k`` shifted by ``POREGAS_TEST_SEED_SHIFT``."""

    def shifted(k: int) -> int:
        return int(k) + seed_shift

    return shifted
