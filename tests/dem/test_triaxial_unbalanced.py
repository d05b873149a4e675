"""The unbalanced force that ends a triaxial consolidation is that of the net force before local damping (YADE's).

Local damping replaces each component of a grain's net force ``F`` by ``F - alpha |F| sign(v)`` before the kick,
so the state's force is ``(1 - alpha) F``, ``F`` or ``(1 + alpha) F`` per component; the unbalanced force of a row
is measured on ``F`` itself (:meth:`DEMSimulation.net_forces`: contacts, gravity, external force), as YADE's
``unbalancedForce()`` on ``O.forces``. Without damping the two are the same force.
"""

import numpy as np
import pytest

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.triaxial import wall_sample
from poregas.packing import generate_packing

FACES = ("x-", "x+", "y-", "y+", "z-", "z+")


def _squeezed(alpha: float, seed: int) -> tuple[DEMSimulation, dict]:
    """60 spheres in servo walls after 200 steps at 1e5 Pa, with gravity and an external force; (sim, last row)."""
    pack = wall_sample(generate_packing(60, dim=3, mean_radius=5e-4, seed=seed))
    mat = Material(density=2650.0, young=1e8, stiffness_ratio=0.25, friction=0.5, local_damping=alpha)
    sim = DEMSimulation(pack, mat, steps_per_record=50, gravity=[0.0, 0.0, -9.81])
    ext = np.random.default_rng(seed).normal(scale=1e-3, size=(sim.n, 3))
    control = Control(n_steps=50, wall_stress=dict.fromkeys(FACES, 1e5))
    for _ in range(4):
        row = sim.advance(50, control, external_force=ext)
    return sim, row


def test_without_damping_the_net_force_is_the_kernels_force(seed):
    sim, _ = _squeezed(0.0, seed(1))
    f = sim.state.f
    assert np.abs(sim.net_forces() - f).max() <= 1e-12 * np.abs(f).max()


def test_damping_scales_each_component_and_the_row_measures_the_undamped_force(seed):
    alpha = 0.2
    sim, row = _squeezed(alpha, seed(2))
    net, damped = sim.net_forces(), sim.state.f
    big = np.abs(net) > 1e-9 * np.abs(net).max()
    ratio = damped[big] / net[big]
    factors = np.array([1.0 - alpha, 1.0, 1.0 + alpha])
    nearest = factors[np.argmin(np.abs(ratio[:, None] - factors), axis=1)]
    assert np.abs(ratio - nearest).max() <= 1e-9
    assert np.any(nearest != 1.0)  # the damping acted
    c = sim.contacts()
    fn = np.abs(np.concatenate([c.normal_force, c.wall_normal_force]))
    assert row["unbalanced_force"] == pytest.approx(np.linalg.norm(net, axis=1).mean() / fn.mean(), rel=1e-12)
