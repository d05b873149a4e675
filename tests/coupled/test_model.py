"""The coupled model: C = 0 is the stationary PQS run, psi updates equal full rebuilds, resume is exact."""

import numpy as np
import pytest

from poregas.coupled import CoupledPQS, triangular_offset
from poregas.levelset import PQSSimulation
from poregas.levelset.solid import grain_levelset, grain_levelset_update
from poregas.levelset.grid import Grid
from poregas.packing.packing import Packing
from poregas.packing.box import Box

LADDER = dict(curvature_start=4.0, dkappa=1.5, kappa_max=10.0)


@pytest.fixture(scope="module")
def small():
    return triangular_offset(3, 3, dx=0.08)


def test_c_zero_coupled_run_equals_the_stationary_pqs_run_exactly(small):
    a = CoupledPQS(small.packing, small.grid, c_move=0.0, **LADDER, **small.pqs_kwargs()).run().result
    b = PQSSimulation(small.psi, small.grid, **LADDER, **small.pqs_kwargs()).run().result
    assert np.array_equal(a.pqs.phi, b.phi)
    for k in b.curve:
        assert np.array_equal(a.pqs.curve[k], b.curve[k]), k
    assert not a.moved.any() and np.all(a.positions == a.positions[0])


def test_moving_grains_change_the_run_and_resume_gives_identical_bytes(small, tmp_path):
    kw = dict(c_move=0.05, **LADDER, **small.pqs_kwargs())
    full = CoupledPQS(small.packing, small.grid, **kw).run().result
    assert full.moved.any()
    first = CoupledPQS(small.packing, small.grid, checkpoint_dir=tmp_path, **kw)
    first.run(max_steps=2)
    again = CoupledPQS(small.packing, small.grid, checkpoint_dir=tmp_path, **kw).run().result
    assert np.array_equal(again.positions, full.positions)
    assert np.array_equal(again.pqs.phi, full.pqs.phi)
    assert np.array_equal(again.pqs.curve["sw"], full.pqs.curve["sw"])


@pytest.mark.parametrize("periodic, dim", [(False, 2), (True, 2), (True, 3)])
@pytest.mark.parametrize("k", [0, 1, 2])
def test_incremental_psi_rebuild_equals_the_full_rebuild(periodic, dim, k, seed):
    rng = np.random.default_rng(seed(k))
    L = 6.0
    n = 12 if dim == 2 else 10
    x = rng.uniform(0, L, (n, dim))
    r = rng.uniform(0.4, 0.8, n)
    box = Box([L] * dim, periodic=periodic)
    grid = Grid(shape=(60,) * dim if dim == 2 else (30,) * 3, dx=L / (60 if dim == 2 else 30))
    old = Packing(x, r, box)
    psi = grain_levelset(old, grid)
    moved = np.zeros(n, bool)
    moved[rng.choice(n, 3, replace=False)] = True
    y = x.copy()
    y[moved] += rng.normal(0, 0.3, (3, dim))  # moves may cross a periodic face: Packing wraps them
    new = Packing(y, r, box)
    assert np.array_equal(grain_levelset_update(psi, old, new, moved, grid), grain_levelset(new, grid))


def test_a_3d_run_pushes_spheres_touched_by_gas_and_records_their_positions():
    from poregas.levelset.geometries import packing_subbox

    # four unit spheres 0.15 apart at (1.3, +-1.075, +-1.075), gas entering from x- touches their x- sides
    c = np.array([[1.3, 1.075 * j, 1.075 * k] for j in (-1, 1) for k in (-1, 1)])
    pack = Packing(c, np.ones(4), Box([3.0, 4.0, 4.0], periodic=False, origin=[0.0, -2.0, -2.0]))
    geo = packing_subbox(pack, [0.0, 3.0, -1.1, 1.1, -1.1, 1.1], dx=0.1)
    res = CoupledPQS(geo.packing, geo.grid, c_move=0.05, curvature_start=1.0, dkappa=1.0, kappa_max=3.0,
                     **geo.pqs_kwargs()).run().result
    assert res.positions.shape == (res.pqs.n_steps + 1, geo.packing.n, 3)
    assert res.moved.any()
    step = np.linalg.norm(np.diff(res.positions, axis=0), axis=2)
    assert step.max() <= 0.05 + 1e-12  # 4 r (1 - r) <= 1
