"""RKL2 super steps of Eq. 2 (``levelset._kernels.rkl``) against exact motions and the Euler steps."""

import numpy as np
import pytest

from poregas.levelset import _kernels
from poregas.levelset.domain import Solid
from poregas.levelset.grid import Grid
from poregas.levelset.relax import super_steps, time_step
from poregas.levelset.state import PQSParams


def _circle(n, dx, radius):
    x = (np.arange(n) + 0.5) * dx - 0.5 * n * dx
    X, Y = np.meshgrid(x, x, indexing="ij")
    return (np.hypot(X, Y) - radius).reshape(n, n, 1).copy()


def _evolve(phi, a, b, dx, span, stages, steps):
    """Evolve ``phi`` (every cell, no grain) over pseudo-time ``span`` by ``steps`` Euler or RKL2 steps."""
    psi = np.full(phi.shape, -1e9)
    band = np.arange(phi.size, dtype=np.int64)
    coords = np.stack(np.unravel_index(band, phi.shape), 1).astype(np.int32)
    if stages == 1:
        _kernels.evolve(phi, psi, band, coords, a, b, dx, span / steps, steps, 1 / dx, np.empty(band.size))
    else:
        _kernels.evolve_rkl2(phi, psi, band, coords, a, b, dx, span / steps, stages, steps, 1 / dx,
                             np.empty(4 * band.size))
    return np.sqrt(np.clip(0.5 - phi / dx, 0, 1).sum() * dx * dx / np.pi)


# The RKL2 kernels take about 70 s to compile in a fresh environment (CI, no numba cache) and are an option, not
# the default stepping: their exact tests run with the slow ones (`pytest -m slow`)
@pytest.mark.slow
@pytest.mark.parametrize("stages", [3, 6, 11])
def test_rkl2_shrinks_a_circle_by_curvature_as_exactly_as_euler_steps(stages):
    # kappa flow of a circle: r^2 = R^2 - 2 b t. One super step of s stages spans (s^2 + s - 2) / 4 Euler steps.
    n, dx, R, b, span = 60, 0.02, 0.36, 1.0, 0.03
    dt = 1.2 / (4 * b / dx**2)
    reach = (stages * stages + stages - 2) / 4
    supers = int(np.ceil(span / dt / reach))
    euler = _evolve(_circle(n, dx, R), 0.0, b, dx, span, 1, int(np.ceil(span / dt)))
    rkl = _evolve(_circle(n, dx, R), 0.0, b, dx, span, stages, supers)
    exact = np.sqrt(R * R - 2 * b * span)
    # measured: Euler 0.2400x against 0.24 exact (the volume estimate), RKL2 within 5e-5 of Euler
    assert abs(euler - exact) < 1e-3
    assert abs(rkl - euler) < 2e-4


@pytest.mark.slow
def test_rkl2_moves_a_flat_front_at_the_pressure_speed():
    # a plane has no curvature: phi falls by a t (ENO2 is exact on a linear field) wherever the x faces'
    # mirror cells are more than 2 cells a stage away (one super step of 5 stages)
    n, dx, a = 40, 0.1, 1.3
    x = (np.arange(n) + 0.5) * dx
    phi = np.broadcast_to((x - 2.0).reshape(n, 1, 1), (n, 8, 1)).copy()
    before = phi.copy()
    _evolve(phi, a, 1.0, dx, 0.05, 5, 1)
    np.testing.assert_allclose((before - phi)[12:28], a * 0.05, rtol=1e-9)


def test_super_steps_cover_the_span_with_fewest_evaluations_within_both_limits():
    grid = Grid(shape=(50, 50, 50), dx=0.08)
    psi = np.full(grid.shape, -1.0)
    solid = Solid(psi, grid, PQSParams(), None)
    p = PQSParams(stages=8)
    for a in (0.0, 1.5, 3.0, 30.0):
        s, m = super_steps(a, 30, solid, p)
        span = 30 * time_step(a, solid, p)
        tau = span / m
        if s > 1:
            assert tau <= time_step(0.0, solid, p) * (s * s + s - 2) / 4 * (1 + 1e-9)
            assert a == 0.0 or tau <= p.cfl * grid.dx / (a * 3) * (1 + 1e-9)
            assert m * s < 30
        else:
            assert m == 30
    assert super_steps(30.0, 30, solid, p) == (1, 30)  # the pressure term's CFL near the Euler step: no gain
    assert super_steps(1.5, 30, solid, PQSParams()) == (1, 30)  # stages=1: the Euler steps


def test_super_cfl_caps_a_super_step_at_its_fraction_of_the_pressure_step():
    grid = Grid(shape=(50, 50, 50), dx=0.16)
    solid = Solid(np.full(grid.shape, -1.0), grid, PQSParams(), None)
    for reach in (0.3, 0.6, 1.2, 2.4):
        p = PQSParams(stages=8, super_cfl=reach)
        s, m = super_steps(1.5, 30, solid, p)
        if s > 1:
            assert 30 * time_step(1.5, solid, p) / m <= reach * grid.dx / (1.5 * 3) * (1 + 1e-9)
    # finney75 at dx 0.16, C = 3.0: at 1.2 four stages cover 30 Euler steps in 24 evaluations, at 0.9 none gains
    assert super_steps(3.0, 30, solid, PQSParams(stages=8)) == (4, 6)
    assert super_steps(3.0, 30, solid, PQSParams(stages=8, super_cfl=0.9)) == (1, 30)


def test_super_cfl_must_be_positive():
    from poregas.levelset import PQSSimulation

    grid = Grid(shape=(20, 20, 1), dx=0.1)
    with pytest.raises(ValueError, match="super_cfl must be > 0"):
        PQSSimulation(np.full(grid.shape, -1.0), grid, stages=4, super_cfl=0.0)
