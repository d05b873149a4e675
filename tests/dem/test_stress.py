"""Love–Weber stress: exact for a hand-made contact; equals the servo targets of cell and walls at equilibrium."""

import numpy as np
import pytest

from poregas.dem import Control, DEMSimulation, Material, love_weber_stress
from poregas.packing import Box, generate_packing

R = 1e-3


def test_love_weber_stress_of_one_contact_is_f_times_l_over_v():
    f = np.array([[3.0, 1.0, 0.0]])
    lb = np.array([[2.0, 0.0, 0.0]])
    np.testing.assert_array_equal(love_weber_stress(f, lb, 8.0), [[0.75, 0, 0], [0.25, 0, 0], [0, 0, 0]])
    with pytest.raises(ValueError, match="volume must be finite and > 0"):
        love_weber_stress(f, lb, 0.0)
    with pytest.raises(ValueError, match="must both have shape"):
        love_weber_stress(f, lb[:, :2], 1.0)


def _relax(sim, control, records=40, tol=1e-6):
    sim.prepare()
    for _ in range(records):
        row = sim.step(control)
        if row["unbalanced_force"] < tol:  # (kinetic energy is no test: a rattler keeps whatever it has)
            return row
    raise AssertionError(f"not at rest after {records} records: {row}")


@pytest.mark.parametrize("dim", [2, 3])
def test_isotropic_cell_compression_reaches_the_target_love_weber_stress(dim, seed):
    # overlaps ~ target / E of the radius in both dimensions (2D: disks 1 m thick, kn = E t)
    target = 1e5
    pack = generate_packing(n=300, dim=dim, seed=seed(21))
    box = Box(pack.box.lengths * R * 1.01, True)
    sim = DEMSimulation((pack.centers * R * 1.01, pack.radii * R, box), Material(friction=0.3, local_damping=0.7),
                        steps_per_record=500)
    row = _relax(sim, Control(cell_stress={a: target for a in "xyz"[:dim]}))
    sigma = sim.stress()
    # at rest the servo's strain rate, gain * (target - sigma) / (M dt), is zero: each axis sits at its target
    # up to the residual motion (unbalanced force < 1e-6 of the mean contact force)
    np.testing.assert_allclose(np.diag(sigma), target, rtol=1e-4)
    assert row["coordination"] > dim + 0.5 and row["volumetric_strain"] > 0.02


def test_servo_walls_and_a_stress_controlled_cell_hold_different_targets(seed):
    # walls on z at sigma_v, the periodic x-y cell at sigma_h: a mixed box under a K0-like anisotropic load
    sigma_v, sigma_h = 2e5, 1e5
    pack = generate_packing(n=300, dim=3, seed=seed(22))
    L = pack.box.lengths * R * 1.01
    rmax = pack.radii.max() * R
    box = Box([L[0], L[1], L[2] + 2.2 * rmax], periodic=[True, True, False], origin=[0.0, 0.0, -1.1 * rmax])
    sim = DEMSimulation((pack.centers * R * 1.01, pack.radii * R, box), Material(friction=0.3, local_damping=0.7),
                        steps_per_record=500)
    row = _relax(sim, Control(cell_stress={"x": sigma_h, "y": sigma_h}, wall_stress={"z-": sigma_v, "z+": sigma_v}),
                 records=60)
    assert row["wall_stress_z-"] == pytest.approx(sigma_v, rel=1e-4)
    assert row["wall_stress_z+"] == pytest.approx(sigma_v, rel=1e-4)
    sigma = sim.stress()
    np.testing.assert_allclose(sigma[[0, 1], [0, 1]], sigma_h, rtol=1e-4)
    # at equilibrium the Love–Weber sum telescopes to the wall contacts, sum f_w,z x_c,z / V: the wall's stress
    # F H / V plus F delta / (2 V) per contact, as the contact point is the middle of the overlap, delta / 2
    # beyond the wall's plane (measured: 1.7e-3 of sigma_v here)
    c = sim.contacts()
    beyond = np.abs(c.wall_point[:, 2] - np.where(c.wall_face == "z+", sim.state.wall_pos[2, 1],
                                                  sim.state.wall_pos[2, 0]))
    np.testing.assert_allclose(beyond, 0.5 * c.wall_overlap, rtol=1e-9)
    expected = (row["wall_stress_z-"] + row["wall_stress_z+"]) / 2 + (c.wall_normal_force * beyond).sum() / sim.volume
    assert sigma[2, 2] == pytest.approx(expected, rel=1e-5)
    assert sigma[2, 2] == pytest.approx(sigma_v, rel=5e-3)
