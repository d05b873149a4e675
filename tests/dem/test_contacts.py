"""Contact bonds: a bonded pair carries tension and shear until exactly its strength, then breaks for good."""

import numpy as np
import pytest

from poregas.dem import DEMSimulation, Material
from poregas.packing import Box

R = 1e-3


def _pair_kn(material, dim):
    """Normal stiffness of two equal grains: 3D ``2 E r r / (2 r) = E r``, 2D disks 1 m thick ``E t``."""
    return material.young * R if dim == 3 else material.young * 1.0


def _bonded_pair(dim, velocity, **strengths):
    """Two touching grains, bonded; grain 0 fixed, grain 1 driven at ``velocity``."""
    x = np.full((2, dim), 10 * R)
    x[1, 0] += 2 * R
    mat = Material(**strengths)
    fixed = np.array([True, False])
    return DEMSimulation((x, np.full(2, R), Box(np.full(dim, 20 * R), True)), mat, bonds=True, fixed=fixed,
                         driven=(np.array([1]), np.asarray(velocity, float)[None, :dim]), steps_per_record=1)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_bonded_pair_pulled_apart_breaks_exactly_when_the_tension_reaches_the_strength(dim):
    # breaks at a stretch of 2e-4 R (kn E r = 1e5 N/m in 3D, E t = 1e8 N/m per metre of disk in 2D)
    strength = 0.02 if dim == 3 else 20.0  # N (2D: N per metre of thickness)
    v = np.array([1e-3, 0.0, 0.0])
    sim = _bonded_pair(dim, v, bond_tensile=strength)
    sim.prepare()
    kn = _pair_kn(sim.material, dim)
    assert sim.state.bij.tolist() == [[0, 1]]
    for _ in range(10_000):
        sim.advance(1)
        s = sim.state
        stretch = (s.x[1, 0] - s.x[0, 0]) - 2 * R
        broken = sim.broken_bonds()
        if broken.n:
            break
        c = sim.contacts()
        assert c.n == 1 and c.bonded[0]
        assert c.normal_force[0] == pytest.approx(-kn * stretch, rel=1e-9)  # tension in the normal spring
        assert -c.normal_force[0] < strength
    else:
        raise AssertionError("the bond never broke")
    assert kn * stretch >= strength > kn * (stretch - v[0] * sim.dt)  # this step, not one later
    assert broken.mode.tolist() == ["tensile"] and broken.step.tolist() == [s.step]
    assert broken.force[0] == pytest.approx(kn * stretch, rel=1e-9)
    np.testing.assert_allclose(broken.point[0], s.x[0] + np.eye(dim)[0] * (R + 0.5 * stretch), rtol=1e-12)
    assert broken.time[0] == pytest.approx(s.time, rel=1e-15)
    sim.advance(5)
    assert sim.contacts().n == 0 and sim.broken_bonds().n == 1  # broken for good


@pytest.mark.parametrize("dim", [2, 3])
def test_a_bonded_pair_sheared_breaks_when_the_shear_force_reaches_the_strength(dim):
    strength = 0.05 if dim == 3 else 50.0  # a shear stretch of 2e-3 R at break, as in 3D
    v = np.array([0.0, 1e-3, 0.0])
    sim = _bonded_pair(dim, v, bond_shear=strength, friction=0.0)
    sim.prepare()
    ks = sim.material.stiffness_ratio * _pair_kn(sim.material, dim)
    last = 0.0
    for _ in range(10_000):
        sim.advance(1)
        if sim.broken_bonds().n:
            break
        c = sim.contacts()
        last = np.linalg.norm(c.shear_force[0])
        assert c.bonded[0] and last < strength  # beyond Coulomb (friction 0) and without overlap
    else:
        raise AssertionError("the bond never broke")
    broken = sim.broken_bonds()
    assert broken.mode.tolist() == ["shear"]
    # each step adds ks * v * dt to the shear spring (turned with the normal, a rotation of 1e-3 rad a step)
    assert strength <= broken.force[0] < strength + 1.01 * ks * v[1] * sim.dt
    assert broken.force[0] - last == pytest.approx(ks * v[1] * sim.dt, rel=0.01)


def test_without_tensile_strength_a_bond_carries_no_tension_and_never_breaks_in_tension():
    sim = _bonded_pair(3, np.array([1e-3, 0.0, 0.0]), bond_shear=1.0)
    sim.prepare()
    sim.advance(200)
    c = sim.contacts()
    assert c.n == 1 and c.bonded[0] and c.normal_force[0] == 0.0 and c.overlap[0] < 0
    assert sim.broken_bonds().n == 0


def test_unbonded_pairs_carry_no_tension():
    x = np.array([[10 * R, 10 * R], [12 * R, 10 * R]])
    sim = DEMSimulation((x, np.full(2, R), Box([20 * R, 20 * R], True)), Material(bond_tensile=1.0),
                        fixed=np.array([True, False]), driven=(np.array([1]), [[1e-3, 0.0]]))
    sim.prepare()
    sim.advance(100)
    assert sim.contacts().n == 0 and sim.state.bij.shape == (0, 2)
    assert np.all(sim.state.f[1] == 0.0)


def test_a_bond_stretched_beyond_the_verlet_skin_stays_in_the_pair_list():
    # the neighbour list drops pairs farther than r_i + r_j + skin; intact bonds are added back at each rebuild
    strength = 0.5 * R * Material().young * R  # breaks at a stretch of half a radius, beyond the skin (0.2 R)
    sim = _bonded_pair(3, np.array([1e-2, 0.0, 0.0]), bond_tensile=strength)
    sim.prepare()
    while not sim.broken_bonds().n:
        sim.advance(50)
        assert sim.state.step < 1_000_000
    broken = sim.broken_bonds()
    assert broken.force[0] == pytest.approx(strength, rel=1e-3)
    assert sim.state.x[1, 0] - sim.state.x[0, 0] > 2.45 * R
